"""Line styles that show the sweep's structure (analysis/run_styles.py), and that every figure uses."""
import numpy as np
from matplotlib.colors import to_rgb

from analysis import figures
from analysis.run_styles import run_styles
from analysis.runs import iter_runs, run_label


def luminance(color) -> float:
    r, g, b = to_rgb(color)
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


def paper_grid():
    """The paper's 10 runs: n_p 2, 3, 4 x kappa 1.0, 1.2 x bc dbc, mdbc, less mDBC at n_p 2."""
    return [{"bc": bc, "kappa": k, "n_p": n} for bc in ("dbc", "mdbc") for k in (1.0, 1.2) for n in (2, 3, 4)
            if not (bc == "mdbc" and n == 2)]


def test_colour_family_per_bc_darker_when_finer_dash_per_kappa():
    grid = paper_grid()
    styles = {tuple(sorted(p.items())): st for p, st in zip(grid, run_styles(grid))}

    def style(bc, k, n):
        return styles[tuple(sorted({"bc": bc, "kappa": k, "n_p": n}.items()))]
    for bc in ("dbc", "mdbc"):
        for k in (1.0, 1.2):
            shades = [luminance(style(bc, k, n)["color"]) for n in ((2, 3, 4) if bc == "dbc" else (3, 4))]
            assert shades == sorted(shades, reverse=True)           # finer dp: darker
            assert len(set(shades)) == len(shades)
    dbc, mdbc = to_rgb(style("dbc", 1.0, 3)["color"]), to_rgb(style("mdbc", 1.0, 3)["color"])
    assert dbc[2] > dbc[0] and mdbc[0] > mdbc[2]                    # blue family, orange family
    assert {style("dbc", 1.0, n)["linestyle"] for n in (2, 3, 4)} == {"-"}
    assert {style("mdbc", 1.2, n)["linestyle"] for n in (3, 4)} == {"--"}
    assert len({(to_rgb(st["color"]), st["linestyle"]) for st in styles.values()}) == len(grid)   # all distinct


def test_a_treatment_keeps_its_family_whatever_else_the_sweep_holds():
    """`dbc` is the paper's DBC label in the Capasso and the SPHERIC presets alike: blue in both."""
    capasso = run_styles([{"bc": "dbc", "n_p": 2}, {"bc": "mdbc", "n_p": 2}])
    spheric = run_styles([{"bc": "dbc_all", "dp": 0.047}, {"bc": "dbc", "dp": 0.047}, {"bc": "mdbc", "dp": 0.047}])
    assert to_rgb(capasso[0]["color"]) == to_rgb(spheric[1]["color"])
    assert to_rgb(capasso[1]["color"]) == to_rgb(spheric[2]["color"])
    assert len({to_rgb(st["color"]) for st in spheric}) == 3
    other = run_styles([{"bc": b, "n_p": 2} for b in ("mdbc", "x1", "x2", "x3")])   # three more: the spare families
    assert len({to_rgb(st["color"]) for st in other}) == 4
    many = run_styles([{"bc": b, "n_p": 2} for b in ("x1", "x2", "x3", "x4")])      # more than the spares
    assert [st["color"] for st in many] == ["C0", "C1", "C2", "C3"]


def test_too_many_combinations_fall_back_to_the_colour_cycle():
    grid = [{"n_p": 2, "alpha": a} for a in (0.01, 0.02, 0.03, 0.04, 0.05)]   # five dash patterns needed
    assert [st["color"] for st in run_styles(grid)] == ["C0", "C1", "C2", "C3", "C4"]


def test_a_run_keeps_its_style_in_the_level_and_pressure_figures(make_levels):
    axes = {"n_p": [2, 3], "kappa": [1.0, 1.2], "bc": ["mdbc", "dbc"]}
    lv = make_levels(axes=axes, gauges=("P1",))
    pressure = lv.water_level.rename({"gauge": "probe"}).rename("pressure")
    level_fig = figures.levels_figure(lv, "P1")
    pressure_fig = figures.pressure_figure(pressure)
    drawn = {}
    for fig in (level_fig, pressure_fig):
        for line in fig.axes[0].get_lines():
            if not line.get_label().startswith("reference") and line.get_color() != "k":
                drawn.setdefault(line.get_label(), set()).add((to_rgb(line.get_color()), line.get_linestyle()))
    labels = {run_label(p) for p, _ in iter_runs(lv.water_level)}
    assert set(drawn) <= labels and len(drawn) == len(labels) - 1   # every run but the reference
    assert all(len(styles) == 1 for styles in drawn.values())       # the same style in both figures
    assert np.all([len({c for c, _ in s}) == 1 for s in drawn.values()])
