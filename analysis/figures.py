"""Figures of the paper (Capasso et al. 2021, Water 13, 2133): Figs 5-10 and 13 (levels and local
error per gauge), Fig 11 (pressures on the obstacle), Fig 12 (total force), and the sweep's
diagnostics. The W* figures (heat map, convergence) are in :mod:`analysis.wstar_figures`.

Matplotlib with the Agg backend, PNG at 300 dpi, SI units on the axes, legends naming the run
parameters; titles stay short and provenance (the reference, what was averaged) goes into a
caption line under the axes (:func:`add_caption`). ``*_figure`` functions return a :class:`matplotlib.figure.Figure`; ``save_*``
functions write PNGs atomically (temporary name, then rename) and return the path(s).
Inputs are combined run datasets (docs/data-contracts.md section 2), DataArrays or netCDF paths; ``obs`` is
a measured Dataset, a case name, or None (then the sweep's finest run is the reference).
"""
from __future__ import annotations

import sys
import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

if "matplotlib.pyplot" not in sys.modules:
    matplotlib.use("Agg")
import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from ._atomic import atomic_savefig
from .metrics import centred_mean, local_error, to_common_time_base
from .reference import preload, resolve_reference
from .run_styles import run_styles
from .runs import as_dataarray, finest_run, iter_runs, matches, run_axes, run_label, wall_thickness

DPI = 300
RHO0 = 1000.0  # reference water density [kg/m^3] (docs/physics.md section 1)
GRAVITY = 9.81  # [m/s^2]
REFERENCE_ZORDER = 10  # the reference line is drawn over every run line (matplotlib default: 2)
TITLE_SIZE = 9
CAPTION_SIZE = 6


def _runs(da, runs: Sequence[Mapping] | None):
    """Existing runs of ``da`` matching any spec in ``runs`` (all runs if None)."""
    return [(p, r) for p, r in iter_runs(da)
            if runs is None or any(matches(p, s, da.attrs) for s in runs)]


def _styles(da) -> dict[str, dict]:
    """Each run's line style (:func:`analysis.run_styles.run_styles`) by its label, from every run
    of ``da``, so that a run looks the same in every figure of the sweep."""
    params = [p for p, _ in iter_runs(da)]
    return dict(zip((run_label(p) for p in params), run_styles(params, wall_thickness(da.attrs))))


def _tdim(da) -> str:
    return next(d for d in da.dims if str(d).startswith("time"))


def _xlim(ax, window):
    if window is not None:
        ax.set_xlim(*window)


def add_caption(fig: Figure, text: str) -> None:
    """Put ``text`` as a wrapped caption line under the axes (the layout leaves room for it).

    Long provenance (what the reference is, what was averaged) goes here, not into titles, so
    that titles stay short enough to fit inside the figure.
    """
    width_pt = fig.get_figwidth() * 72.0
    chars = max(20, int(width_pt / (0.55 * CAPTION_SIZE)) - 4)
    wrapped = textwrap.fill(text, chars)
    n_lines = wrapped.count("\n") + 1
    height = (n_lines * 1.35 * CAPTION_SIZE + 6) / (fig.get_figheight() * 72.0)
    fig.get_layout_engine().set(rect=(0.0, height, 1.0, 1.0 - height))
    fig.text(0.01, 0.004, wrapped, fontsize=CAPTION_SIZE, ha="left", va="bottom")


def levels_figure(levels, gauge: str, obs=None, runs=None, window=None, data_dir=None,
                  reference=None) -> Figure:
    """Water level at ``gauge`` for several runs vs the reference, local error panel below.

    Paper Figs 5-10 and 13. The error e_t = z_sph - z_ref (:func:`analysis.metrics.local_error`)
    is evaluated on the reference's times inside ``window`` (:func:`to_common_time_base`).
    The reference (measured data, else the finest run) is drawn once, in black, over the runs;
    a run that is the reference is not drawn again. The caption line says what the reference is.
    ``reference``: axis values that limit the choice of the reference run (``analysis.reference``).
    """
    da = as_dataarray(levels, "water_level")
    ref, ref_desc, ref_params, _ = resolve_reference(da, obs, "water_level", data_dir, reference)
    fig = Figure(figsize=(9.0, 5.5), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=[2.2, 1.0])
    has_ref = gauge in [str(g) for g in ref["gauge"].values]
    r = ref.sel(gauge=gauge) if has_ref else None
    styles = _styles(da)
    for params, run in _runs(da, runs):
        if params == ref_params:
            continue
        s = run.sel(gauge=gauge)
        (line,) = top.plot(s["time"], s, lw=1.0, label=run_label(params), **styles[run_label(params)])
        if has_ref:
            t, si, oi = to_common_time_base(s["time"].values, s.values, r[_tdim(r)].values,
                                            r.values, window)
            bottom.plot(t, local_error(si, oi), lw=0.8, color=line.get_color(), linestyle=line.get_linestyle())
    if has_ref:
        ref_label = "measured" if ref_params is None else f"reference: {run_label(ref_params)}"
        top.plot(r[_tdim(r)], r, color="k", lw=1.4, label=ref_label, zorder=REFERENCE_ZORDER)
    bottom.axhline(0.0, color="0.5", lw=0.6)
    top.set_ylabel("water level [m]")
    top.set_title(f"gauge {gauge}: water level and local error", fontsize=TITLE_SIZE)
    _legend_reference_first(top)
    bottom.set_ylabel("local error $e_t$ [m]")
    bottom.set_xlabel("time [s]")
    _xlim(bottom, window)
    reference = f"reference: {ref_desc}" if has_ref else f"no reference series at gauge {gauge}"
    add_caption(fig, f"{reference}; e_t = z_run - z_reference on the reference's time base.")
    return fig


def _legend_reference_first(ax) -> None:
    """Legend beside the axes (never over the data), the last-drawn (reference) line first."""
    handles, labels = ax.get_legend_handles_labels()
    if handles and handles[-1].get_zorder() == REFERENCE_ZORDER:
        handles, labels = handles[-1:] + handles[:-1], labels[-1:] + labels[:-1]
    ax.legend(handles, labels, fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0),
              borderaxespad=0.0)


def _figure_legend(fig: Figure, ax) -> None:
    """One legend for all panels, right of them (constrained layout makes room): inside a
    panel it hid the data it names. The reference (measured, or the reference run) first."""
    handles, labels = ax.get_legend_handles_labels()
    first = [k for k, h in enumerate(handles) if h.get_zorder() == REFERENCE_ZORDER]
    order = first + [k for k in range(len(handles)) if k not in first]
    fig.legend([handles[k] for k in order], [labels[k] for k in order], fontsize=6,
               loc="outside right upper")


def _reference_run(da, reference, drawn) -> tuple[dict | None, str]:
    """The run the levels' metrics and figures compare with when there are no measurements
    (:func:`analysis.runs.finest_run` with ``reference``, config ``analysis.reference``): its
    parameters and the caption's words for it; (None, "") with fewer than two runs, or when it
    is not among the ``drawn`` runs' parameters."""
    if len(list(iter_runs(da))) < 2:
        return None, ""
    params, _, desc = finest_run(da, reference)
    if params not in drawn:
        return None, ""
    return params, f" Black: the reference run, the {desc}, drawn over the others."


def _draw_run(ax, s, params, ref_params, styles):
    """One run's series in its style (``styles``: :func:`_styles`); the reference run in black
    over the others, labelled as such."""
    if ref_params is not None and params == ref_params:
        ax.plot(s["time"], s, color="k", lw=1.2, label=f"reference: {run_label(params)}",
                zorder=REFERENCE_ZORDER)
    else:
        ax.plot(s["time"], s, lw=0.9, label=run_label(params), **styles[run_label(params)])


def save_level_figures(levels, out_dir, obs=None, runs=None, window=None, gauges=None,
                       prefix: str = "levels", data_dir=None, reference=None) -> list[Path]:
    """One PNG per gauge, ``<out_dir>/<prefix>_<gauge>.png``; returns the paths."""
    da = as_dataarray(levels, "water_level")
    obs = preload(obs, data_dir)
    gauges = [str(g) for g in da["gauge"].values] if gauges is None else list(gauges)
    paths = []
    for g in gauges:
        fig = levels_figure(da, g, obs, runs, window, data_dir, reference)
        paths.append(atomic_savefig(fig, Path(out_dir) / f"{prefix}_{g}.png", DPI))
    return paths


# what each probe reading is (docs/measurements.md section 2), for the figure's caption
READINGS = {
    "pressure": "Fluid reading: Shepard-normalised SPH interpolation of the fluid's pressure at "
                "the probe point, probe_offset h in front of the face.",
    "wall_pressure": "Wall reading: kernel-weighted pressure of the first boundary layer at the "
                     "probe's point on the face. Under mDBC this is the fluid's pressure carried "
                     "to the wall (the load on it); under DBC it is the DBC particles' own "
                     "repulsion pressure, many times the load (docs/measurements.md).",
}


def _as_drawn(series, width):
    """A 1-D time series as a figure draws it: itself, or its centred moving mean of ``width`` [s]."""
    if not width:
        return series
    t = series[_tdim(series)].values
    return series.copy(data=centred_mean(t, series.values, width))


def pressure_figure(pressures, obs=None, probes=None, runs=None, h_still=None, window=None,
                    rho=RHO0, g=GRAVITY, variable="pressure", mean_width=None,
                    reference=None) -> Figure:
    """Probe pressures vs time for several runs (paper Fig 11), one panel per probe.

    ``variable``: the reading drawn, ``pressure`` (fluid) or ``wall_pressure`` (wall); a caption
    line says which. ``obs``: measured Dataset/DataArray with ``pressure`` (drawn in black) or
    None. With ``h_still`` [m] a dashed line marks the hydrostatic stillness pressure
    rho g (h_still - z) (0 where z > h_still), z = ``probe_z``. With ``mean_width`` [s] every
    series, measured and simulated, is drawn as its centred moving mean (as the metrics compare
    them with ``analysis.pressure_mean``), and the caption says so. Without measured pressures
    the reference run (:func:`_reference_run`; ``reference``: config ``analysis.reference``) is
    drawn in black over the others.
    """
    if variable not in READINGS:
        raise ValueError(f"variable={variable!r} is not a probe reading: use one of "
                         f"{', '.join(READINGS)}")
    da = as_dataarray(pressures, variable)
    names = [str(p) for p in da["probe"].values] if probes is None else list(probes)
    ref = as_dataarray(obs, "pressure") if obs is not None else None
    ncol = 2 if len(names) > 1 else 1
    nrow = -(-len(names) // ncol)
    fig = Figure(figsize=(9.0, 2.2 * nrow + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(nrow, ncol, sharex=True, squeeze=False)).ravel()
    run_list = _runs(da, runs)
    ref_params, ref_note = (_reference_run(da, reference, [p for p, _ in run_list]) if ref is None
                            else (None, ""))
    styles = _styles(da)
    for ax, name in zip(axes, names):
        if ref is not None and name in [str(p) for p in ref["probe"].values]:
            r = _as_drawn(ref.sel(probe=name), mean_width)
            ax.plot(r[_tdim(r)], r, color="k", lw=0.8, label="measured",
                    zorder=REFERENCE_ZORDER)
        for params, run in run_list:
            _draw_run(ax, _as_drawn(run.sel(probe=name), mean_width), params, ref_params, styles)
        if h_still is not None:
            if "probe_z" not in da.coords:
                raise ValueError("h_still given but the pressure data have no probe_z coordinate")
            z = float(da["probe_z"].sel(probe=name))
            ax.axhline(rho * g * max(h_still - z, 0.0), color="0.4", ls="--", lw=0.8,
                       label=f"hydrostatic rho g (h_still - z), h_still = {h_still:g} m")
        ax.set_title(f"probe {name}", fontsize=8)
        ax.set_ylabel("pressure [Pa]")
        _xlim(ax, window)
    for ax in axes[len(names):]:
        ax.set_visible(False)
    for ax in axes[max(len(names) - ncol, 0):len(names)]:
        ax.set_xlabel("time [s]")
    _figure_legend(fig, axes[0])
    averaged = (f" Every series is drawn as its centred {mean_width:g} s moving mean "
                "(analysis.pressure_mean), as the metrics compare them." if mean_width else "")
    add_caption(fig, READINGS[variable] + averaged + ref_note)
    return fig


def force_figure(forces, runs=None, window=None, reference=None) -> Figure:
    """Total fluid force on the obstacle, x/y/z components, for several runs (paper Fig 12);
    the reference run (:func:`_reference_run`) in black over the others."""
    da = as_dataarray(forces, "force")
    run_list = _runs(da, runs)
    ref_params, ref_note = _reference_run(da, reference, [p for p, _ in run_list])
    styles = _styles(da)
    comps = [str(c) for c in da["component"].values]
    fig = Figure(figsize=(9.0, 1.9 * len(comps) + 0.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(len(comps), 1, sharex=True, squeeze=False)).ravel()
    for params, run in run_list:
        for ax, c in zip(axes, comps):
            _draw_run(ax, run.sel(component=c), params, ref_params, styles)
    for ax, c in zip(axes, comps):
        ax.set_ylabel(f"$F_{c}$ [N]")
        _xlim(ax, window)
    axes[-1].set_xlabel("time [s]")
    _figure_legend(fig, axes[0])
    axes[0].set_title("total force of the fluid on the obstacle", fontsize=8)
    if ref_note:
        add_caption(fig, ref_note.strip())
    return fig


HATCHES = {"--": "///", ":": "...", "-.": "xx"}   # bar hatch per line dash pattern (solid: none)
# (variable, panel title, y label) of the diagnostics figure's time series
DIAGNOSTIC_SERIES = (("fluid_mass", "fluid mass", "fluid mass [kg]"),
                     ("kinetic_energy", "kinetic energy", "kinetic energy [J]"),
                     ("dt", "dt", "time step dt [s]"),
                     ("fluid_in_solids", "fluid inside solids (penetration)", "share of the fluid [%]"),
                     ("excluded", "fluid excluded (lost)", "particles [-]"))


def _diagnostic_series(ds: xr.Dataset, var: str, params: Mapping) -> xr.DataArray:
    """One run's series as drawn: dt without its t = 0 value (0, before the first step: no log);
    the penetration count as a share of the run's fluid particles."""
    s = _select(ds[var], params).dropna("time", how="all")
    if var == "dt":
        return s.where(s > 0)
    if var == "fluid_in_solids":
        return 100.0 * s.where(s >= 0) / float(_select(ds["n_fluid"], params))  # -1: not recorded
    return s


def diagnostics_figure(diagnostics) -> Figure:
    """Per-run health of a sweep: fluid mass [kg], kinetic energy [J], dt [s], the fluid inside
    solids [% of the fluid] and the fluid excluded [particles] against time, and the wall time
    [s] per run (one bar per run, same colour as its lines). A series the dataset lacks (run
    files older than it) gets a panel that says so."""
    ds = diagnostics if isinstance(diagnostics, xr.Dataset) else _open(diagnostics)
    fig = Figure(figsize=(10.5, 6.5), layout="constrained")
    axes = fig.subplots(2, 3).ravel()
    runs = list(iter_runs(ds["fluid_mass"]))
    styles = run_styles([p for p, _ in runs], wall_thickness(ds.attrs))
    for ax, (var, title, ylabel) in zip(axes, DIAGNOSTIC_SERIES):
        ax.set_title(title, fontsize=TITLE_SIZE)
        ax.set(xlabel="time [s]", ylabel=ylabel)
        if var not in ds or (var == "fluid_in_solids" and "n_fluid" not in ds):
            ax.text(0.5, 0.5, "not in these run files", transform=ax.transAxes, ha="center", fontsize=7)
            continue
        for k, (params, _) in enumerate(runs):
            s = _diagnostic_series(ds, var, params)
            ax.plot(s["time"], s, lw=0.9, label=run_label(params), **styles[k])
    axes[2].set_yscale("log")
    _mass_axis(axes[0])
    wall = [float(_select(ds["wall_time_s"], p)) for p, _ in runs]
    bars = axes[5].barh(range(len(runs)), wall, color=[st["color"] for st in styles])
    for bar, st in zip(bars, styles):      # the lines' dash pattern as a hatch
        bar.set_hatch(HATCHES.get(st["linestyle"]))
    axes[5].set_yticks(range(len(runs)), [str(k + 1) for k in range(len(runs))], fontsize=6)
    axes[5].invert_yaxis()
    axes[5].set(xlabel="wall time [s]", ylabel="run (legend order)")
    axes[5].set_title("wall time per run", fontsize=TITLE_SIZE)
    axes[0].legend(fontsize=5)
    fig.suptitle("sweep diagnostics per run", fontsize=TITLE_SIZE)
    return fig


def _mass_axis(ax) -> None:
    """Plain tick labels and at least +-1 % of the mass in view: a mass kept to round-off would
    otherwise get an axis of +-1e-11 kg under an offset label ('1e-11+1.875e1')."""
    ax.ticklabel_format(axis="y", style="plain", useOffset=False)
    lo, hi = ax.get_ylim()
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo)
    half = max(half, 0.01 * abs(mid))
    ax.set_ylim(mid - half, mid + half)


def _open(path) -> xr.Dataset:
    with xr.open_dataset(path) as ds:
        return ds.load()


def _select(da, params: Mapping) -> xr.DataArray:
    return da.sel({a: params[a] for a in run_axes(da)})


def save_pressure_figure(pressures, path, **kwargs) -> Path:
    """Write :func:`pressure_figure` (same keyword arguments) to ``path``; returns it."""
    return atomic_savefig(pressure_figure(pressures, **kwargs), path, DPI)


def save_force_figure(forces, path, **kwargs) -> Path:
    """Write :func:`force_figure` (same keyword arguments) to ``path``; returns it."""
    return atomic_savefig(force_figure(forces, **kwargs), path, DPI)


def save_diagnostics_figure(diagnostics, path) -> Path:
    """Write :func:`diagnostics_figure` to ``path``; returns it."""
    return atomic_savefig(diagnostics_figure(diagnostics), path, DPI)
