"""SPHERIC Test 2 validation tables: every run of a sweep beside the DualSPHysics reference run.

Source of the comparison: issue 7 of this project (the DualSPHysics v5.4 reference run, stored in
``data/experimental/spheric_test2/dualsphysics_v5.4.yaml``) and the SPHERIC Test 2 measurements
(Kleefsman et al. 2005, J. Comput. Phys. 206, 363; docs/case-geometry.md section 2). Metrics from
:func:`analysis.metrics.compare` on the measurement time base: W* = index of agreement
(Capasso et al. 2021 eq. 17; Willmott et al. 1985), Pearson r, RMSE, and the front arrival time
(first level above 0.01 m). The tables are laid out like the paper's: one row per run, one column per station.

- :func:`levels_table`: H1-H4 (W*, r, RMSE), arrival at H3, H2, H1, particle counts, steps and
  wall time, plus a row with the measured arrival times.
- :func:`pressures_table`: P1-P8 (W*, r, simulated over measured peak).
- :func:`wstar_resolution_figure`: W* at H1-H4 against dp, one line per other-axis value, the
  reference run as stars.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr
import yaml

from . import experimental
from .metrics import compare, mean_text
from .run_styles import run_styles
from .runs import as_dataarray, iter_runs, run_axes, run_label
from .tableformat import Table

GAUGES = ("H1", "H2", "H3", "H4")
ARRIVAL_GAUGES = ("H3", "H2", "H1")   # H4 lies in the reservoir and starts wet
PROBES = tuple(f"P{i}" for i in range(1, 9))
COST_KEYS = ("n_fluid", "n_boundary", "steps", "wall_time_s")
COUNT_COLUMNS = ("fluid particles", "boundary particles", "steps")
REFERENCE_FILE = (Path(__file__).resolve().parent.parent / "data" / "experimental" / "spheric_test2"
                  / "dualsphysics_v5.4.yaml")
METRIC_NOTE = ("W* = index of agreement (paper eq. 17; Willmott et al. 1985), r = Pearson correlation, "
               "RMSE in the station's units; metrics on the measurement time base")


def load_reference_run(path: str | Path | None = None) -> dict[str, Any]:
    """The DualSPHysics reference run (a mapping as in ``dualsphysics_v5.4.yaml``)."""
    path = Path(path or REFERENCE_FILE)
    with open(path, encoding="utf-8") as fh:
        ref = yaml.safe_load(fh)
    for key in ("run", "levels"):
        if key not in ref:
            raise ValueError(f"{path}: reference run needs the key {key!r}")
    return ref


def _cost_columns(diagnostics: xr.Dataset | None, params: dict[str, Any]) -> dict[str, float]:
    """Particle counts, steps and wall time of one run, read from the combined diagnostics."""
    out = dict.fromkeys(COST_KEYS, np.nan)
    if diagnostics is None:
        return out
    sel = {k: v for k, v in params.items() if k in diagnostics.dims}
    for key in COST_KEYS:
        if key in diagnostics:
            out[key] = float(diagnostics[key].sel(sel).values)
    return out


def _cost_row(costs: dict[str, float], t_end: float) -> dict[str, float]:
    wall = costs["wall_time_s"]
    return {"fluid particles": costs["n_fluid"], "boundary particles": costs["n_boundary"],
            "steps": costs["steps"], "wall time [s]": wall,
            "wall / simulated s": wall / t_end if t_end else np.nan}


def _diagnostics(data) -> xr.Dataset | None:
    if data is None or isinstance(data, xr.Dataset):
        return data
    with xr.open_dataset(data) as ds:
        return ds.load()


def levels_table(levels, diagnostics=None, obs=None, window=None, reference=None,
                 data_dir=None, name: str = "spheric_test2_levels") -> Table:
    """Water levels H1-H4 of every run and of the DualSPHysics reference, against measurements.

    ``levels``: combined dataset (or path) with ``water_level(<axes>, time, gauge)``;
    ``diagnostics``: combined diagnostics (``n_fluid``, ``n_boundary``, ``steps``,
    ``wall_time_s`` per run) or None; ``obs``: measured Dataset or None (loaded from the data
    directory); ``reference``: a reference-run mapping, a path, ``False`` for none, or None
    for :data:`REFERENCE_FILE`.
    """
    da = as_dataarray(levels, "water_level")
    obs = _measured(obs, data_dir)
    obs_da = as_dataarray(obs, "water_level")
    diag = _diagnostics(diagnostics)
    t_end = float(da.attrs.get("t_end", np.nan))
    rows, measured = [], {}
    for params, run in iter_runs(da):
        df = compare(run, obs_da, window).set_index("station")
        row = {"run": run_label(params), **params, **_cost_row(_cost_columns(diag, params), t_end)}
        for g in GAUGES:
            for key, label in (("w_star", "W*"), ("pearson_r", "r"), ("rmse", "RMSE [m]")):
                row[f"{g} {label}"] = df.at[g, key] if g in df.index else np.nan
        for g in ARRIVAL_GAUGES:
            row[f"{g} arrival [s]"] = df.at[g, "arrival_sim"] if g in df.index else np.nan
            if g in df.index:
                measured[g] = df.at[g, "arrival_obs"]
        rows.append(row)
    ref = _reference(reference)
    if ref is not None:
        rows.append(_reference_level_row(ref))
    rows.append({"run": "measured (Kleefsman et al. 2005)",
                 **{f"{g} arrival [s]": measured.get(g, np.nan) for g in ARRIVAL_GAUGES}})
    frame = pd.DataFrame(rows, columns=_columns(rows, run_axes(da)))
    for col in COUNT_COLUMNS:   # counts print as integers; n/a where a row has none
        frame[col] = frame[col].round().astype("Int64")
    caption = (f"SPHERIC Test 2 water levels against the measurements, {_window_text(window)}. "
               f"{METRIC_NOTE}. Arrival = first time the level exceeds 0.01 m. Wall time on the "
               "machine that ran the sweep (threads as configured).")
    return Table(name, caption, frame, _reference_notes(ref))


def pressures_table(pressures, obs=None, window=None, reference=None, data_dir=None,
                    name: str = "spheric_test2_pressures", pressure_mean=None) -> Table:
    """Pressures P1-P8 of every run (W*, r, simulated / measured peak) and the reference's W*.

    ``pressure_mean`` [s]: compare after a centred moving mean of that width on both series
    (analysis.metrics.centred_mean); None: as sampled. The caption says which.
    """
    da = as_dataarray(pressures, "pressure")
    obs = _measured(obs, data_dir)
    obs_da = as_dataarray(obs, "pressure")
    rows = []
    for params, run in iter_runs(da):
        df = compare(run, obs_da, window, mean_width=pressure_mean).set_index("station")
        row = {"run": run_label(params), **params}
        for p in PROBES:
            have = p in df.index
            row[f"{p} W*"] = df.at[p, "w_star"] if have else np.nan
            row[f"{p} r"] = df.at[p, "pearson_r"] if have else np.nan
            row[f"{p} peak ratio"] = (df.at[p, "peak_sim"] / df.at[p, "peak_obs"]
                                      if have and df.at[p, "peak_obs"] else np.nan)
        rows.append(row)
    ref = _reference(reference)
    if ref is not None:
        row = {"run": ref["run"], **_reference_axes(ref)}
        for p, entry in (ref.get("pressures") or {}).items():
            row[f"{p} W*"] = _num(entry.get("w_star"))
        rows.append(row)
    frame = pd.DataFrame(rows, columns=_columns(rows, run_axes(da)))
    caption = (f"SPHERIC Test 2 pressures on the box against the measurements, "
               f"{_window_text(window)}{'; ' + mean_text(pressure_mean) if pressure_mean else ''}. {METRIC_NOTE}. Peak ratio = simulated / "
               "measured maximum. n/a: the run reads no pressure there, or the value is not reported.")
    return Table(name, caption, frame, _reference_notes(ref))


def wstar_resolution_figure(table: Table, axis: str = "dp"):
    """W* at H1-H4 against the resolution ``axis`` [m] of :func:`levels_table` rows.

    One panel per gauge; one line per combination of the other sweep axes; the reference
    run (if in the table) as a star. Returns a :class:`matplotlib.figure.Figure`.
    """
    from .figures import Figure   # Agg backend set there

    frame = table.frame
    is_ref = frame["run"].str.contains("reference", case=False)
    runs = frame[~is_ref & frame[f"{GAUGES[0]} W*"].notna()]
    others = [c for c in runs.columns[1:runs.columns.get_loc("fluid particles")] if c != axis]
    fig = Figure(figsize=(9.0, 6.0), layout="constrained")
    for k, gauge in enumerate(GAUGES):
        ax = fig.add_subplot(2, 2, k + 1)
        groups = list(runs.groupby(others, sort=True)) if others else [((), runs)]
        styles = run_styles([dict(zip(others, np.atleast_1d(key))) for key, _ in groups])
        for (key, group), style in zip(groups, styles):
            group = group.sort_values(axis)
            label = ", ".join(f"{o}={v}" for o, v in zip(others, np.atleast_1d(key))) or "runs"
            ax.plot(group[axis] * 1e3, group[f"{gauge} W*"], marker="o", label=label, **style)
        for _, ref in frame[is_ref].iterrows():
            ax.plot(ref[axis] * 1e3, ref[f"{gauge} W*"], "k*", ms=11, label=ref["run"])
        ax.set(title=gauge, xlabel=f"{axis} [mm]", ylabel="W* [-]", ylim=(0.0, 1.0))
        ax.invert_xaxis()   # finer resolution to the right
        ax.grid(alpha=0.3)
    fig.axes[0].legend(fontsize=7, loc="lower right")
    fig.suptitle("SPHERIC Test 2: index of agreement with the measured water levels")
    return fig


def _measured(obs, data_dir) -> xr.Dataset:
    if obs is None or isinstance(obs, str):
        return experimental.load_case(obs or "spheric_test2", data_dir)
    return obs


def _reference(reference) -> dict[str, Any] | None:
    if reference is False:
        return None
    if isinstance(reference, dict):
        return reference
    return load_reference_run(reference)


def _reference_axes(ref: dict[str, Any]) -> dict[str, Any]:
    return {k: ref[k] for k in ("dp", "bc") if k in ref}


def _reference_level_row(ref: dict[str, Any]) -> dict[str, Any]:
    costs = {"n_fluid": ref.get("n_fluid", np.nan), "n_boundary": ref.get("n_boundary", np.nan),
             "steps": ref.get("steps", np.nan), "wall_time_s": ref.get("wall_time_s", np.nan)}
    row = {"run": ref["run"], **_reference_axes(ref),
           **_cost_row({k: _num(v) for k, v in costs.items()}, _num(ref.get("t_end")))}
    for g, entry in ref["levels"].items():
        row[f"{g} W*"] = _num(entry.get("w_star"))
        row[f"{g} r"] = _num(entry.get("pearson_r"))
        row[f"{g} RMSE [m]"] = _num(entry.get("rmse"))
        if g in ARRIVAL_GAUGES:
            row[f"{g} arrival [s]"] = _num(entry.get("arrival"))
    return row


def _reference_notes(ref) -> list[str]:
    if ref is None:
        return []
    return [f"row '{ref['run']}': reported reference simulation, not computed here"] + list(
        ref.get("notes") or [])


def _num(value) -> float:
    return float("nan") if value is None else float(value)


def _columns(rows: list[dict[str, Any]], axes: list[str]) -> list[str]:
    """``run``, the sweep axes, then every other column in first-seen order."""
    cols = ["run"] + list(axes)
    for row in rows:
        cols += [c for c in row if c not in cols]
    return cols


def _window_text(window) -> str:
    return (f"window {window[0]:g}-{window[1]:g} s" if window is not None
            else "over the overlap of run and measurement time ranges")
