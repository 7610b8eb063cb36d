"""What a run is compared with: measured data when available, else the sweep's finest run.

Used by :mod:`analysis.tables`, :mod:`analysis.figures` and :mod:`analysis.wstar_figures`
so that they all state the same reference.
"""
from __future__ import annotations

import xarray as xr

from . import experimental
from .runs import as_dataarray, finest_run


def resolve_reference(da: xr.DataArray, obs, var: str, data_dir=None, among=None):
    """Return ``(ref, description, ref_params, notes)`` for the runs in ``da``.

    ``obs``: a measured Dataset/DataArray, a case name (loaded with
    :func:`analysis.experimental.load_case` if :func:`~analysis.experimental.has_case_data`,
    otherwise ignored with a note), or None. Without measured data ``ref`` is the finest run of
    ``da`` (:func:`analysis.runs.finest_run`) and ``ref_params`` its parameters; with measured
    data ``ref_params`` is None. ``ref`` is a DataArray with dims (time, station). ``among``
    (config ``analysis.reference``, axis values such as ``{"bc": "mdbc"}``) limits the choice of
    the reference run; measured data, when present, take precedence over it (a note says so).
    """
    notes: list[str] = []
    if isinstance(obs, str):
        case = obs
        if experimental.has_case_data(case, data_dir):
            obs = experimental.load_case(case, data_dir)
        else:
            obs = None
            notes.append(f"no measured data for case {case!r} in {experimental.data_dir(data_dir)} "
                         f"(see data/experimental/{case}/manifest.yaml)")
    if obs is not None:
        ref = as_dataarray(obs, var)
        attrs = obs.attrs if isinstance(obs, xr.Dataset) else ref.attrs
        case = attrs.get("case", "")
        if among:
            notes.append(f"analysis.reference {dict(among)} not used: the measured data are the "
                         "reference")
        return ref, f"the measured data{f' ({case})' if case else ''}", None, notes
    params, run, desc = finest_run(da, among)
    notes.append(f"No measured data available: every run is compared with the {desc}; "
                 "its own row is marked 'reference' (W* = 1 by construction)")
    return run, f"the {desc} (no measured data available)", params, notes


def preload(obs, data_dir=None):
    """Load a case name once (when its files exist) so repeated comparisons reuse the Dataset.

    Anything else, and a case name whose files are absent, is returned unchanged (so that
    :func:`resolve_reference` can still say which case was missing).
    """
    if isinstance(obs, str) and experimental.has_case_data(obs, data_dir):
        return experimental.load_case(obs, data_dir)
    return obs
