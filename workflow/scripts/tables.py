"""Tables 1-4 of Capasso et al. (2021): Snakemake script of rule ``tables``.

Thin call into ``analysis.tables``: ``paper_tables`` builds the tables from whatever runs
exist (measured data when present, else the finest run as reference), ``write_tables`` writes
CSV/Markdown/LaTeX; an HTML rendering is added here for the Snakemake report. For the SPHERIC
Test 2 case the validation tables of ``analysis.spheric`` (levels and pressures, one row per run
beside the DualSPHysics reference run) and the per-station summary are written as well.
"""


import html
import os
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (data_dir_or_none, pressure_mean_or_none, reference_or_none, setup_logging,  # noqa: E402
                     window_or_none)


def to_html(table) -> str:
    notes = "".join(f"<li>{html.escape(n)}</li>" for n in table.notes)
    body = table.frame.to_html(index=False, na_rep="n/a", float_format=lambda v: f"{v:.4g}")
    return (
        f"<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{html.escape(table.name)}"
        f"</title></head><body>\n<p><b>{html.escape(table.name)}.</b> {html.escape(table.caption)}"
        f"</p>\n{body}\n<ul>{notes}</ul>\n</body></html>\n"
    )


def spheric_tables(inputs, case, window, data_dir, required, log, pressure_mean=None) -> dict:
    """The SPHERIC Test 2 validation tables (analysis.spheric) and the per-station summary.

    Without the measurements (and ``experimental.required`` false) each table is written empty,
    with a note saying where the data were looked for.
    """
    from analysis import experimental, spheric
    from analysis import tables as T
    from analysis.tableformat import Table

    import pandas as pd

    names = ("spheric_test2_levels", "spheric_test2_pressures", "spheric_test2_summary")
    if not (experimental.has_case_data(case, data_dir) or required):
        log.warning("no measured data for %s: SPHERIC tables left empty", case)
        note = f"no measured data for {case} in {experimental.data_dir(data_dir)}"
        return {n: Table(n, "SPHERIC Test 2 (no measured data found)", pd.DataFrame(), [note])
                for n in names}
    obs = experimental.load_case(case, data_dir)
    return {
        names[0]: spheric.levels_table(inputs.levels, inputs.diagnostics, obs=obs, window=window),
        names[1]: spheric.pressures_table(inputs.pressures, obs=obs, window=window, pressure_mean=pressure_mean),
        names[2]: T.spheric_summary(inputs.levels, inputs.pressures, obs=obs, window=window,
                                    pressure_mean=pressure_mean),
    }


def main(smk) -> None:
    log = setup_logging(smk.log[0], "tables")
    from analysis import tables as T
    from analysis._atomic import atomic_write_text

    p = smk.params.analysis
    case, data_dir, window = p["case"], data_dir_or_none(p), window_or_none(p)
    tables = T.paper_tables(smk.input.levels, obs=case, window=window, data_dir=data_dir,
                            reference=reference_or_none(p))
    if p.get("fixed"):       # settings every run shares (e.g. the thickened wall of mDBC), said once per table
        shared = ", ".join(f"{k} = {v}" for k, v in sorted(p["fixed"].items()))
        for table in tables.values():
            table.notes.append(f"every run: {shared}")
    spheric = [n for n in p["tables"] if n.startswith("spheric_test2_")]
    if spheric:
        tables.update(spheric_tables(smk.input, case, window, data_dir, p["required"], log,
                                     pressure_mean_or_none(p)))
    missing = set(p["tables"]) - set(tables)
    if missing:
        raise RuntimeError(f"analysis.tables produced no {sorted(missing)}")
    out_dir = Path(smk.output.csv[0]).parent
    T.write_tables({n: tables[n] for n in p["tables"]}, out_dir, formats=("csv", "md", "tex"))
    for name in p["tables"]:
        atomic_write_text(out_dir / f"{name}.html", to_html(tables[name]))
        for note in tables[name].notes:
            log.info("%s: %s", name, note)
    log.info("wrote %s to %s", ", ".join(p["tables"]), out_dir)


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
