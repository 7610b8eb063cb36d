"""W* against resolution for SPHERIC Test 2: Snakemake script of rule ``spheric_wstar``.

Thin call into ``analysis.spheric.wstar_resolution_figure`` on the levels validation table
(which holds the DualSPHysics reference row).
"""


import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import setup_logging  # noqa: E402


def main(smk) -> None:
    log = setup_logging(smk.log[0], "spheric_figure")
    import pandas as pd

    from analysis import spheric
    from analysis._atomic import atomic_savefig
    from analysis.figures import DPI
    from analysis.tableformat import Table

    frame = pd.read_csv(smk.input.table, comment="#")
    if frame.empty or "H1 W*" not in frame:
        raise RuntimeError(f"{smk.input.table} holds no water-level metrics (no measured data?)")
    table = Table("spheric_test2_levels", "", frame)
    atomic_savefig(spheric.wstar_resolution_figure(table, axis=smk.params.axis), smk.output.png, DPI)
    log.info("wrote %s", smk.output.png)


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
