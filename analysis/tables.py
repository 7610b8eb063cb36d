"""The paper's Tables 1-4 and a SPHERIC Test 2 summary, built from combined run datasets.

Source: Capasso et al. (2021), Water 13, 2133, Tables 1-4 (docs/metrics.md section 5). Metrics from
:mod:`analysis.metrics` (paper eqs. 16-18): W* = index of agreement (eq. 17, Willmott et al.
1985); "Pearson r" = the linear correlation coefficient; "R* as printed" = the paper's R*
formula exactly as printed (not a correlation). Each table is built from the runs that exist; a requested run that is missing
gives a row with status ``missing`` and a note. Without measured data (e.g. capasso2021 without
the user's files) every run is compared with the finest run of the sweep, and the caption says so.

Rows: one per run (Tables 1-4: metric columns ``<station> W*`` ...), or one per run and station
(:func:`spheric_summary`).
"""
from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from . import experimental
from .metrics import compare, mean_text
from .reference import preload, resolve_reference
from .runs import (as_dataarray, constant_gauges, iter_runs, run_axes, run_label, select_runs,
                   unconstrained_keys)
from .table_roles import ROLE_SPECS
from .tableformat import FORMATS, Table

METRIC_NAMES = {"w_star": "W*", "pearson_r": "Pearson r", "r_star_printed": "R* as printed"}
METRIC_NOTE = ("W* = index of agreement, paper eq. 17 (the absolute-value index of Willmott et "
               "al. 1985, J. Geophys. Res. 90(C5), 8995); 'Pearson r' = "
               "Pearson linear correlation coefficient (population std); 'R* as printed' = the "
               "paper's R* exactly as printed, with |z_s - z_e| in the numerator (not a correlation)")

# Tables 1-3 are defined by their role (analysis.table_roles), resolved on the grid that ran.
PAPER_TABLE_NAMES = tuple(ROLE_SPECS)


DEFAULT_UNITS = {"water_level": "m", "pressure": "Pa", "force": "N"}


def _units(da: xr.DataArray) -> str:
    """The ``units`` attribute, else the docs/data-contracts.md unit of the variable's name."""
    return str(da.attrs.get("units") or DEFAULT_UNITS.get(str(da.name), ""))


def _wide_row(params, run, ref_da, ref_params, stations, window, status, notes):
    row: dict[str, Any] = {"run": run_label(params), **params}
    sub = None
    if run is not None:
        have = [s for s in stations if s in [str(g) for g in run["gauge"].values]]
        for s in sorted(set(stations) - set(have)):
            notes.append(f"gauge {s} not in run {run_label(params)}")
        if have:
            sub = run.sel(gauge=have)
        if ref_params is not None and params == ref_params:
            status = "reference"
    df = compare(sub, ref_da, window) if sub is not None else pd.DataFrame(columns=["station"])
    if sub is not None and status != "reference":
        _note_constant_series(sub, params, window, notes)
    row["status"] = status
    row["t0 [s]"] = float(df["t0"].min()) if len(df) else np.nan
    row["t1 [s]"] = float(df["t1"].max()) if len(df) else np.nan
    units = _units(run) if run is not None else _units(ref_da)
    by_station = df.set_index("station") if len(df) else None
    for s in stations:
        for key, label in METRIC_NAMES.items():
            row[f"{s} {label}"] = (by_station.at[s, key] if by_station is not None
                                   and s in by_station.index else np.nan)
        row[f"{s} RMSE [{units}]"] = (by_station.at[s, "rmse"] if by_station is not None
                                      and s in by_station.index else np.nan)
    return row


def _note_constant_series(sub: xr.DataArray, params, window, notes: list) -> None:
    """Say where a run's series is constant over the window (a gauge dry throughout): Pearson r
    and the printed R* are n/a there (:func:`analysis.runs.constant_gauges`)."""
    flat = [f"{name} = {value:g} {_units(sub)}" for name, value in constant_gauges(sub, window)]
    if flat:
        notes.append(f"run {run_label(params)} is constant over the window at {', '.join(flat)} "
                     "(a level of 0 m: dry throughout). Pearson r and R* as printed divide by "
                     "its spread, so they are n/a there")


def _caption(title, ref_desc, window, extra=""):
    win = (f"window {window[0]:g}-{window[1]:g} s" if window is not None
           else "window = overlap of run and reference time ranges (t0/t1 columns)")
    return f"{title}. Agreement with {ref_desc}; {win}. {METRIC_NOTE}.{extra}"


def paper_table(name: str, levels, obs=None, window=None, spec: Mapping | None = None,
                data_dir=None, reference: Mapping | None = None) -> Table:
    """Build one of the paper's Tables 1-3 (``name`` in :data:`PAPER_TABLE_NAMES`, its rows
    chosen by the table's role on the grid of ``levels``: :mod:`analysis.table_roles`), or the
    table that ``spec`` describes (``{"title", "stations", "runs": [{axis: value}, ...]}``).

    ``levels``: combined dataset / DataArray / netCDF path with ``water_level(<axes>, time,
    gauge)``. ``obs``: measured Dataset/DataArray, a case name (loaded if its files exist), or
    None (compare with the finest run). ``window=(t0, t1)`` [s] or None. ``reference``: axis
    values that limit the choice of the reference run (config ``analysis.reference``; see
    :func:`analysis.runs.finest_run`). Axes not named in a run spec may take any value: every
    matching run gets its own row.
    """
    da = as_dataarray(levels, "water_level")
    spec = dict(spec or ROLE_SPECS[name](da))
    ref_da, ref_desc, ref_params, notes = resolve_reference(da, obs, "water_level", data_dir,
                                                            reference)
    rows = []
    for run_spec in spec["runs"]:
        loose = unconstrained_keys(da, run_spec)
        if loose:
            notes.append(f"axis {', '.join(loose)} not in the results: not constrained for "
                         f"{run_label(run_spec)}")
        found = select_runs(da, run_spec)
        if not found:
            notes.append(f"run {run_label(run_spec)} is missing from the results")
            rows.append(_wide_row(dict(run_spec), None, ref_da, ref_params, spec["stations"],
                                  window, "missing", notes))
        for params, run in found:
            rows.append(_wide_row(params, run, ref_da, ref_params, spec["stations"], window,
                                  "ok", notes))
    extra = " Axes not fixed by the table vary across rows." if run_axes(da) else ""
    return Table(name, _caption(spec["title"], ref_desc, window, extra), pd.DataFrame(rows),
                 list(dict.fromkeys(notes)))


def _excluded(ran: xr.DataArray | None, params: Mapping[str, Any], axes: list[str]) -> bool:
    """Whether the sweep left this grid point out on purpose (``has_run`` 0 in the combined data)."""
    if ran is None or not all(a in ran.dims for a in axes):
        return False
    return int(ran.sel({a: params[a] for a in axes}).item()) == 0


def table4(levels, obs=None, window=None, data_dir=None, ran: xr.DataArray | None = None,
           reference: Mapping | None = None) -> Table:
    """Table 4: every gauge for every run of the grid, plus the mean over gauges per run.

    ``ran``: the combined data's ``has_run`` (1 where the grid point was run, 0 where the sweep's
    ``exclude`` left it out); excluded points get no row, a run that should exist but does not
    gets a row with status ``missing``.
    """
    da = as_dataarray(levels, "water_level")
    ref_da, ref_desc, ref_params, notes = resolve_reference(da, obs, "water_level", data_dir,
                                                            reference)
    stations = [str(g) for g in da["gauge"].values]
    rows = []
    axes = run_axes(da)
    for params, run in iter_runs(da, include_missing=True):
        missing = not np.isfinite(run.values).any()
        if missing and _excluded(ran, params, axes):
            continue
        if missing:
            notes.append(f"run {run_label(params)} is missing from the results")
        row = _wide_row(params, None if missing else run, ref_da, ref_params, stations, window,
                        "missing" if missing else "ok", notes)
        for label in list(METRIC_NAMES.values()) + [f"RMSE [{_units(da)}]"]:
            vals = np.array([row[f"{s} {label}"] for s in stations], dtype=float)
            row[f"mean {label}"] = float(np.nanmean(vals)) if np.isfinite(vals).any() else np.nan
        rows.append(row)
    title = "Table 4: every gauge for every run, with the mean over gauges"
    return Table("table4", _caption(title, ref_desc, window), pd.DataFrame(rows),
                 list(dict.fromkeys(notes)))


def paper_tables(levels, obs=None, window=None, data_dir=None,
                 reference: Mapping | None = None) -> dict[str, Table]:
    """Tables 1-4 as a dict ``{"table1": Table, ...}`` (see :func:`paper_table`).

    A combined dataset's ``has_run`` (or that of the netCDF file, read once) tells Table 4 which
    grid points the sweep excluded.
    """
    if isinstance(levels, (str, os.PathLike)):
        with xr.open_dataset(levels) as ds:
            levels = ds.load()
    ran = levels["has_run"] if isinstance(levels, xr.Dataset) and "has_run" in levels else None
    da = as_dataarray(levels, "water_level")
    obs = preload(obs, data_dir)
    tables = {n: paper_table(n, da, obs, window, data_dir=data_dir, reference=reference)
              for n in PAPER_TABLE_NAMES}
    tables["table4"] = table4(da, obs, window, data_dir, ran, reference)
    return tables


def write_tables(tables: Mapping[str, Table] | Iterable[Table], out_dir: str | os.PathLike,
                 formats=FORMATS) -> list[Path]:
    """Write each table as ``<out_dir>/<name>.csv|md|tex`` (atomically); returns all paths."""
    items = tables.values() if isinstance(tables, Mapping) else tables
    return [p for t in items for p in t.write(out_dir, formats)]


SUMMARY_COLUMNS = ["run", "quantity", "station", "units", "status", "n", "t0 [s]", "t1 [s]",
                   "W*", "Pearson r", "R* as printed", "RMSE", "peak sim", "peak exp",
                   "peak time error [s]", "arrival sim [s]", "arrival exp [s]",
                   "arrival error [s]"]
_SUMMARY_MAP = {"n": "n", "t0": "t0 [s]", "t1": "t1 [s]", "w_star": "W*",
                "pearson_r": "Pearson r", "r_star_printed": "R* as printed", "rmse": "RMSE",
                "peak_sim": "peak sim", "peak_obs": "peak exp",
                "peak_time_error": "peak time error [s]", "arrival_sim": "arrival sim [s]",
                "arrival_obs": "arrival exp [s]", "arrival_error": "arrival error [s]"}


def spheric_summary(levels=None, pressures=None, obs=None, window=None,
                    extra_rows: Iterable[Mapping[str, Any]] = (), data_dir=None,
                    name: str = "spheric_test2_summary", pressure_mean=None) -> Table:
    """SPHERIC Test 2 summary: one row per run and station over H1-H4 and P1-P8.

    ``levels``/``pressures``: combined datasets (or DataArrays / paths) with
    ``water_level(<axes>, time, gauge)`` and ``pressure(<axes>, time, probe)``; either may be
    None. ``obs`` defaults to ``load_case("spheric_test2", data_dir)``. Arrival times (first
    exceedance of 0.01 m) are given for gauges only. ``extra_rows``: reference rows appended
    as given, e.g. ``{"run": "DualSPHysics (ref.)", "quantity": "water_level", "station": "H2",
    "W*": 0.95}``; keys must be among :data:`SUMMARY_COLUMNS` or run-axis names.
    ``pressure_mean`` [s]: the pressures (not the levels) are compared after a centred moving
    mean of that width on both series (analysis.metrics.centred_mean).
    """
    if obs is None or isinstance(obs, str):
        obs = experimental.load_case(obs or "spheric_test2", data_dir)
    rows, notes, axes = [], [], []
    for data, var in ((levels, "water_level"), (pressures, "pressure")):
        if data is None:
            continue
        da = as_dataarray(data, var)
        axes += [a for a in run_axes(da) if a not in axes]
        obs_da = as_dataarray(obs, var)
        for params, run in iter_runs(da, include_missing=True):
            if not np.isfinite(run.values).any():
                notes.append(f"{var}: run {run_label(params)} is missing from the results")
                continue
            width = pressure_mean if var == "pressure" else None
            for rec in compare(run, obs_da, window, mean_width=width).to_dict("records"):
                row = {"run": run_label(params), **params, "quantity": var,
                       "station": rec["station"], "units": _units(run), "status": "ok"}
                row.update({new: rec[old] for old, new in _SUMMARY_MAP.items()})
                rows.append(row)
    allowed = set(SUMMARY_COLUMNS) | set(axes)
    for extra in extra_rows:
        bad = set(extra) - allowed
        if bad:
            raise ValueError(f"unknown column(s) {sorted(bad)} in extra row; allowed: {SUMMARY_COLUMNS}")
        rows.append({"status": "reference (given)", **extra})
    cols = ["run"] + axes + SUMMARY_COLUMNS[1:]
    frame = pd.DataFrame(rows, columns=cols)
    caption = _caption("SPHERIC Test 2 summary over H1-H4 and P1-P8",
                       "the SPHERIC Test 2 measurements (Kleefsman et al. 2005)", window,
                       " Arrival = first time the level exceeds 0.01 m. RMSE in the row's units."
                       + (f" {mean_text(pressure_mean).capitalize()}." if pressure_mean else ""))
    return Table(name, caption, frame, list(dict.fromkeys(notes)))
