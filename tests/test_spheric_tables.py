"""SPHERIC Test 2 validation tables (analysis.spheric) from SYNTHETIC runs and measurements.

The fabricated 'measurement' is a front that arrives at a known time; one run reproduces it
exactly, the other lags it by a known delay, so W* = 1 / W* < 1 and the arrival times are known
without the code under test.
"""
import numpy as np
import pytest
import xarray as xr

from analysis import spheric

GAUGES = ["H1", "H2", "H3", "H4"]
PROBES = [f"P{i}" for i in range(1, 9)]
ARRIVE = {"H1": 0.9, "H2": 0.36, "H3": 0.2, "H4": 0.0}   # [s] measured front arrival
DELAY = 0.1                                             # [s] lag of the second run


def front(t, t_arrive):
    """A level that rises from 0 at t_arrive to 0.2 m (smooth ramp), then decays."""
    x = np.clip((t - t_arrive) / 0.2, 0.0, None)
    return 0.2 * np.tanh(x) * np.exp(-0.2 * x)


def measured():
    t = np.arange(0.0, 3.0, 0.001)
    lv = np.stack([front(t, ARRIVE[g]) for g in GAUGES], 1)
    pr = np.stack([2000.0 * front(t, 0.45 + 0.01 * k) for k in range(8)], 1)
    return xr.Dataset({"water_level": (("time", "gauge"), lv, {"units": "m"}),
                       "pressure": (("time", "probe"), pr, {"units": "Pa"})},
                      coords={"time": t, "gauge": GAUGES, "probe": PROBES},
                      attrs={"case": "spheric_test2 (synthetic)"})


def runs(dps=(0.047, 0.03)):
    """levels/pressures/diagnostics with a dp axis: dp[0] exact, dp[1] delayed by DELAY."""
    t = np.arange(0.0, 3.0 + 1e-9, 0.01)
    lv = np.empty((len(dps), t.size, 4))
    pr = np.empty((len(dps), t.size, 8))
    for i, lag in enumerate((0.0, DELAY)):
        lv[i] = np.stack([front(t, ARRIVE[g] + lag) for g in GAUGES], 1)
        pr[i] = np.stack([2000.0 * front(t, 0.45 + 0.01 * k + lag) for k in range(8)], 1)
    coords = {"dp": list(dps), "time": t}
    attrs = {"t_end": 3.0}
    levels = xr.Dataset({"water_level": (("dp", "time", "gauge"), lv, {"units": "m"})},
                        coords={**coords, "gauge": GAUGES}, attrs=attrs)
    pressures = xr.Dataset({"pressure": (("dp", "time", "probe"), pr, {"units": "Pa"})},
                           coords={**coords, "probe": PROBES}, attrs=attrs)
    diag = xr.Dataset({"n_fluid": ("dp", [5000.0, 20000.0]), "n_boundary": ("dp", [2e4, 5e4]),
                       "steps": ("dp", [1e4, 2e4]), "wall_time_s": ("dp", [600.0, 3000.0])},
                      coords={"dp": list(dps)})
    return levels, pressures, diag


@pytest.fixture
def tables():
    levels, pressures, diag = runs()
    obs = measured()
    return (spheric.levels_table(levels, diag, obs=obs),
            spheric.pressures_table(pressures, obs=obs))


def row(frame, run):
    return frame[frame["run"] == run].iloc[0]


def test_exact_run_scores_one_and_lagging_run_less(tables):
    lv = tables[0].frame
    exact, late = row(lv, "dp=47 mm"), row(lv, "dp=30 mm")
    for g in GAUGES[:3]:
        assert exact[f"{g} W*"] == pytest.approx(1.0, abs=1e-3)
        assert exact[f"{g} r"] == pytest.approx(1.0, abs=1e-3)
        assert late[f"{g} W*"] < 0.95
    assert exact["H1 RMSE [m]"] == pytest.approx(0.0, abs=2e-3)


def test_arrival_times_of_runs_and_measurement(tables):
    lv = tables[0].frame
    meas = lv[lv["run"].str.startswith("measured")].iloc[0]
    for g in ("H3", "H2", "H1"):
        # threshold 0.01 m is crossed 0.2 atanh(0.05) ~ 0.010 s after the front starts
        assert meas[f"{g} arrival [s]"] == pytest.approx(ARRIVE[g] + 0.010, abs=2e-3)
        assert row(lv, "dp=47 mm")[f"{g} arrival [s]"] == pytest.approx(ARRIVE[g] + 0.010, abs=0.011)
        assert row(lv, "dp=30 mm")[f"{g} arrival [s]"] == pytest.approx(ARRIVE[g] + DELAY + 0.010,
                                                                       abs=0.011)


def test_cost_columns_come_from_the_diagnostics(tables):
    late = row(tables[0].frame, "dp=30 mm")
    assert late["fluid particles"] == 20000 and late["steps"] == 2e4
    assert late["wall / simulated s"] == pytest.approx(3000.0 / 3.0)


def test_dualsphysics_reference_row_is_included_as_reported(tables):
    ref = spheric.load_reference_run()
    lv, pr = (t.frame for t in tables)
    r = row(lv, ref["run"])
    assert r["H2 W*"] == ref["levels"]["H2"]["w_star"]
    assert r["H3 arrival [s]"] == ref["levels"]["H3"]["arrival"]
    assert r["wall / simulated s"] == pytest.approx(ref["wall_time_s"] / ref["t_end"])
    assert row(pr, ref["run"])["P3 W*"] == ref["pressures"]["P3"]["w_star"]
    assert np.isnan(row(pr, ref["run"])["P1 W*"])
    assert any("not computed here" in n for n in tables[0].notes)


def test_pressure_peak_ratio_and_scores(tables):
    pr = tables[1].frame
    exact = row(pr, "dp=47 mm")
    assert exact["P4 W*"] == pytest.approx(1.0, abs=1e-3)
    assert exact["P4 peak ratio"] == pytest.approx(1.0, abs=0.01)
    assert row(pr, "dp=30 mm")["P4 W*"] < 0.95


def test_pressure_mean_takes_out_a_ringing_the_caption_names():
    """The exact run plus a 33 Hz ringing (period 0.03 s, 3 of its 10 ms samples; their sines sum
    to 0) loses W* as sampled and gets it back with analysis.pressure_mean = 0.02 s, which the
    caption states; the levels table is not averaged."""
    _, pressures, _ = runs()
    t = pressures.time.values
    ringing = 500.0 * np.sin(2 * np.pi * t / 0.03)
    noisy = pressures.copy(deep=True)
    noisy["pressure"][0] += ringing[:, None]
    obs = measured()
    raw = spheric.pressures_table(noisy, obs=obs)
    mean = spheric.pressures_table(noisy, obs=obs, pressure_mean=0.02)
    assert row(raw.frame, "dp=47 mm")["P4 W*"] < 0.7
    assert row(mean.frame, "dp=47 mm")["P4 W*"] > 0.97
    assert row(mean.frame, "dp=47 mm")["P4 peak ratio"] == pytest.approx(1.0, abs=0.05)
    assert "centred 0.02 s moving mean" in mean.caption and "moving mean" not in raw.caption


def test_no_reference_row_when_disabled():
    levels, _, diag = runs()
    tab = spheric.levels_table(levels, diag, obs=measured(), reference=False)
    assert not tab.frame["run"].str.contains("DualSPHysics").any()
    assert len(tab.frame) == 3   # two runs + the measured arrival row


def test_reference_file_without_levels_is_rejected(tmp_path):
    bad = tmp_path / "ref.yaml"
    bad.write_text("run: somebody\n")
    with pytest.raises(ValueError, match="levels"):
        spheric.load_reference_run(bad)


def test_wstar_figure_has_a_panel_per_gauge_and_the_reference_star(tables):
    fig = spheric.wstar_resolution_figure(tables[0])
    assert [ax.get_title() for ax in fig.axes] == GAUGES
    lines = fig.axes[2].get_lines()
    run_line = [ln for ln in lines if ln.get_label() == "runs"][0]
    np.testing.assert_allclose(sorted(run_line.get_xdata()), [30.0, 47.0])
    star = [ln for ln in lines if "DualSPHysics" in ln.get_label()][0]
    assert star.get_ydata()[0] == spheric.load_reference_run()["levels"]["H3"]["w_star"]
