"""Agreement metrics per run and station: Snakemake script of rule ``metrics``.

Thin call into ``analysis``: every run of the combined levels and pressures (both probe readings) is compared with
the reference that ``analysis.reference.resolve_reference`` picks (the case's measured data when
present, else the sweep's finest run), with ``analysis.metrics.compare``. One CSV row per run,
quantity and station; the ``reference`` column says what each run was compared with. With
``analysis.pressure_mean`` the pressures (not the levels) are compared after a centred moving mean
of that width on both series; the ``mean_width_s`` column records it.
"""


import os
import sys

import pandas as pd

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (data_dir_or_none, pressure_mean_or_none, reference_or_none, setup_logging,  # noqa: E402
                     window_or_none)


# (input, variable): the fluid and the wall reading of the probes are both compared with the
# measured pressure (or, without one, with the same reading of the finest run)
QUANTITIES = (("levels", "water_level"), ("pressures", "pressure"), ("pressures", "wall_pressure"))
OPTIONAL = {"wall_pressure"}   # run files written before it existed lack it
MEASURED_AS = {"wall_pressure": "pressure"}


def has_variable(path, var: str) -> bool:
    import xarray as xr
    with xr.open_dataset(path) as ds:
        return var in ds


def measured_counterpart(obs, var: str):
    """The measured series to compare ``var`` with (renamed to ``var``), the case name when
    there are no measured data, or None when the data lack this quantity (then: finest run)."""
    if isinstance(obs, str):
        return obs
    measured = MEASURED_AS.get(var, var)
    if measured not in obs:
        return None
    return obs.rename({measured: var}) if measured != var else obs


def main(smk) -> None:
    log = setup_logging(smk.log[0], "metrics")
    from analysis import experimental
    from analysis._atomic import atomic_write_text
    from analysis.metrics import compare
    from analysis.reference import preload, resolve_reference
    from analysis.runs import as_dataarray, iter_runs, run_label

    p = smk.params.analysis
    case, data_dir, window = p["case"], data_dir_or_none(p), window_or_none(p)
    pressure_mean = pressure_mean_or_none(p)
    have = experimental.has_case_data(case, data_dir)
    if p["required"] and not have:
        # load_case raises with the missing file's name and where to get it
        experimental.load_case(case, data_dir)
    if not have:
        log.warning("no measured data for case %s: runs are compared with the finest run", case)
    obs = preload(case, data_dir)

    rows = []
    for path, var in QUANTITIES:
        if var in OPTIONAL and not has_variable(getattr(smk.input, path), var):
            log.warning("%s not in %s (older run files): no metrics for it", var, path)
            continue
        da = as_dataarray(getattr(smk.input, path), var)
        ref_obs = measured_counterpart(obs, var)
        ref, ref_desc, _, notes = resolve_reference(da, ref_obs, var, data_dir,
                                                    reference_or_none(p))
        for note in notes:
            log.info("%s: %s", var, note)
        width = None if var == "water_level" else pressure_mean     # levels are never averaged
        for params, run in iter_runs(da):
            frame = compare(run, ref, window, mean_width=width)
            for rec in frame.to_dict("records"):
                rows.append(
                    {"run": run_label(params), **params, "quantity": var, **rec,
                     "reference": ref_desc,
                     "mean_width_s": width or 0.0}
                )
    frame = pd.DataFrame(rows)
    atomic_write_text(smk.output.csv, frame.to_csv(index=False, float_format="%.6g"))
    log.info("wrote %s (%d rows)", smk.output.csv, len(frame))


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
