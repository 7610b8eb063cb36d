"""Probe samples as interval means (case key probe_sampling: interval_mean; solver/probe_mean.py).

The expected values are computed here from the probe readings themselves (a trapezoid over the
steps' times), from analytic signals, or from the samples of a run at a finer output interval.
"""
import numpy as np
import pytest
import xarray as xr

from solver import checkpoint as ck
from solver import probe_mean as pm
from solver.case import load_case
from solver.cli import main
from solver.simulation import Simulation

CASE = "config/cases/hydrostatic.yaml"
SETS = ["t_end=0.03", "output_interval=0.01", "threads=1", "probe_sampling=interval_mean"]
PROBE_VARS = ("pressure", "probe_kernel_sum", "wall_pressure")


def means_of(times, values):
    """close() after add() at each of ``times`` from a fresh state, as a run does per interval."""
    state = pm.empty_state(values.shape[1])
    out = [pm.close(state, times[0], values[0])]
    for t, v in zip(times[1:-1], values[1:-1]):
        assert pm.needs(state, t)
        pm.add(state, t, v)
    out.append(pm.close(state, times[-1], values[-1]))
    return out


def test_the_mean_of_a_line_is_its_midpoint_and_of_a_whole_sine_zero():
    t = np.sort(np.concatenate([[0.0, 0.01], np.random.default_rng(1).uniform(0.0, 0.01, 40)]))
    line = np.column_stack([2.0 + 300.0 * t, -5.0 * t])
    first, mean = means_of(t, line)
    np.testing.assert_array_equal(first, line[0])           # the first sample is the reading itself
    np.testing.assert_allclose(mean, [2.0 + 300.0 * 0.005, -5.0 * 0.005], rtol=1e-12)
    ts = np.linspace(0.0, 0.02, 2001)
    sine = 1000.0 * np.sin(2 * np.pi * 50.0 * ts)[:, None]  # one whole period of 50 Hz
    assert abs(means_of(ts, sine)[1][0]) < 1e-9
    state = pm.empty_state(1)
    pm.close(state, 0.5, np.array([1.0]))
    assert not pm.needs(state, 0.5)                        # the interval's start is already held


def test_thinned_means_are_the_means_over_the_longer_interval():
    t = np.array([0.0, 0.01, 0.02, 0.03, 0.04])
    means = np.array([[7.0], [1.0], [3.0], [10.0], [20.0]])
    np.testing.assert_allclose(pm.thin_means(t, means, 2), [[7.0], [2.0], [15.0]])
    uneven = np.array([0.0, 0.01, 0.04])                   # widths 0.01 and 0.03
    np.testing.assert_allclose(pm.thin_means(uneven, means[:3], 2), [[7.0], [(0.01 * 1 + 0.03 * 3) / 0.04]])


def test_each_sample_is_the_trapezoid_mean_of_the_readings_at_every_step():
    """The readings are taken here after every step (the state the next step starts from) and
    integrated independently; the run's samples must be their means over each interval."""
    sim = Simulation(load_case(CASE, SETS))
    sim._sort()
    sim._boundary_state()
    log = [(0.0, np.concatenate(sim._probe_readings()))]

    def record(s):
        if log[-1][0] < s.t:
            s._sort()
            s._boundary_state()
            log.append((s.t, np.concatenate(s._probe_readings())))

    ds = sim.run(checkpoint=record)
    times = np.array([t for t, _ in log])
    values = np.array([v for _, v in log])
    n = len(ds.probe)
    expected = [values[0]]
    for a, b in zip(ds.time.values[:-1], ds.time.values[1:]):
        inside = (times >= a - 1e-12) & (times <= b + 1e-12)
        assert inside.sum() >= 3                           # several steps per interval
        expected.append(np.trapezoid(values[inside], times[inside], axis=0) / (b - a))
    expected = np.array(expected)
    for k, name in enumerate(PROBE_VARS):
        np.testing.assert_allclose(ds[name].values, expected[:, k * n:(k + 1) * n], rtol=1e-12, atol=1e-9,
                                   err_msg=name)
        assert ds[name].attrs["cell_methods"].startswith("time: mean")
    instant = Simulation(load_case(CASE, SETS[:-1])).run()
    np.testing.assert_array_equal(instant.water_level.values, ds.water_level.values)   # the flow is the same
    assert not np.array_equal(instant.pressure.values[1:], ds.pressure.values[1:])
    assert "cell_methods" not in instant.pressure.attrs


class _Stop(Exception):
    pass


def test_a_checkpoint_in_mid_interval_resumes_to_the_same_means(tmp_path):
    case = load_case(CASE, SETS)
    whole = Simulation(case).run()
    where = tmp_path / "ckpt"
    first = Simulation(case)

    def stop_in_mid_interval(s):
        if s.t > 0.013 and not where.exists():
            ck.write(s, where)
            raise _Stop

    with pytest.raises(_Stop):
        first.run(checkpoint=stop_in_mid_interval)
    again = Simulation(case)
    ck.restore(again, ck.latest(where, case, log=None))
    assert 0.01 < again.t < 0.02
    resumed = again.run()
    for name in PROBE_VARS + ("water_level",):
        np.testing.assert_array_equal(resumed[name].values, whole[name].values, err_msg=name)   # bitwise


def test_extending_to_a_coarser_interval_averages_the_kept_means(tmp_path, capsys):
    def cli_run(out, *sets, extra=()):
        argv = ["run", CASE, "--out", str(out), "--quiet", "--threads", "1", "--checkpoint-every", "0",
                "--set", "probe_sampling=interval_mean"]
        for item in sets:
            argv += ["--set", item]
        return main(argv + list(extra))

    fine = tmp_path / "fine.nc"
    assert cli_run(fine, "t_end=0.02", "output_interval=0.01") == 0
    out = tmp_path / "run.nc"
    assert cli_run(out, "t_end=0.02", "output_interval=0.01", extra=["--keep-state"]) == 0
    assert cli_run(out, "t_end=0.04", "output_interval=0.02") == 0
    assert "resuming from checkpoint" in capsys.readouterr().err
    with xr.open_dataset(fine) as a, xr.open_dataset(out) as b:
        np.testing.assert_allclose(b.time.values, [0.0, 0.02, 0.04], atol=1e-12)
        np.testing.assert_array_equal(b.pressure.values[0], a.pressure.values[0])
        np.testing.assert_allclose(b.pressure.values[1], a.pressure.values[1:3].mean(axis=0), rtol=1e-12)
