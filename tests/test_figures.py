"""Figures from fabricated (SYNTHETIC) sweep datasets: one line per run, files written atomically."""
import struct

import numpy as np
import pytest
import xarray as xr
from matplotlib.backends.backend_agg import FigureCanvasAgg

from analysis import figures, wstar_figures
from analysis.runs import iter_runs

AXES = {"n_p": [2, 3], "bc": ["mdbc", "dbc"]}
MISSING = [{"n_p": 2, "bc": "mdbc"}]  # three existing runs


def png_size(path):
    """Width, height in pixels from the PNG IHDR chunk."""
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def sweep_of(make_levels, var, dim, names, units):
    lv = make_levels(axes=AXES, gauges=names, missing=MISSING).water_level
    da = lv.rename({"gauge": dim}).rename(var)
    da.attrs["units"] = units
    return da


def test_levels_figure_lines_per_run_and_error_panel(make_levels, make_obs):
    lv = make_levels(axes=AXES, gauges=("P1", "P2"), missing=MISSING)
    fig = figures.levels_figure(lv, "P2", obs=make_obs(gauges=("P1", "P2")), window=(0.0, 3.0))
    top, bottom = fig.axes
    labels = [ln.get_label() for ln in top.get_lines()]
    assert labels[-1] == "measured" and len(labels) == 1 + 3
    assert top.get_legend().get_texts()[0].get_text() == "measured"  # listed first
    assert "n_p=3 (dp=3.33 mm), bc=dbc" in labels
    assert len(bottom.get_lines()) == 3 + 1  # one error line per run + the zero line
    assert "[m]" in top.get_ylabel() and "[s]" in bottom.get_xlabel()


def test_levels_without_measurement_use_the_finest_run(make_levels):
    lv = make_levels(axes=AXES, gauges=("P1",), missing=MISSING)
    fig = figures.levels_figure(lv, "P1")
    top, bottom = fig.axes
    assert top.get_lines()[-1].get_label().startswith("reference: n_p=3")
    assert len(bottom.get_lines()) == 2 + 1  # the reference run has no error line


def test_reference_run_is_drawn_once_and_on_top(make_levels):
    lv = make_levels(axes=AXES, gauges=("P1",), missing=MISSING)
    top = figures.levels_figure(lv, "P1").axes[0]
    ref_x = lv.time.values
    ref_y = lv.water_level.sel(n_p=3, bc="mdbc", gauge="P1").values   # finest, first bc value
    same = [ln for ln in top.get_lines() if np.array_equal(ln.get_ydata(), ref_y)]
    assert len(same) == 1, "the reference run's series appears more than once"
    (ref,) = same
    assert ref.get_label().startswith("reference:") and ref.get_color() == "k"
    np.testing.assert_array_equal(ref.get_xdata(), ref_x)
    others = [ln.get_zorder() for ln in top.get_lines() if ln is not ref]
    assert len(others) == 2 and ref.get_zorder() > max(others)


def renderer_of(fig):
    FigureCanvasAgg(fig)
    renderer = fig.canvas.get_renderer()
    fig.draw(renderer)
    return renderer


def assert_texts_inside_and_caption_clear(fig, caption=True):
    """Every title, suptitle and caption lies inside the figure; the caption overlaps no axes."""
    renderer = renderer_of(fig)
    box = fig.bbox
    titles = [ax.title for ax in fig.axes if ax.get_visible() and ax.get_title()]
    captions = [t for t in fig.texts if t is not fig._suptitle]
    texts = titles + ([fig._suptitle] if fig._suptitle else []) + captions
    assert titles, "expected titles"
    assert len(captions) == int(caption), "expected one caption line" if caption else "no caption"
    for text in texts:
        ext = text.get_window_extent(renderer)
        assert (ext.x0 >= box.x0 - 0.5 and ext.x1 <= box.x1 + 0.5
                and ext.y0 >= box.y0 - 0.5 and ext.y1 <= box.y1 + 0.5), \
            f"text {text.get_text()[:40]!r} at {ext} leaves the figure {box}"
    if not caption:
        return
    caption = captions[0].get_window_extent(renderer)
    for ax in fig.axes:
        if ax.get_visible():
            assert caption.y1 <= ax.get_tightbbox(renderer).y0 + 0.5, "caption overlaps an axes"


def test_titles_fit_in_the_figure(make_levels, make_obs):
    axes = {"n_p": [2, 3, 4], "kappa": [1.0, 1.2], "bc": ["mdbc", "dbc"]}
    lv = make_levels(axes=axes, gauges=("P1", "P2", "P3", "P4"), missing=MISSING)
    for fig in (figures.levels_figure(lv, "P2"),
                figures.levels_figure(lv, "P2", obs=make_obs(gauges=("P2",))),
                wstar_figures.wstar_heatmap_figure(lv, "n_p", "kappa"),
                wstar_figures.convergence_figure(lv)):
        assert_texts_inside_and_caption_clear(fig)
    pressure = sweep_of(make_levels, "pressure", "probe", ("A", "B", "C"), "Pa")
    both = xr.Dataset({"pressure": pressure, "wall_pressure": pressure.rename("wall_pressure")})
    for variable in ("pressure", "wall_pressure"):   # the caption names the reading
        assert_texts_inside_and_caption_clear(figures.pressure_figure(both, variable=variable))
    force = sweep_of(make_levels, "force", "component", ("x", "y", "z"), "N")
    assert_texts_inside_and_caption_clear(figures.force_figure(force))   # names the reference run
    assert_texts_inside_and_caption_clear(figures.diagnostics_figure(synthetic_diagnostics(make_levels)),
                                          caption=False)


def test_save_level_figures_png_300_dpi(make_levels, make_obs, tmp_path):
    lv = make_levels(axes=AXES, gauges=("P1", "P2"), missing=MISSING)
    paths = figures.save_level_figures(lv, tmp_path, obs=make_obs(gauges=("P1", "P2")))
    assert [p.name for p in paths] == ["levels_P1.png", "levels_P2.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["levels_P1.png", "levels_P2.png"]
    assert png_size(paths[0]) == (round(9.0 * 300), round(5.5 * 300))


def _overlaps_a_panel(fig, legend) -> bool:
    FigureCanvasAgg(fig).draw()
    box = legend.get_window_extent()
    return any(box.overlaps(ax.get_window_extent()) for ax in fig.axes if ax.get_visible())


def test_legends_stand_beside_the_panels_not_on_the_data(make_levels, make_obs):
    """The run legend used to sit inside the first panel and hide its lines."""
    lv = make_levels(axes=AXES, gauges=("P1", "P2"), missing=MISSING)
    fig = figures.levels_figure(lv, "P2", obs=make_obs(gauges=("P1", "P2")))
    assert not _overlaps_a_panel(fig, fig.axes[0].get_legend())
    da = sweep_of(make_levels, "pressure", "probe", ("A", "B", "C"), "Pa")
    fig = figures.pressure_figure(da)
    assert len(fig.legends) == 1 and not _overlaps_a_panel(fig, fig.legends[0])
    assert len(fig.legends[0].get_texts()) == len(list(iter_runs(da)))


def test_pressure_and_force_figures_draw_the_reference_run_in_black_on_top(make_levels, make_obs):
    """Without measured pressures the runs are compared with a reference run (the levels
    figures draw it black, on top); the pressure and force figures must show the same run so,
    once, named first in the legend, and follow analysis.reference."""
    pressure = sweep_of(make_levels, "pressure", "probe", ("A", "B"), "Pa")
    force = sweep_of(make_levels, "force", "component", ("x", "y", "z"), "N")
    for reference, want in ((None, "n_p=3 (dp=3.33 mm), bc=mdbc"), ({"bc": "dbc"}, "n_p=3 (dp=3.33 mm), bc=dbc")):
        for fig in (figures.pressure_figure(pressure, reference=reference),
                    figures.force_figure(force, reference=reference)):
            for ax in [a for a in fig.axes if a.get_visible()]:
                black = [ln for ln in ax.get_lines() if ln.get_color() == "k"]
                assert [ln.get_label() for ln in black] == [f"reference: {want}"]
                assert black[0].get_zorder() > max(ln.get_zorder() for ln in ax.get_lines() if ln is not black[0])
                assert len(ax.get_lines()) == len(list(iter_runs(pressure)))   # every run once
            assert fig.legends[0].get_texts()[0].get_text() == f"reference: {want}"
            assert "Black: the reference run" in fig.texts[-1].get_text()
    others = figures.pressure_figure(pressure, runs=[{"bc": "dbc"}])     # the reference run not drawn
    assert not [ln for ln in others.axes[0].get_lines() if ln.get_color() == "k"]
    assert "Black" not in others.texts[-1].get_text()
    measured = make_obs(gauges=("A", "B")).rename({"water_level": "pressure", "gauge": "probe"})
    fig = figures.pressure_figure(pressure, obs=measured)
    labels = [ln.get_label() for ln in fig.axes[0].get_lines() if ln.get_color() == "k"]
    assert labels == ["measured"]   # measured data are the reference: no run drawn as one


def test_pressure_figure_with_hydrostatic_line(make_levels):
    da = sweep_of(make_levels, "pressure", "probe", ("A", "B"), "Pa")
    da = da.assign_coords(probe_z=("probe", [0.03, 0.2]))
    fig = figures.pressure_figure(da, h_still=0.1)
    ax_a, ax_b = fig.axes[:2]
    hydro = [ln for ln in ax_a.get_lines() if "hydrostatic" in ln.get_label()]
    assert hydro[0].get_ydata()[0] == pytest.approx(1000.0 * 9.81 * (0.1 - 0.03))
    assert [ln.get_ydata()[0] for ln in ax_b.get_lines() if "hydrostatic" in ln.get_label()] == [0.0]
    assert len([ln for ln in ax_a.get_lines() if "n_p=" in ln.get_label()]) == 3
    assert ax_a.get_ylabel() == "pressure [Pa]"
    with pytest.raises(ValueError, match="probe_z"):
        figures.pressure_figure(da.drop_vars("probe_z"), h_still=0.1)


def test_pressure_figure_draws_the_reading_asked_for_and_names_it(make_levels):
    fluid = sweep_of(make_levels, "pressure", "probe", ("A",), "Pa")
    wall = (2.0 * fluid + 50.0).rename("wall_pressure")    # a different series, to tell them apart
    both = xr.Dataset({"pressure": fluid, "wall_pressure": wall})
    for variable, da in (("pressure", fluid), ("wall_pressure", wall)):
        fig = figures.pressure_figure(both, variable=variable)
        drawn = [ln.get_ydata() for ln in fig.axes[0].get_lines()]
        expected = [run.sel(probe="A").values for _, run in iter_runs(da)]
        assert len(drawn) == len(expected) == 3
        for got, want in zip(drawn, expected):
            np.testing.assert_array_equal(got, want)
        caption = " ".join(t.get_text() for t in fig.texts)
        assert caption.startswith("Fluid reading" if variable == "pressure" else "Wall reading")
    with pytest.raises(ValueError, match="'force' is not a probe reading"):
        figures.pressure_figure(both, variable="force")


def test_pressure_figure_draws_the_averaged_series_when_the_metrics_use_them(make_levels):
    """With mean_width the figure shows what the metrics compare: the centred moving mean of each
    series (a straight line through a box mean stays the line; the ends, where the box would reach
    past the data, are NaN), and the caption says so."""
    da = sweep_of(make_levels, "pressure", "probe", ("A",), "Pa")
    t = da["time"].values
    line = xr.full_like(da, 0.0) + xr.DataArray(100.0 + 50.0 * t, dims="time", coords={"time": t})
    line = line.transpose(*da.dims)
    ringing = line + 400.0 * np.cos(np.pi * np.arange(t.size))[:, None]   # +-400 Pa every other sample
    step = float(t[1] - t[0])
    fig = figures.pressure_figure(ringing, mean_width=step * 2.0)     # 3 samples: (+1 -1 +1) / 3
    drawn = fig.axes[0].get_lines()[0].get_ydata()
    want = line.isel({d: 0 for d in da.dims if d not in ("time", "probe")}).sel(probe="A").values
    assert np.isnan(drawn[0]) and np.isnan(drawn[-1])
    np.testing.assert_allclose(np.abs(drawn[1:-1] - want[1:-1]), 400.0 / 3.0, rtol=1e-9)
    assert f"{step * 2.0:g} s moving mean" in " ".join(x.get_text() for x in fig.texts)
    raw = figures.pressure_figure(ringing).axes[0].get_lines()[0].get_ydata()
    np.testing.assert_allclose(np.abs(raw - want), 400.0, rtol=1e-9)
    assert "moving mean" not in " ".join(x.get_text() for x in figures.pressure_figure(ringing).texts)


def test_force_figure_components(make_levels, tmp_path):
    da = sweep_of(make_levels, "force", "component", ("x", "y", "z"), "N")
    fig = figures.force_figure(da)
    assert len(fig.axes) == 3 and all(len(ax.get_lines()) == 3 for ax in fig.axes)
    assert fig.axes[2].get_ylabel() == "$F_z$ [N]"
    path = figures.save_force_figure(da, tmp_path / "f" / "forces.png")
    assert path.is_file() and [p.name for p in path.parent.iterdir()] == ["forces.png"]


def test_wstar_grid_and_heatmap(make_levels, make_obs, tmp_path):
    axes = {"n_p": [2, 3], "kappa": [1.0, 1.2], "bc": ["mdbc", "dbc"]}
    lv = make_levels(axes=axes, gauges=("P1",), missing=[{"n_p": 2, "bc": "mdbc"}])
    obs = make_obs(gauges=("P1",))
    values, xv, yv, desc = wstar_figures.wstar_grid(lv, "n_p", "bc", obs=obs, fixed={"kappa": 1.2})
    assert values.shape == (2, 2) and np.isnan(values[yv.index("mdbc"), xv.index(2)])
    run = lv.water_level.sel(n_p=3, kappa=1.2, bc="dbc", gauge="P1")
    o = obs.water_level.sel(gauge="P1").values
    s = np.interp(obs.time.values, run.time.values, run.values)
    expected = 1 - np.abs(s - o).sum() / (np.abs(s - o.mean()) + np.abs(o - o.mean())).sum()
    assert values[yv.index("dbc"), xv.index(3)] == pytest.approx(expected)
    assert "kappa fixed at 1.2" in desc
    _, _, _, desc = wstar_figures.wstar_grid(lv, "n_p", "bc", obs=obs)
    assert "kappa averaged" in desc
    with pytest.raises(ValueError, match="run axis"):
        wstar_figures.wstar_grid(lv, "n_p", "alpha", obs=obs)
    path = wstar_figures.save_wstar_heatmap(lv, tmp_path / "w.png", "n_p", "bc", obs=obs)
    assert path.is_file()


def heatmap_panels(fig):
    return [ax for ax in fig.axes if ax.images]


def test_heatmap_has_one_panel_per_bc(make_levels, make_obs):
    axes = {"n_p": [2, 3], "kappa": [1.0, 1.2], "bc": ["mdbc", "dbc", "dbc_all"]}
    lv = make_levels(axes=axes, gauges=("P1",), missing=[{"n_p": 2, "bc": "mdbc"}])
    obs = make_obs(gauges=("P1",))
    fig = wstar_figures.wstar_heatmap_figure(lv, "n_p", "kappa", obs=obs)
    panels = heatmap_panels(fig)
    assert len(panels) == 3
    assert [ax.get_title() for ax in panels] == ["bc = mdbc", "bc = dbc", "bc = dbc_all"]
    for ax, bc in zip(panels, axes["bc"]):
        values, *_ = wstar_figures.wstar_grid(lv, "n_p", "kappa", obs=obs, fixed={"bc": bc})
        shown = np.ma.filled(ax.images[0].get_array(), np.nan)
        np.testing.assert_allclose(shown, values)
    mdbc = np.ma.filled(panels[0].images[0].get_array(), np.nan)
    assert np.isnan(mdbc[:, 0]).all() and np.isfinite(mdbc[:, 1]).all()  # no n_p = 2 mDBC run
    assert "one panel per bc" in fig.texts[-1].get_text()
    # every axis on the map or fixed: a single panel
    single = wstar_figures.wstar_heatmap_figure(lv, "n_p", "bc", obs=obs, fixed={"kappa": 1.2})
    assert len(heatmap_panels(single)) == 1
    fixed = wstar_figures.wstar_heatmap_figure(lv, "n_p", "kappa", obs=obs, fixed={"bc": "dbc"})
    assert len(heatmap_panels(fixed)) == 1


def test_heatmap_averages_no_two_settings_into_one_cell(make_levels, make_obs):
    """Two hidden axes whose combinations exist only in part (as the spheric2 preset's mDBC2
    settings: no-slip only with mDBC): one panel per existing combination, each cell the W* of
    exactly its own run."""
    axes = {"n_p": [2, 3], "bc": ["dbc", "mdbc"], "slip": ["vel0", "noslip"], "nopen": [0, 1]}
    missing = [{"bc": "dbc", "slip": "noslip"}, {"bc": "dbc", "nopen": 1}, {"slip": "vel0", "nopen": 1},
               {"slip": "noslip", "nopen": 0}]
    lv = make_levels(axes=axes, gauges=("P1",), missing=missing)
    obs = make_obs(gauges=("P1",))
    fig = wstar_figures.wstar_heatmap_figure(lv, "n_p", "bc", obs=obs)
    panels = heatmap_panels(fig)
    assert [ax.get_title() for ax in panels] == ["slip = vel0\nnopen = 0", "slip = noslip\nnopen = 1"]
    rows, *_ = wstar_figures.wstar_per_run(lv, obs=obs)
    for ax, (slip, nopen) in zip(panels, (("vel0", 0), ("noslip", 1))):
        shown = np.ma.filled(ax.images[0].get_array(), np.nan)
        for params, ws, _ in rows:
            if params["slip"] == slip and params["nopen"] == nopen:
                cell = shown[axes["bc"].index(params["bc"]), axes["n_p"].index(params["n_p"])]
                assert cell == pytest.approx(ws["P1"])
        assert np.isnan(shown).sum() == (2 if slip == "noslip" else 0)   # no DBC run with no-slip
    assert "one panel per existing combination of slip, nopen" in fig.texts[-1].get_text()


def test_convergence_figure_lines_per_kappa_and_bc(make_levels, make_obs):
    axes = {"n_p": [2, 3, 4], "kappa": [1.0, 1.2], "bc": ["mdbc", "dbc"]}
    lv = make_levels(axes=axes, gauges=("P1", "P2"), missing=[{"n_p": 2, "bc": "mdbc"}])
    obs = make_obs(gauges=("P1", "P2"))
    fig = wstar_figures.convergence_figure(lv, obs=obs)
    panels = [ax for ax in fig.axes if ax.get_visible()]
    assert [ax.get_title() for ax in panels] == ["gauge P1", "gauge P2"]
    lines = panels[1].get_lines()
    assert sorted(ln.get_label() for ln in lines) == sorted(
        f"kappa={k}, bc={b}" for k in ("1.0", "1.2") for b in ("mdbc", "dbc"))
    dbc = next(ln for ln in lines if ln.get_label() == "kappa=1.2, bc=dbc")
    np.testing.assert_allclose(dbc.get_xdata(), [5.0, 10.0 / 3.0, 2.5])  # dp [mm], coarse first
    rows, _, _ = wstar_figures.wstar_per_run(lv, obs)
    want = [ws["P2"] for p, ws, _ in rows if p["kappa"] == 1.2 and p["bc"] == "dbc"]
    np.testing.assert_allclose(dbc.get_ydata(), want)
    mdbc = next(ln for ln in lines if ln.get_label() == "kappa=1.0, bc=mdbc")
    assert len(mdbc.get_xdata()) == 2  # n_p = 2 with mDBC does not exist
    assert panels[0].get_ylabel() == "W* [-]" and panels[0].get_xlabel() == "dp [mm]"


def test_convergence_figure_leaves_out_the_reference_run(make_levels):
    lv = make_levels(axes={"n_p": [2, 3], "bc": ["mdbc", "dbc"]}, gauges=("P1",))
    (ax,) = [ax for ax in wstar_figures.convergence_figure(lv).axes if ax.get_visible()]
    by_label = {ln.get_label(): ln for ln in ax.get_lines()}
    assert len(by_label["bc=mdbc"].get_xdata()) == 1   # n_p = 3, mdbc is the reference
    assert len(by_label["bc=dbc"].get_xdata()) == 2
    assert not any(np.isclose(ln.get_ydata(), 1.0).any() for ln in ax.get_lines())


def test_a_run_dry_throughout_is_marked_in_the_convergence_figure_and_heat_map(make_levels, make_obs):
    """A run whose level is 0 m over the whole window at a gauge still has a W*, fixed by the
    measurement alone: 1 - N mean(o) / (N mean(o) + sum|o - mean(o)|). Both W* figures must
    say which points and cells hold such a series, and no other."""
    lv = make_levels(axes={"n_p": [2, 3], "bc": ["mdbc", "dbc"]}, gauges=("P1", "P2"))
    lv.water_level.loc[{"n_p": 2, "bc": "dbc", "gauge": "P2"}] = 0.0   # dry throughout
    obs = make_obs(gauges=("P1", "P2"))
    o = obs.water_level.sel(gauge="P2").values
    set_by_obs = 1 - o.sum() / (o.size * o.mean() + np.abs(o - o.mean()).sum())
    fig = wstar_figures.convergence_figure(lv, obs=obs)
    p1, p2 = [ax for ax in fig.axes if ax.get_visible()]
    assert not p1.collections                       # P1: no run dry, no open marker
    (opened,) = p2.collections
    dp_mm = 10.0 / 2    # n_p = 2: dp = s / n_p with s = 0.01 m
    np.testing.assert_allclose(opened.get_offsets(), [[dp_mm, set_by_obs]], rtol=1e-9)
    assert tuple(opened.get_facecolors()[0]) == (1.0, 1.0, 1.0, 1.0)
    assert "Open markers" in fig.texts[-1].get_text()

    heat = wstar_figures.wstar_heatmap_figure(lv, "n_p", "bc", obs=obs)
    (ax,) = heatmap_panels(heat)
    texts = {(round(t.get_position()[0]), round(t.get_position()[1])): t.get_text() for t in ax.texts}
    assert texts[(0, 1)].endswith("(1 dry)")        # n_p = 2 (column 0), bc = dbc (row 1)
    assert sum("dry" in t for t in texts.values()) == 1
    assert "k dry" in heat.texts[-1].get_text()
    clean = wstar_figures.convergence_figure(make_levels(axes={"n_p": [2, 3], "bc": ["mdbc", "dbc"]},
                                                         gauges=("P1",)), obs=obs)
    assert "Open markers" not in clean.texts[-1].get_text()


def synthetic_diagnostics(make_levels):
    lv = make_levels(axes=AXES, gauges=("P1",), missing=MISSING).water_level.sel(gauge="P1")
    ds = xr.Dataset({"fluid_mass": 19.2 + 1e-12 * lv, "kinetic_energy": lv * 10.0,   # mass kept to round-off
                     "dt": (1e-4 + 0 * lv).where(lv.time > 0, 0.0)})
    first = lv.isel(time=0, drop=True)
    ds["wall_time_s"] = (100.0 + 10 * np.arange(4.0).reshape(2, 2) + 0 * first).where(
        np.isfinite(first))
    ds["n_fluid"] = (2000 + 0 * first).fillna(-1).astype(int)
    inside = (np.arange(lv.sizes["time"]) + 0 * lv).fillna(-1).astype(int)
    ds["fluid_in_solids"] = inside.where(lv.time > 0.5, -1)      # -1: not recorded before t = 0.5 s
    ds["excluded"] = (3 + 0 * lv).fillna(-1).astype(int)
    return ds


def test_diagnostics_figure_one_line_and_bar_per_run(make_levels, tmp_path):
    ds = synthetic_diagnostics(make_levels)
    fig = figures.diagnostics_figure(ds)
    mass, energy, dt, inside, lost, wall = fig.axes
    for ax in (mass, energy, dt, inside, lost):
        assert len(ax.get_lines()) == 3   # three existing runs
        assert ax.get_xlabel() == "time [s]"
    share = inside.get_lines()[0].get_ydata()
    t = inside.get_lines()[0].get_xdata()
    np.testing.assert_allclose(share[t > 0.5], 100.0 * np.flatnonzero(ds.time.values > 0.5) / 2000)
    assert np.isnan(share[t <= 0.5]).all()           # not recorded: not drawn as -0.05 %
    assert inside.get_ylabel() == "share of the fluid [%]"
    assert (mass.get_ylabel(), energy.get_ylabel(), dt.get_ylabel()) == (
        "fluid mass [kg]", "kinetic energy [J]", "time step dt [s]")
    lo, hi = mass.get_ylim()                          # the mass reads as 19.2 kg, flat, not as
    assert lo < 19.2 * 0.995 and hi > 19.2 * 1.005   # +-1e-11 under an offset label
    assert mass.yaxis.get_major_formatter().get_useOffset() is False
    assert dt.get_yscale() == "log" and all(
        np.isnan(ln.get_ydata()[0]) for ln in dt.get_lines())   # dt = 0 at t = 0 is not drawn
    widths = [bar.get_width() for bar in wall.patches]
    expected = [float(ds.wall_time_s.sel(n_p=n, bc=b)) for n, b in ((2, "dbc"), (3, "mdbc"),
                                                                     (3, "dbc"))]
    assert widths == expected and wall.get_xlabel() == "wall time [s]"
    path = figures.save_diagnostics_figure(ds, tmp_path / "diagnostics.png")
    assert png_size(path) == (round(10.5 * 300), round(6.5 * 300))
    older = figures.diagnostics_figure(ds.drop_vars(["fluid_in_solids", "excluded"]))   # older run files
    assert "not in these run files" in [t.get_text() for t in older.axes[3].texts]


def test_a_case_without_measured_files_falls_back_to_the_finest_run(make_levels, tmp_path):
    lv = make_levels(axes=AXES, gauges=("P1",), missing=MISSING)
    paths = figures.save_level_figures(lv, tmp_path, obs="capasso2021", data_dir=tmp_path / "none")
    assert [p.name for p in paths] == ["levels_P1.png"] and paths[0].is_file()
    fig = figures.levels_figure(lv, "P1", obs="capasso2021", data_dir=tmp_path / "none")
    assert fig.axes[0].get_lines()[-1].get_label().startswith("reference: n_p=3")
    assert "finest run" in fig.texts[-1].get_text()
