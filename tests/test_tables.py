"""Tables 1-4 and the SPHERIC summary from fabricated (SYNTHETIC) sweep datasets."""
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from analysis import tables


def w_star_by_hand(t_sim, sim, t_obs, obs):
    """Independent W*: np.interp of the simulation onto the observation times (full overlap)."""
    keep = (t_obs >= t_sim[0]) & (t_obs <= t_sim[-1])
    s, o = np.interp(t_obs[keep], t_sim, sim), obs[keep]
    return 1 - np.abs(s - o).sum() / (np.abs(s - o.mean()) + np.abs(o - o.mean())).sum()


def test_table1_one_row_per_run_against_measurement(levels, obs):
    tab = tables.paper_table("table1", levels, obs)
    assert list(tab.frame["kappa"]) == [1.0, 1.2]
    assert set(tab.frame["status"]) == {"ok"}
    run = levels.water_level.sel(n_p=3, kappa=1.2, bc="mdbc", gauge="P2")
    ref = obs.water_level.sel(gauge="P2")
    expected = w_star_by_hand(run.time.values, run.values, ref.time.values, ref.values)
    assert tab.frame.loc[1, "P2 W*"] == pytest.approx(expected, rel=1e-9)
    for col in ("P1 W*", "P1 Pearson r", "P1 R* as printed", "P1 RMSE [m]"):
        assert col in tab.frame
    assert "measured data (synthetic)" in tab.caption and "Pearson" in tab.caption


def test_missing_run_gives_a_row_and_a_note(make_levels, obs):
    lv = make_levels(missing=[{"n_p": 3, "kappa": 1.2, "bc": "mdbc"}])
    tab = tables.paper_table("table1", lv, obs)
    assert len(tab.frame) == 2
    row = tab.frame[tab.frame["kappa"] == 1.2].iloc[0]
    assert row["status"] == "missing" and np.isnan(row["P1 W*"])
    assert any("kappa=1.2" in n and "missing" in n for n in tab.notes)
    assert "missing" in tab.to_markdown()


def test_without_measurement_the_finest_run_is_the_reference(levels):
    tab = tables.paper_table("table3", levels)
    assert "No measured data" in " ".join(tab.notes) and "finest run" in tab.caption
    assert "n_p=4" in tab.caption and "kappa=1.0" in tab.caption and "bc=mdbc" in tab.caption
    ref_row = tab.frame[tab.frame["n_p"] == 4].iloc[0]
    assert ref_row["status"] == "reference" and ref_row["P3 W*"] == pytest.approx(1.0)
    other = tab.frame[tab.frame["n_p"] == 3].iloc[0]
    a = levels.water_level.sel(n_p=3, kappa=1.0, bc="mdbc", gauge="P4")
    r = levels.water_level.sel(n_p=4, kappa=1.0, bc="mdbc", gauge="P4")
    assert other["P4 W*"] == pytest.approx(
        w_star_by_hand(a.time.values, a.values, r.time.values, r.values))


def test_configured_reference_is_the_finest_run_with_those_axis_values(levels):
    """analysis.reference {bc: dbc, kappa: 1.2}: the reference is n_p 4, dbc, kappa 1.2, and the
    other runs' W* are computed against that run (by hand), not against the grid's finest."""
    tab = tables.table4(levels, reference={"bc": "dbc", "kappa": 1.2})
    ref_rows = tab.frame[tab.frame["status"] == "reference"]
    assert len(ref_rows) == 1
    ref_row = ref_rows.iloc[0]
    assert (ref_row["n_p"], ref_row["kappa"], ref_row["bc"]) == (4, 1.2, "dbc")
    assert "analysis.reference" in tab.caption
    row = tab.frame[(tab.frame["n_p"] == 4) & (tab.frame["kappa"] == 1.0)
                    & (tab.frame["bc"] == "mdbc")].iloc[0]
    a = levels.water_level.sel(n_p=4, kappa=1.0, bc="mdbc", gauge="P2")
    r = levels.water_level.sel(n_p=4, kappa=1.2, bc="dbc", gauge="P2")
    assert row["status"] == "ok"
    assert row["P2 W*"] == pytest.approx(
        w_star_by_hand(a.time.values, a.values, r.time.values, r.values))


@pytest.mark.parametrize("reference, words", [
    ({"bc": "dbcx"}, ["analysis.reference", "bc=dbcx", "runs with data"]),
    ({"cfl": 0.2}, ["analysis.reference", "'cfl'", "run axes"]),
])
def test_a_reference_no_run_matches_is_an_error_naming_it(levels, reference, words):
    with pytest.raises(ValueError) as err:
        tables.table4(levels, reference=reference)
    for word in words:
        assert word in str(err.value)


def test_a_dry_gauge_is_named_where_pearson_r_is_undefined(make_levels):
    """A run whose level stays 0 at P3 has no spread there: r is NaN and a note says why."""
    lv = make_levels()
    lv["water_level"].loc[{"n_p": 2, "kappa": 1.0, "bc": "dbc", "gauge": "P3"}] = 0.0
    tab = tables.table4(lv)
    row = tab.frame[(tab.frame["n_p"] == 2) & (tab.frame["kappa"] == 1.0)
                    & (tab.frame["bc"] == "dbc")].iloc[0]
    assert np.isnan(row["P3 Pearson r"]) and np.isfinite(row["P3 W*"])
    assert np.isfinite(row["P2 Pearson r"])
    dry = [n for n in tab.notes if "constant over the window" in n]
    assert len(dry) == 1 and "n_p=2" in dry[0] and "P3 = 0 m" in dry[0] and "P2" not in dry[0]


def test_case_name_without_files_falls_back_with_a_note(levels, tmp_path):
    tab = tables.paper_table("table2", levels, obs="capasso2021", data_dir=tmp_path)
    assert any("capasso2021" in n for n in tab.notes)
    assert "finest run" in tab.caption
    assert len(tab.frame) == 6  # (n_p, bc) pairs x both kappa values


def test_runs_on_a_union_time_grid_are_compared_on_their_own_samples(levels, obs):
    dense = tables.paper_table("table1", levels, obs).frame.loc[0, "P1 W*"]
    sparse = levels.copy(deep=True)
    sparse.water_level.loc[{"n_p": 3, "kappa": 1.0, "bc": "mdbc"}][1::2] = np.nan
    got = tables.paper_table("table1", sparse, obs).frame.loc[0, "P1 W*"]
    assert np.isfinite(got) and got == pytest.approx(dense, abs=1e-3)


def test_table4_every_run_with_mean(make_levels, obs):
    lv = make_levels(missing=[{"n_p": 2, "bc": "mdbc"}])
    tab = tables.table4(lv, obs)
    assert len(tab.frame) == 3 * 2 * 2
    assert (tab.frame["status"] == "missing").sum() == 2
    ok = tab.frame[tab.frame["status"] == "ok"]
    gauges = [f"P{i} W*" for i in range(1, 6)]
    np.testing.assert_allclose(ok["mean W*"], ok[gauges].mean(axis=1))
    assert sum("missing" in n for n in tab.notes) == 2


def test_table4_leaves_out_points_the_sweep_excluded(make_levels, obs):
    lv = make_levels(missing=[{"n_p": 2, "bc": "mdbc"}, {"n_p": 4, "kappa": 1.2, "bc": "dbc"}])
    ran = xr.ones_like(lv.water_level.isel(time=0, gauge=0), dtype=int).drop_vars(["time", "gauge"])
    ran.loc[{"n_p": 2, "bc": "mdbc"}] = 0            # excluded on purpose, like the paper's grid
    lv["has_run"] = ran
    tabs = tables.paper_tables(lv, obs)
    frame = tabs["table4"].frame
    assert len(frame) == 3 * 2 * 2 - 2                 # the two excluded points have no row
    assert list(frame["status"]).count("missing") == 1  # the point that should have run
    assert not ((frame["n_p"] == 2) & (frame["bc"] == "mdbc")).any()


def test_arbitrary_axis_names(make_levels, obs):
    lv = make_levels(axes={"alpha": [0.01, 0.02], "n_p": [3, 4], "bc": ["mdbc"]})
    tabs = tables.paper_tables(lv, obs)
    assert len(tabs["table4"].frame) == 4 and "alpha" in tabs["table4"].frame
    t1 = tabs["table1"]
    # no kappa axis: Table 1 takes the middle resolution (n_p = 4 of 3, 4) under mDBC, each alpha
    assert len(t1.frame) == 2 and set(t1.frame["n_p"]) == {4} and "kappa as run" in t1.caption
    assert set(t1.frame["status"]) == {"ok"}


def test_roles_on_the_paper_grid_give_the_papers_rows(levels):
    """Capasso et al. 2021, Tables 1-3, as printed (n_p = 2, 3, 4; kappa 1.0, 1.2)."""
    from analysis.table_roles import role_specs
    specs = role_specs(levels.water_level)
    assert specs["table1"]["runs"] == [{"n_p": 3, "kappa": 1.0, "bc": "mdbc"},
                                       {"n_p": 3, "kappa": 1.2, "bc": "mdbc"}]
    assert specs["table2"]["runs"] == [{"n_p": 3, "bc": "mdbc"}, {"n_p": 3, "bc": "dbc"},
                                       {"n_p": 2, "bc": "dbc"}]
    assert specs["table3"]["runs"] == [{"n_p": 4, "kappa": 1.0, "bc": "mdbc"},
                                       {"n_p": 3, "kappa": 1.0, "bc": "mdbc"}]
    assert [specs[t]["stations"] for t in ("table1", "table2", "table3")] == [
        ["P1", "P2"], ["P2"], ["P3", "P4"]]


def test_roles_fill_every_row_on_a_coarser_grid(make_levels, obs):
    """A grid of the paper's shape at other resolutions, as a dp axis (finer = smaller)."""
    dps = [0.025, 0.02, 0.0167]
    lv = make_levels(axes={"dp": dps, "kappa": [1.0, 1.2], "bc": ["dbc", "mdbc"]},
                     missing=[{"dp": 0.025, "bc": "mdbc"}])   # no mDBC at the coarsest
    tabs = tables.paper_tables(lv, obs)
    for name in ("table1", "table2", "table3"):
        frame = tabs[name].frame
        assert len(frame) and set(frame["status"]) == {"ok"}, (name, frame)
        assert not frame.filter(like="W*").isna().any().any(), name
    assert set(tabs["table1"].frame["dp"]) == {0.02}
    assert sorted(tabs["table3"].frame["dp"]) == [0.0167, 0.02]
    assert set(tabs["table3"].frame["kappa"]) == {1.0}
    assert sorted(zip(tabs["table2"].frame["dp"], tabs["table2"].frame["bc"])) == [
        (0.02, "dbc"), (0.02, "dbc"), (0.02, "mdbc"), (0.02, "mdbc"), (0.025, "dbc"), (0.025, "dbc")]
    assert "dp = 16.7 mm vs dp = 20 mm" in tabs["table3"].caption


def test_write_tables_atomically(levels, obs, tmp_path):
    paths = tables.write_tables(tables.paper_tables(levels, obs), tmp_path / "out")
    names = sorted(p.name for p in paths)
    assert names == sorted(f"table{i}.{ext}" for i in range(1, 5) for ext in ("csv", "md", "tex"))
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == names  # no temp files left
    back = pd.read_csv(tmp_path / "out" / "table4.csv", comment="#")
    assert len(back) == 12 and "mean W*" in back
    assert r"\begin{tabular}" in (tmp_path / "out" / "table1.tex").read_text()


def synthetic_spheric():
    """Fabricated SPHERIC-like measurement with H1-H4 and P1-P8."""
    t = np.arange(0.0, 3.0, 0.002)
    lv = np.stack([0.3 * np.clip(t - 0.2 * g, 0, None) for g in range(4)], 1)
    pr = np.stack([5000 * np.exp(-((t - 0.4 - 0.01 * p) / 0.2) ** 2) for p in range(8)], 1)
    return xr.Dataset({"water_level": (("time", "gauge"), lv, {"units": "m"}),
                       "pressure": (("time", "probe"), pr, {"units": "Pa"})},
                      coords={"time": t, "gauge": ["H1", "H2", "H3", "H4"],
                              "probe": [f"P{i}" for i in range(1, 9)]},
                      attrs={"case": "synthetic spheric"})


def test_spheric_summary_rows_per_run_and_station():
    obs = synthetic_spheric()
    runs = xr.concat([obs * 1.0, obs * 1.1], dim=pd.Index([1.0, 1.2], name="kappa"))
    runs = runs.assign_coords(time=runs.time + 0.001)
    extra = {"run": "DualSPHysics (ref.)", "quantity": "water_level", "station": "H2", "W*": 0.9}
    tab = tables.spheric_summary(runs, runs, obs, extra_rows=[extra])
    assert len(tab.frame) == 2 * (4 + 8) + 1
    ref = tab.frame.iloc[-1]
    assert ref["W*"] == 0.9 and np.isnan(ref["Pearson r"])
    levels_rows = tab.frame[tab.frame["quantity"] == "water_level"].iloc[:-1]
    assert levels_rows["arrival exp [s]"].notna().all()
    assert tab.frame[tab.frame["quantity"] == "pressure"]["arrival exp [s]"].isna().all()
    assert "R* as printed" in tab.frame and "Pearson r" in tab.frame
    units = tab.frame.iloc[:-1].groupby("quantity")["units"].unique()
    assert list(units["water_level"]) == ["m"] and list(units["pressure"]) == ["Pa"]
    with pytest.raises(ValueError, match="unknown column"):
        tables.spheric_summary(runs, None, obs, extra_rows=[{"run": "x", "Wstar": 1}])
