"""Runs inside a combined sweep dataset (docs/data-contracts.md section 2: runs stacked along sweep axes).

A combined dataset such as ``results/levels.nc`` holds e.g. ``water_level(n_p, kappa, bc, time,
gauge)``. Every dimension that is not a time dimension (``time`` or ``time_*``), ``gauge``,
``probe`` or ``component`` is a run axis, whatever its name. A grid point whose values are all
NaN is a run that does not exist (missing from the sweep or not yet run).

The resolution axis is ``n_p`` (dp = s / n_p) or ``dp`` [m]. s is the sweep's config key ``s``,
stored by the combine step as the dataset attribute ``sweep_s`` (:func:`wall_thickness`; 0.01 m,
the gate-wall thickness, when a dataset does not say).
"""
from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
import xarray as xr

DEFAULT_S = 0.01  # [m] the config key `s` (gate-wall thickness) where a dataset does not say
NON_RUN_DIMS = frozenset({"time", "gauge", "probe", "component"})


def is_run_dim(dim: str) -> bool:
    """True for a sweep-axis dimension (anything but time*, gauge, probe, component)."""
    return dim not in NON_RUN_DIMS and not dim.startswith("time")


def run_axes(obj: xr.DataArray | xr.Dataset) -> list[str]:
    """Run-axis dimension names of a DataArray/Dataset, in their dimension order."""
    return [str(d) for d in obj.dims if is_run_dim(str(d))]


def as_dataarray(obj, var: str) -> xr.DataArray:
    """``obj`` if it is a DataArray, else ``obj[var]`` (a Dataset or a path to a netCDF file).

    The Dataset's global attributes are merged into the DataArray's (variable attributes win).
    """
    if isinstance(obj, xr.DataArray):
        return obj
    if not isinstance(obj, xr.Dataset):
        with xr.open_dataset(obj) as ds:
            obj = ds.load()
    if var not in obj:
        raise KeyError(f"variable {var!r} not in dataset (has {list(obj.data_vars)})")
    da = obj[var].copy(deep=False)
    da.attrs = {**obj.attrs, **da.attrs}  # global run parameters stay visible to matches()
    return da


def _py(value: Any) -> Any:
    value = value.item() if hasattr(value, "item") else value
    return value.decode() if isinstance(value, bytes) else value


def run_params(sub: xr.DataArray, axes: list[str]) -> dict[str, Any]:
    """Parameters of one selected run: its axis values plus scalar non-index coordinates."""
    params = {a: _py(sub[a].values) for a in axes}
    for name, coord in sub.coords.items():
        if name not in params and coord.ndim == 0 and is_run_dim(str(name)):
            params[str(name)] = _py(coord.values)
    return params


def is_missing(sub: xr.DataArray) -> bool:
    """True if the run holds no finite value at all."""
    return not bool(np.isfinite(sub.values).any())


def iter_runs(da: xr.DataArray, include_missing: bool = False
              ) -> Iterator[tuple[dict[str, Any], xr.DataArray]]:
    """Yield ``(params, run)`` for every grid point, in coordinate (C) order.

    ``run`` has only the non-run dimensions left; time samples where the run is all-NaN (e.g.
    from an outer join of runs with different output times) are dropped. Missing runs are
    skipped unless ``include_missing``.
    """
    axes = run_axes(da)
    for idx in itertools.product(*(range(da.sizes[a]) for a in axes)):
        sub = da.isel(dict(zip(axes, idx)))
        if is_missing(sub):
            if include_missing:
                yield run_params(sub, axes), sub
            continue
        tdims = [d for d in sub.dims if str(d).startswith("time")]
        for td in tdims:
            sub = sub.dropna(td, how="all")
        yield run_params(sub, axes), sub


def constant_gauges(sub: xr.DataArray, window=None) -> list[tuple[str, float]]:
    """(gauge, value) for each gauge at which the run's series is constant over ``window``
    ((t0, t1) [s] on the run's ``time``; None: all of it), ignoring NaN samples.

    For a water level that is a gauge dry throughout (0 m). Pearson r and the printed R* divide
    by the series' spread, so they are undefined there; W* stays defined, but then measures only
    how much the reference itself varies (docs/metrics.md, "Edge cases").
    """
    t = sub["time"].values
    inside = np.ones(t.shape, bool) if window is None else (t >= window[0]) & (t <= window[1])
    flat = []
    for name in [str(g) for g in sub["gauge"].values]:
        vals = sub.sel(gauge=name).values[inside]
        if is_constant(vals):
            flat.append((name, float(vals[np.isfinite(vals)][0])))
    return flat


def is_constant(values) -> bool:
    """True if the finite samples of ``values`` exist and are all equal (NaN samples ignored)."""
    finite = np.asarray(values, float)
    finite = finite[np.isfinite(finite)]
    return bool(finite.size) and np.ptp(finite) == 0.0


def wall_thickness(attrs: Mapping | None) -> float:
    """s [m] of dp = s / n_p: a combined dataset's ``sweep_s`` attribute, else :data:`DEFAULT_S`."""
    value = (attrs or {}).get("sweep_s")
    return DEFAULT_S if value is None else float(value)


def dp_of(params: Mapping[str, Any], s: float = DEFAULT_S) -> float:
    """Particle spacing dp [m] of a run: ``dp`` if given, else s / n_p; NaN if neither."""
    if "dp" in params:
        return float(params["dp"])
    if "n_p" in params:
        return s / float(params["n_p"])
    return float("nan")


def _fmt(value: Any) -> str:
    return str(round(value, 10)) if isinstance(value, float) else str(value)


def run_label(params: Mapping[str, Any]) -> str:
    """Short legend/table label, e.g. ``n_p=3 (dp=3.33 mm), kappa=1, bc=mdbc``."""
    parts = []
    for key, value in params.items():
        if key == "dp" and "n_p" in params:
            continue
        text = f"{key}={_fmt(value)}"
        if key == "n_p":
            text += f" (dp={dp_of(params) * 1e3:.3g} mm)"
        elif key == "dp":
            text = f"dp={float(value) * 1e3:.3g} mm"
        parts.append(text)
    return ", ".join(parts) if parts else "single run"


def _match(value: Any, wanted: Any) -> bool:
    if isinstance(wanted, str) or isinstance(value, str):
        return str(value) == str(wanted)
    return bool(np.isclose(float(value), float(wanted), rtol=1e-9, atol=1e-12))


def matches(params: Mapping[str, Any], spec: Mapping[str, Any], attrs: Mapping = None) -> bool:
    """True if a run's params (else the dataset ``attrs``) satisfy ``spec``.

    ``n_p`` in a spec also matches a ``dp`` value (dp = s / n_p). A spec key that is neither a
    run parameter nor a dataset attribute does not constrain.
    """
    known = {**(attrs or {}), **params}
    for key, wanted in spec.items():
        if key in known:
            if not _match(known[key], wanted):
                return False
        elif key == "n_p" and "dp" in known:
            if not _match(known["dp"], wall_thickness(attrs) / float(wanted)):
                return False
    return True


def unconstrained_keys(da: xr.DataArray, spec: Mapping[str, Any]) -> list[str]:
    """Spec keys that the dataset cannot check (no such axis, coordinate or attribute)."""
    known = set(run_axes(da)) | {str(c) for c in da.coords} | set(da.attrs)
    return [k for k in spec if k not in known and not (k == "n_p" and "dp" in known)]


def select_runs(da: xr.DataArray, spec: Mapping[str, Any]
                ) -> list[tuple[dict[str, Any], xr.DataArray]]:
    """All existing runs matching ``spec`` (axes not in the spec may take any value)."""
    return [(p, r) for p, r in iter_runs(da) if matches(p, spec, da.attrs)]


def finest_run(da: xr.DataArray, among: Mapping[str, Any] | None = None
               ) -> tuple[dict[str, Any], xr.DataArray, str]:
    """The finest existing run: smallest dp (largest n_p); ties -> first in coordinate order.

    ``among`` (config key ``analysis.reference``, e.g. ``{"bc": "mdbc", "kappa": 1.2}``) limits
    the choice to the runs with those axis values. Returns ``(params, run, description)``; the
    description says how it was chosen. Raises ``ValueError`` if no run with data matches,
    naming what was asked for and which values the runs have.
    """
    among = dict(among or {})
    _check_reference_keys(da, among)
    runs = select_runs(da, among) if among else list(iter_runs(da))
    if not runs:
        if among:
            have = "; ".join(run_label(p) for p, _ in iter_runs(da)) or "none"
            raise ValueError(f"analysis.reference: no run with data has {run_label(among)} "
                             f"(runs with data: {have})")
        raise ValueError(f"no run with data in {da.name!r}")
    s = wall_thickness(da.attrs)
    dps = np.array([dp_of(p, s) for p, _ in runs])
    if np.all(np.isnan(dps)):
        params, run = runs[0]
        how = "no resolution axis (n_p/dp): first run in coordinate order"
    else:
        params, run = runs[int(np.nanargmin(dps))]
        how = "smallest dp, i.e. largest n_p; ties broken by the first value of the other axes"
    if among:
        how = f"among the runs with {run_label(among)} (analysis.reference): {how}"
    return params, run, f"finest run [{run_label(params)}] ({how})"


def _check_reference_keys(da: xr.DataArray, among: Mapping[str, Any]) -> None:
    """A reference key must be a run axis (n_p and dp name the same axis)."""
    axes = run_axes(da)
    for key in among:
        if key not in axes and not (key in ("n_p", "dp") and {"n_p", "dp"} & set(axes)):
            raise ValueError(f"analysis.reference: {key!r} is not a run axis of the results "
                             f"(run axes: {', '.join(axes) or 'none'})")
