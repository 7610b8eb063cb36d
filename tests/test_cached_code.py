"""A run on a cold Numba cache gives the numbers of the runs after it (solver/cached_code.py).

Numba's code compiled in the running process can round the float32 pair sums differently from
the same code loaded from its cache (docs/performance.md, "Reproducibility"). On the hydrostatic
case over 1 s (2026-12-21, this project's 2-core AMD EPYC machine) a run that compiled its loops
and a run on the cached code differed by up to 9.5e-11 m in water level and 1.3e-4 Pa in
pressure. The run command therefore starts itself again on the cached code once it has filled
the cache; then the cold run and the warm run agree bit for bit.
"""
import os
import subprocess
import sys

import numpy as np
import xarray as xr

from solver import cached_code
from solver.cached_code import RESTARTED_ENV

CASE = "config/cases/hydrostatic.yaml"
NOTE = "starting again on the cached code"


def run(out, env):
    args = [sys.executable, "-m", "solver", "run", CASE, "--out", str(out), "--quiet", "--threads", "2",
            "--set", "t_end=0.2", "--set", "output_interval=0.02"]
    proc = subprocess.run(args, capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    return proc.stderr


def test_cold_cache_run_restarts_once_and_matches_the_warm_run(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != RESTARTED_ENV}
    env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba")           # an empty cache: everything compiles
    cold = run(tmp_path / "cold.nc", env)
    assert cold.count(NOTE) == 1, cold
    warm = run(tmp_path / "warm.nc", env)
    assert NOTE not in warm, warm
    a, b = xr.open_dataset(tmp_path / "cold.nc"), xr.open_dataset(tmp_path / "warm.nc")
    assert a.attrs["steps"] == b.attrs["steps"]
    for name in ("water_level", "pressure", "probe_kernel_sum", "force", "dt", "kinetic_energy"):
        np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)


def test_the_restarted_process_never_restarts_again(monkeypatch, capsys):
    seen = {}
    monkeypatch.setattr(cached_code.os, "execve", lambda path, argv, env: seen.update(path=path, argv=argv, env=env))
    cached_code.restart(["fluid_rates"])
    assert seen["path"] == sys.executable and seen["argv"] == list(sys.orig_argv)   # the same command line
    assert cached_code.may_restart({})
    assert not cached_code.may_restart(seen["env"])                # so a cache that cannot be written costs one restart
    assert NOTE in capsys.readouterr().err
