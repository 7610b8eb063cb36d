"""A run on a cold Numba cache gives the numbers of the runs after it (solver/cached_code.py).

Numba's code compiled in the running process can round the float32 pair sums differently from
the same code loaded from its cache (docs/performance.md, "Reproducibility"). On the hydrostatic
case over 1 s (2026-12-21, this project's 2-core AMD EPYC machine) a run that compiled its loops
and a run on the cached code differed by up to 9.5e-11 m in water level and 1.3e-4 Pa in
pressure. The run command therefore starts itself again on the cached code once it has filled
the cache; then the cold run and the warm run agree bit for bit.
"""
import os
import signal
import subprocess
import sys
import time

import numpy as np
import xarray as xr

from solver import cached_code
from solver.cached_code import RESTARTED_ENV

CASE = "config/cases/hydrostatic.yaml"
NOTE = "starting again on the cached code"


def solver_args(out):
    return [sys.executable, "-m", "solver", "run", CASE, "--out", str(out), "--quiet", "--threads", "2",
            "--set", "t_end=0.2", "--set", "output_interval=0.02"]


def run(out, env):
    proc = subprocess.run(solver_args(out), capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr
    return proc.stderr


def cold_env(cache):
    env = {k: v for k, v in os.environ.items() if k != RESTARTED_ENV}
    env["NUMBA_CACHE_DIR"] = str(cache)                   # an empty cache: everything compiles
    return env


def test_a_cold_run_stops_on_a_signal_and_restarts_only_for_code_it_compiled(tmp_path):
    env = cold_env(tmp_path / "numba")
    # 1. SIGTERM while the first step compiles: the run stops with a checkpoint; it never restarts.
    #    The t = 0 snapshot is written just before the first step, which then compiles for seconds.
    stopped = tmp_path / "stopped.nc"
    first = subprocess.Popen(solver_args(stopped) + ["--set", "snapshot_interval=0.02"],
                             stderr=subprocess.PIPE, text=True, env=env)
    #    The signal goes once the pair loop is in the cache: the step is then under way (a signal
    #    just after the snapshot could land before the step starts, and the run would stop at step
    #    0 with nothing of the step compiled), and the rest of the step still compiles for seconds.
    snapshot0 = tmp_path / "stopped.snapshots" / "snapshot_000000.vtu"
    deadline = time.monotonic() + 300
    while not (snapshot0.exists() and any((tmp_path / "numba").rglob("interaction.fluid_rates-*.nbi"))) \
            and first.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    first.send_signal(signal.SIGTERM)
    err = first.communicate(timeout=600)[1]
    assert first.returncode == 128 + signal.SIGTERM, err
    assert "interrupted by signal" in err and "step 1:" in err and NOTE not in err, err
    # 2. the cache is full now, but for the pair loop: the run compiles it, restarts once, and then
    #    gives bitwise the numbers of the next run, which compiles nothing
    removed = list((tmp_path / "numba").rglob("interaction.fluid_rates-*"))
    assert removed
    for path in removed:
        path.unlink()
    cold = run(tmp_path / "cold.nc", env)
    assert cold.count(NOTE) == 1 and "fluid_rates" in cold, cold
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
