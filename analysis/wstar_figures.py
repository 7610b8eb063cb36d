"""Figures of the index of agreement W* (Capasso et al. 2021, eq. 17) across a sweep.

- :func:`wstar_heatmap_figure`: W* over two sweep axes, one panel per boundary treatment;
- :func:`convergence_figure`: W* against dp per gauge, one line per kappa and bc.

Both compare every run with the reference of :func:`analysis.reference.resolve_reference`
(measured data, else the sweep's finest run); the shared conventions (PNG at 300 dpi, short
titles, provenance in a caption line) are those of :mod:`analysis.figures`.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
from matplotlib.figure import Figure

from ._atomic import atomic_savefig
from .figures import DPI, TITLE_SIZE, _tdim, add_caption
from .metrics import to_common_time_base, willmott_index
from .reference import resolve_reference
from .run_styles import run_styles
from .runs import as_dataarray, dp_of, is_constant, iter_runs, matches, run_axes, run_label, wall_thickness

PANEL_AXIS = "bc"  # with more hidden combinations than MAX_PANELS, one panel per value of this axis
MAX_PANELS = 6     # the W* heat map's panels side by side (3.2 in each)


class RunAgreement(NamedTuple):
    """One run's W* [-] per gauge against the reference, and the gauges at which the run's own
    series is constant over the window (dry throughout: its W* there is set by the reference
    alone, 1 - N mean(o) / (N mean(o) + sum|o - mean(o)|) for a level of 0)."""

    params: dict
    wstar: dict
    dry: frozenset


def wstar_per_run(levels, obs=None, window=None, data_dir=None, reference=None):
    """W* [-] per existing run and gauge against the reference (:func:`resolve_reference`).

    Returns ``(rows, ref_params, ref_desc)``: ``rows`` is a list of :class:`RunAgreement` over
    the gauges that the reference has; ``ref_params`` is the reference run's parameters
    (None for measured data). ``reference``: axis values that limit the choice of the reference
    run (config ``analysis.reference``).
    """
    da = as_dataarray(levels, "water_level")
    ref, ref_desc, ref_params, _ = resolve_reference(da, obs, "water_level", data_dir, reference)
    ref_names = [str(g) for g in ref["gauge"].values]
    gauges = [str(g) for g in da["gauge"].values if str(g) in ref_names]
    rows = []
    for params, run in iter_runs(da):
        ws, dry = {}, set()
        for gname in gauges:
            s, r = run.sel(gauge=gname), ref.sel(gauge=gname)
            _, si, oi = to_common_time_base(s["time"].values, s.values, r[_tdim(r)].values,
                                            r.values, window)
            ws[gname] = willmott_index(si, oi)
            if is_constant(si):
                dry.add(gname)
        rows.append(RunAgreement(params, ws, frozenset(dry)))
    return rows, ref_params, ref_desc


def wstar_grid(levels, x_axis: str, y_axis: str, obs=None, gauge=None, fixed=None,
               window=None, data_dir=None, reference=None):
    """W* on the grid ``y_axis`` x ``x_axis``: returns ``(values, x_vals, y_vals, description)``.

    Per run, W* is that of ``gauge`` or the mean over gauges (gauge=None). Axes other than the
    two shown are fixed to ``fixed[axis]`` where given, otherwise averaged over the existing
    runs (NaN cells: no run). The description states the reference and what was fixed/averaged.
    """
    da = as_dataarray(levels, "water_level")
    _check_run_axes(da, (x_axis, y_axis))
    fixed = dict(fixed or {})
    rows, _, ref_desc = wstar_per_run(da, obs, window, data_dir, reference)
    values, _, xv, yv = _grid_from_rows(da, rows, x_axis, y_axis, gauge, fixed)
    others = [a for a in run_axes(da) if a not in (x_axis, y_axis)]
    return values, xv, yv, _grid_description(gauge, ref_desc, others, fixed)


def _check_run_axes(da, names) -> None:
    for a in names:
        if a not in run_axes(da):
            raise ValueError(f"{a!r} is not a run axis of the data (run axes: {run_axes(da)})")


def _grid_from_rows(da, rows, x_axis, y_axis, gauge, fixed):
    """(values[y, x], dry[y, x], x values, y values): W* of the runs in ``rows`` matching
    ``fixed``, and how many of the series behind each cell are dry throughout (RunAgreement.dry)."""
    xv, yv = list(da[x_axis].values), list(da[y_axis].values)
    acc = [[[] for _ in xv] for _ in yv]
    dry = np.zeros((len(yv), len(xv)), int)
    for params, ws, dry_gauges in rows:
        if not matches(params, fixed, da.attrs):
            continue
        names = list(ws) if gauge is None else [gauge] if gauge in ws else []
        vals = [ws[g] for g in names]
        if vals and np.isfinite(vals).any():
            i, j = yv.index(params[y_axis]), xv.index(params[x_axis])
            acc[i][j].append(np.nanmean(vals))
            dry[i, j] += sum(1 for g in names if g in dry_gauges and np.isfinite(ws[g]))
    values = np.array([[np.mean(c) if c else np.nan for c in row] for row in acc])
    return values, dry, xv, yv


def _grid_description(gauge, ref_desc: str, others: Sequence[str], fixed: Mapping,
                      panel_axes: Sequence[str] = ()) -> str:
    """What a W* grid shows: the gauge(s), the reference, and how each hidden axis was treated."""
    def how(a):
        return f"{a} fixed at {fixed[a]}" if a in fixed else f"{a} averaged over existing runs"
    what = f"W* at gauge {gauge}" if gauge else "mean W* over gauges"
    panels = (f"; one panel per {panel_axes[0]}" if len(panel_axes) == 1 else
              f"; one panel per existing combination of {', '.join(panel_axes)}" if panel_axes else "")
    return f"{what} vs {ref_desc}{panels}" + "".join(f"; {how(a)}" for a in others if a not in panel_axes)


def wstar_heatmap_figure(levels, x_axis: str, y_axis: str, obs=None, gauge=None, fixed=None,
                         window=None, data_dir=None, reference=None) -> Figure:
    """Heat map of W* over two sweep axes (see :func:`wstar_grid`); cells show the value.

    One panel per combination of the values of the run axes not shown on x or y nor fixed, for
    the combinations that have runs (for example one per boundary treatment ``bc``: DBC and
    mDBC are never averaged into one cell); with more than MAX_PANELS of them, one panel per
    ``bc`` and the other hidden axes averaged.  One colour scale for all panels.  The reference
    and what was averaged go into the caption line.
    """
    da = as_dataarray(levels, "water_level")
    _check_run_axes(da, (x_axis, y_axis))
    fixed = dict(fixed or {})
    rows, _, ref_desc = wstar_per_run(da, obs, window, data_dir, reference)
    hidden = [a for a in run_axes(da) if a not in (x_axis, y_axis) and a not in fixed]
    panels = _panel_values(da, [row.params for row in rows], hidden)
    grids = [_grid_from_rows(da, rows, x_axis, y_axis, gauge, {**fixed, **p}) for p in panels]
    fig = Figure(figsize=(3.2 * len(grids) + 1.4, 4.0), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(grids), sharey=True, squeeze=False)).ravel()
    vmin = _heatmap_vmin([g[0] for g in grids])
    for ax, panel, (values, dry, xv, yv) in zip(axes, panels, grids):
        im = _draw_heatmap(ax, values, dry, xv, yv, vmin)
        ax.set_xlabel(axis_label(x_axis))
        ax.set_title("\n".join(f"{k} = {v}" for k, v in panel.items()) or "W*",
                     fontsize=TITLE_SIZE)
    axes[0].set_ylabel(axis_label(y_axis))
    fig.colorbar(im, ax=list(axes), label="W* [-]")
    fig.suptitle("index of agreement W* (paper eq. 17) of the water levels", fontsize=TITLE_SIZE)
    others = [a for a in run_axes(da) if a not in (x_axis, y_axis)]
    dry_note = (" \"k dry\": k of the gauge series behind the cell are constant (dry) over the window,"
                " so that their W* is set by the reference alone." if any(g[1].any() for g in grids) else "")
    add_caption(fig, _grid_description(gauge, ref_desc, others, fixed, list(panels[0]))
                + ". n/a: no run." + dry_note)
    return fig


AXIS_LABELS = {"n_p": "n_p = s / dp [-]", "dp": "dp [m]", "kappa": "kappa = h / (sqrt(3) dp) [-]",
               "bc": "boundary treatment bc"}


def axis_label(axis: str) -> str:
    """Axis label with its unit for the known sweep axes, the bare name otherwise."""
    return AXIS_LABELS.get(axis, axis)


def _panel_values(da, run_params: Sequence[Mapping], hidden: Sequence[str]) -> list[dict]:
    """The axis values of each panel, in coordinate order: one dict per combination of the
    ``hidden`` axes that some run has (``[{}]``: a single panel); see :func:`wstar_heatmap_figure`."""
    def combos(axes):
        seen = []
        for params in run_params:
            combo = {a: params[a] for a in axes}
            if combo not in seen:
                seen.append(combo)
        return sorted(seen, key=lambda c: [list(da[a].values).index(c[a]) for a in axes])
    panels = combos(hidden)
    if len(panels) > MAX_PANELS:
        panels = combos([PANEL_AXIS] if PANEL_AXIS in hidden else [])
    return panels if len(panels) > 1 else [{}]


def _heatmap_vmin(grids) -> float:
    finite = np.concatenate([g[np.isfinite(g)] for g in grids])
    return max(0.0, np.floor(min(finite.min(), 0.9) * 20) / 20) if finite.size else 0.0


def _draw_heatmap(ax, values, dry, xv, yv, vmin):
    im = ax.imshow(np.ma.masked_invalid(values), origin="lower", cmap="viridis", vmin=vmin,
                   vmax=1.0, aspect="auto")
    for i in range(len(yv)):
        for j in range(len(xv)):
            v = values[i, j]
            dark = np.isfinite(v) and v < vmin + 0.6 * (1 - vmin)
            text = "n/a" if np.isnan(v) else f"{v:.3f}" + (f"\n({dry[i, j]} dry)" if dry[i, j] else "")
            ax.text(j, i, text, ha="center", va="center", fontsize=7, color="w" if dark else "k")
    ax.set_xticks(range(len(xv)), [str(v) for v in xv])
    ax.set_yticks(range(len(yv)), [str(v) for v in yv])
    return im


def convergence_figure(levels, obs=None, window=None, data_dir=None, reference=None) -> Figure:
    """W* [-] against the particle spacing dp [mm] per gauge; one line per other-axes combination.

    The Capasso-case analogue of :func:`analysis.spheric.wstar_resolution_figure`: one panel per
    gauge, one line per combination of the non-resolution axes (e.g. kappa and bc), dp from
    coarse (left) to fine (right). A reference run (no measured data) is left out: its W* is 1
    by construction. The caption names the reference.
    """
    da = as_dataarray(levels, "water_level")
    rows, ref_params, ref_desc = wstar_per_run(da, obs, window, data_dir, reference)
    rows = [row for row in rows if row.params != ref_params]
    gauges = list(rows[0].wstar) if rows else []
    if not gauges:
        raise ValueError("no run to compare with the reference (convergence figure needs two)")
    others = [a for a in run_axes(da) if a not in ("n_p", "dp")]
    ncol = min(3, len(gauges))
    nrow = -(-len(gauges) // ncol)
    fig = Figure(figsize=(3.0 * ncol + 0.6, 2.6 * nrow + 0.8), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrow, ncol, sharex=True, sharey=True, squeeze=False)).ravel()
    s = wall_thickness(da.attrs)
    lines = _lines_by(rows, others)
    groups = [{a: line[0].params[a] for a in others if a in line[0].params} for line in lines.values()]
    styles = dict(zip(lines, run_styles(groups, s)))     # bc's colour family, kappa's dashes
    for ax, gauge in zip(axes, gauges):
        _draw_convergence_panel(ax, gauge, lines, s, styles)
    axes[0].invert_xaxis()   # shared x: finer resolution to the right in every panel
    for ax in axes[len(gauges):]:
        ax.set_visible(False)
    for ax in axes[::ncol]:
        ax.set_ylabel("W* [-]")
    for ax in axes[max(len(gauges) - ncol, 0):len(gauges)]:
        ax.set_xlabel("dp [mm]")
        ax.xaxis.set_tick_params(labelbottom=True)   # bottom of its column, even above a gap
    axes[0].legend(fontsize=6)
    fig.suptitle("index of agreement W* of the water levels against resolution",
                 fontsize=TITLE_SIZE)
    dry_note = (" Open markers: the run's level is constant (dry) over the whole window at that gauge,"
                " so that its W* is set by the reference alone." if any(row.dry for row in rows) else "")
    add_caption(fig, f"W* (paper eq. 17) vs {ref_desc}; the reference run itself is not drawn." + dry_note)
    return fig


def _draw_convergence_panel(ax, gauge: str, lines: Mapping[str, list], s: float, styles: Mapping[str, dict]) -> None:
    """One line per group, dp [mm] on x (dp = s / n_p where the run has no dp), open markers
    where the run is dry throughout at the gauge; a note where no run has a finite W*."""
    finite = False
    for label, line in lines.items():
        line = sorted(line, key=lambda row: -dp_of(row.params, s))
        dp_mm = [dp_of(row.params, s) * 1e3 for row in line]
        w = [row.wstar[gauge] for row in line]
        finite = finite or bool(np.isfinite(w).any())
        (drawn,) = ax.plot(dp_mm, w, marker="o", ms=3, lw=1.0, label=label, **styles[label])
        dry = [k for k, row in enumerate(line) if gauge in row.dry]
        if dry:   # a scatter, not a line: the lines stay one per group
            ax.scatter([dp_mm[k] for k in dry], [w[k] for k in dry], s=16, facecolors="white",
                       edgecolors=drawn.get_color(), linewidths=1.0, zorder=3)
    if not finite:
        ax.text(0.5, 0.5, "no finite W*\n(gauge dry in the window?)", transform=ax.transAxes,
                ha="center", va="center", fontsize=7, color="0.4")
    ax.set_title(f"gauge {gauge}", fontsize=TITLE_SIZE)
    ax.set(ylim=(0.0, 1.02))
    ax.grid(alpha=0.3)


def _lines_by(rows, axes: Sequence[str]) -> dict[str, list]:
    """Runs grouped by their values of ``axes``: {label: [RunAgreement, ...]}."""
    groups: dict[str, list] = {}
    for row in rows:
        label = run_label({a: row.params[a] for a in axes if a in row.params}) if axes else "runs"
        groups.setdefault(label, []).append(row)
    return groups


def save_wstar_heatmap(levels, path, x_axis: str, y_axis: str, **kwargs) -> Path:
    """Write :func:`wstar_heatmap_figure` (same keyword arguments) to ``path``; returns it."""
    return atomic_savefig(wstar_heatmap_figure(levels, x_axis, y_axis, **kwargs), path, DPI)


def save_convergence_figure(levels, path, **kwargs) -> Path:
    """Write :func:`convergence_figure` (same keyword arguments) to ``path``; returns it."""
    return atomic_savefig(convergence_figure(levels, **kwargs), path, DPI)
