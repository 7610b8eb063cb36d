"""Figures: Snakemake script of rules ``figures``, ``wstar_heatmap``, ``convergence`` and
``diagnostics_figure``.

Thin calls into ``analysis.figures``: level + local-error plot per gauge (paper Figs 5-10, 13),
probe pressures (Fig 11; the fluid and the wall reading), obstacle force (Fig 12), the W* heat map over two sweep axes (one
panel per bc), W* against dp per gauge, and the sweep's per-run diagnostics (fluid mass,
kinetic energy, dt, wall time). The reference is the case's measured data when present, else
the sweep's finest run.
"""


import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (data_dir_or_none, pressure_mean_or_none, reference_or_none, setup_logging,  # noqa: E402
                     window_or_none)


def main(smk) -> None:
    log = setup_logging(smk.log[0], "figures")
    from analysis import figures as F
    from analysis import wstar_figures as W
    from analysis.reference import preload

    p = smk.params.analysis
    data_dir, window = data_dir_or_none(p), window_or_none(p)
    out = smk.output
    if "diagnostics" in out.keys():
        F.save_diagnostics_figure(smk.input.diagnostics, out.diagnostics)
        log.info("wrote %s", out.diagnostics)
        return
    obs = preload(p["case"], data_dir)  # a Dataset if measured data exist, else the case name
    if "wstar" in out.keys():
        x_axis, y_axis = p["heatmap_axes"]
        W.save_wstar_heatmap(smk.input.levels, out.wstar, x_axis, y_axis, obs=obs,
                             window=window, data_dir=data_dir, reference=reference_or_none(p))
        log.info("wrote %s (%s x %s)", out.wstar, x_axis, y_axis)
    elif "convergence" in out.keys():
        W.save_convergence_figure(smk.input.levels, out.convergence, obs=obs, window=window,
                                  data_dir=data_dir, reference=reference_or_none(p))
        log.info("wrote %s", out.convergence)
    else:
        _level_pressure_force(smk, F, obs, window, data_dir, log)


def _level_pressure_force(smk, F, obs, window, data_dir, log) -> None:
    out, p = smk.output, smk.params.analysis
    paths = F.save_level_figures(smk.input.levels, out.levels, obs=obs, window=window,
                                 prefix="levels", data_dir=data_dir,
                                 reference=reference_or_none(p))
    p_obs = obs if "pressure" in getattr(obs, "data_vars", {}) else None
    for variable, path in (("pressure", out.pressure), ("wall_pressure", out.pressure_wall)):
        paths.append(F.save_pressure_figure(smk.input.pressures, path, obs=p_obs, variable=variable,
                                            h_still=p.get("h_still"), window=window,
                                            mean_width=pressure_mean_or_none(p),
                                            reference=reference_or_none(p)))
    paths.append(F.save_force_figure(smk.input.forces, out.force, window=window,
                                     reference=reference_or_none(p)))
    log.info("wrote %s", ", ".join(str(x) for x in paths))


if "snakemake" in globals():
    main(snakemake)  # noqa: F821
