# Configuration, validation and the sweep grid (no rules here).

import os
import sys

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

PROJECT_ROOT = workflow.basedir  # holds the Snakefile, config/, solver/ and analysis/


def stop_with(message):
    """A configuration error: one message on stderr, exit status 1, no traceback.

    (A WorkflowError raised here would add Snakemake's file/line trace to every message.)
    """
    print(message, file=sys.stderr)
    sys.exit(1)

sys.path.insert(0, os.path.join(PROJECT_ROOT, "workflow", "scripts"))
import resources  # noqa: E402  (workflow/scripts/resources.py)
import sweep as sweeplib  # noqa: E402  (workflow/scripts/sweep.py)


def _check_config_schema(cfg, schema_file):
    """Readable schema errors (dotted key first); snakemake's validate then fills defaults."""
    import json

    import jsonschema

    with open(schema_file) as fh:
        schema = json.load(fh)
    validator = jsonschema.Draft202012Validator(schema)
    error = jsonschema.exceptions.best_match(validator.iter_errors(cfg))
    if error is None:
        return
    key = "".join(
        f"[{p}]" if isinstance(p, int) else f".{p}" for p in error.absolute_path
    ).lstrip(".")
    stop_with(
        f"Error validating config file: {key or '(top level)'}: {error.message} "
        f"(schema: {os.path.relpath(schema_file, PROJECT_ROOT)})"
    )


_check_config_schema(
    config, os.path.join(PROJECT_ROOT, "workflow", "schemas", "config.schema.json")
)
validate(config, "../schemas/config.schema.json", set_default=True)



def shipped_config():
    """config/sweep.yaml as shipped (without the overlays)."""
    import yaml

    with open(os.path.join(PROJECT_ROOT, "config", "sweep.yaml")) as fh:
        return yaml.safe_load(fh) or {}


def shipped_exclude():
    """Every exclude entry of the shipped config (top level and presets)."""
    cfg = shipped_config()
    entries = list(cfg.get("exclude") or [])
    for preset in (cfg.get("presets") or {}).values():
        entries += list((preset or {}).get("exclude") or [])
    return entries


def apply_overlay_grid():
    """An overlay's top-level axes/exclude apply to the selected preset's grid (config/README.md)."""
    shipped = shipped_config()
    overlay = getattr(getattr(workflow, "config_settings", None), "overwrite_config", None) or {}
    applied = sweeplib.overlay_grid_onto_preset(config, overlay, shipped)
    applied += sweeplib.overlay_analysis_onto_preset(config, overlay, shipped)
    if applied:
        print(
            f"Note: the overlay's {', '.join(applied)} applied to preset "
            f"{config.get('preset')!r} (see config/README.md)",
            file=sys.stderr,
        )


apply_overlay_grid()

if PROJECT_ROOT not in sys.path:
    sys.path.insert(0, PROJECT_ROOT)
try:  # the solver's parameter defaults (a plain module): keys a case file leaves out can be swept too
    from solver.defaults import default_values as _solver_defaults
    from solver.validate import SECTION_KEYS as _SECTION_KEYS

    CASE_DEFAULTS = _solver_defaults()
except ImportError:
    CASE_DEFAULTS, _SECTION_KEYS = None, None

try:
    SWEEP = sweeplib.resolve(config, PROJECT_ROOT, CASE_DEFAULTS, _SECTION_KEYS, shipped_exclude())
except sweeplib.SweepConfigError as err:
    stop_with(f"Invalid sweep configuration: {err}")

if config.get("check_case_values"):
    # every grid point through the solver's case validation (types, ranges, allowed values,
    # geometry) before any job starts
    try:
        from solver.case import load_case as _load_case
    except ImportError as err:
        stop_with(
            f"check_case_values: cannot import the solver here ({err}); install the project "
            "into Snakemake's environment or set check_case_values: false"
        )
    try:
        sweeplib.validate_points(SWEEP, _load_case)
    except sweeplib.SweepConfigError as err:
        stop_with(f"Invalid sweep configuration: {err}")



def _output_dir(key):
    try:
        return config[key].format(preset=SWEEP.preset, case=SWEEP.case)
    except (KeyError, IndexError, ValueError) as err:
        stop_with(
            f"{key}: {config[key]!r} may only use the placeholders {{preset}} and {{case}} ({err})"
        )


RESULTS = _output_dir("results_dir")
LOGS = _output_dir("logs_dir")
BENCH = _output_dir("benchmarks_dir")
EFFECTIVE = sweeplib.apply_preset(config)  # top-level keys overlaid by the preset
ESTIMATES = EFFECTIVE.get("estimates") or {}
EXPERIMENTAL = EFFECTIVE.get("experimental") or {}
ANALYSIS = EFFECTIVE.get("analysis") or {}

# one wildcard for the whole grid point: "bc~dbc/kappa~1.2/n_p~3"
POINT_REGEX = r"[A-Za-z0-9_.]+~[A-Za-z0-9_.+\-]+(/[A-Za-z0-9_.]+~[A-Za-z0-9_.+\-]+)*"


wildcard_constraints:
    point=POINT_REGEX,


def run_file(label):
    return f"{RESULTS}/runs/{label}/run.nc"


def all_runs():
    return [run_file(label) for label in SWEEP.labels]


def point_of(wildcards):
    try:
        return SWEEP.point(wildcards.point)
    except KeyError:
        raise WorkflowError(
            f"{wildcards.point} is not a grid point of preset {SWEEP.preset!r}"
        ) from None


def project_root(wildcards, input):
    """The checkout's root for PYTHONPATH (a param function taking `input` counts as derived
    for Snakemake, so moving the checkout does not trigger reruns)."""
    return PROJECT_ROOT


def run_sets(wildcards):
    return point_of(wildcards).set_args


def snapshot_set(wildcards):
    """``--set snapshot_interval=S`` when config snapshots.interval > 0 (ParaView snapshots in
    runs/<point>/run.snapshots/, not a declared output), else nothing."""
    interval = (config.get("snapshots") or {}).get("interval") or 0
    return f"--set snapshot_interval={float(interval)!r}" if interval > 0 else ""


def run_mem_mb(wildcards, threads, attempt):
    return resources.estimate(point_of(wildcards), ESTIMATES, threads, attempt)["mem_mb"]


def run_runtime(wildcards, threads, attempt):
    return resources.estimate(point_of(wildcards), ESTIMATES, threads, attempt)[
        "runtime_min"
    ]


def sweep_params():
    """What the combine script needs to know about the grid (plain data).

    Canonical (sorted axes, sorted fixed keys, no preset name) so that Snakemake's params
    rerun-trigger does not fire when only the order of keys or the preset's name changes.
    """
    return {
        "case": SWEEP.case,
        "s": SWEEP.s,
        "axes": {name: list(vals) for name, vals in SWEEP.axes.items()},
        "points": [dict(p.values) for p in SWEEP.points],
        "labels": list(SWEEP.labels),
        "excluded": list(SWEEP.excluded),
        "fixed": dict(sorted(SWEEP.fixed.items())),
        "time_decimals": config["time_decimals"],
    }


def experimental_data_dir():
    d = EXPERIMENTAL.get("data_dir")
    if d and not os.path.isabs(d):
        d = os.path.join(PROJECT_ROOT, d)
    return d or ""


def heatmap_axes():
    """The two axes of the W* heat map, or None when the sweep has a single axis."""
    chosen = ANALYSIS.get("heatmap_axes")
    if chosen:
        for axis in chosen:
            if axis not in SWEEP.axes:
                stop_with(
                    f"analysis.heatmap_axes: {axis!r} is not an axis of preset "
                    f"{SWEEP.preset!r} (axes: {', '.join(SWEEP.axes)})"
                )
        return list(chosen)
    preferred = [a for a in ("n_p", "dp", "kappa") if a in SWEEP.axes]
    order = preferred + [a for a in SWEEP.axes if a not in preferred]
    order.sort(key=lambda a: len(SWEEP.axes[a]) < 2)  # multi-valued first (stable)
    return order[:2] if len(order) >= 2 else None


def reference_spec():
    """analysis.reference checked against the grid: axis names, values, and a run that exists.

    A reference the user set (in an overlay) that does not fit the grid stops the workflow; the
    shipped preset's reference, on a grid an overlay changed so that it no longer fits (say
    `axes: {kappa: [1.0]}`), gives way to the finest run of the grid, with a note.
    """
    spec = ANALYSIS.get("reference")
    if not spec:
        return None
    if not isinstance(spec, dict):
        stop_with(f"analysis.reference: {spec!r} is not a mapping of axis values "
                  "(e.g. {bc: mdbc, kappa: 1.2}) or null")
    problem = sweeplib.reference_problem(SWEEP, spec)
    if problem is None:
        return dict(spec)
    if _user_set_reference():
        stop_with(problem)
    print(f"Note: the preset's {problem}; runs are compared with the finest run of the grid "
          "instead (config/README.md)", file=sys.stderr)
    return None


def _user_set_reference():
    """Whether --configfile/--config set analysis.reference (top level or in the preset)."""
    overlay = getattr(getattr(workflow, "config_settings", None), "overwrite_config", None) or {}
    preset = ((overlay.get("presets") or {}).get(SWEEP.preset) or {})
    return any("reference" in (d.get("analysis") or {}) for d in (overlay, preset)
               if isinstance(d, dict) and isinstance(d.get("analysis") or {}, dict))


def resolution_values():
    """How many particle spacings the sweep runs (its n_p or dp axis; 1 without one)."""
    return max([len(SWEEP.axes[a]) for a in ("n_p", "dp") if a in SWEEP.axes] or [1])


HEATMAP_AXES = heatmap_axes()
REFERENCE = reference_spec()
TABLE_NAMES = ["table1", "table2", "table3", "table4"]
if SWEEP.case == "spheric_test2":
    # Tables 1-3 pick Capasso et al.'s runs and gauges; Table 4 (every gauge, every run) is generic
    TABLE_NAMES = ["table4", "spheric_test2_levels", "spheric_test2_pressures", "spheric_test2_summary"]

COMBINED = {
    "levels": f"{RESULTS}/levels.nc",
    "pressures": f"{RESULTS}/pressures.nc",
    "forces": f"{RESULTS}/forces.nc",
    "diagnostics": f"{RESULTS}/diagnostics.nc",
    "runs": f"{RESULTS}/runs.csv",
}
METRICS = f"{RESULTS}/metrics.csv"
TABLES = {
    ext: [f"{RESULTS}/tables/{name}.{ext}" for name in TABLE_NAMES]
    for ext in ("csv", "md", "tex", "html")
}
FIGURES = {
    "levels": f"{RESULTS}/figures/levels",
    "pressure": f"{RESULTS}/figures/pressure.png",
    "pressure_wall": f"{RESULTS}/figures/pressure_wall.png",
    "force": f"{RESULTS}/figures/force.png",
}
if SWEEP.case == "spheric_test2" and "dp" in SWEEP.axes:
    FIGURES["spheric_wstar"] = f"{RESULTS}/figures/spheric_wstar.png"
if HEATMAP_AXES:
    FIGURES["wstar"] = f"{RESULTS}/figures/wstar_heatmap.png"
if SWEEP.case != "spheric_test2" and resolution_values() >= 2:
    FIGURES["convergence"] = f"{RESULTS}/figures/convergence.png"  # spheric: spheric_wstar
FIGURES["diagnostics"] = f"{RESULTS}/figures/diagnostics.png"


def analysis_params():
    return {
        "case": SWEEP.case,
        "data_dir": experimental_data_dir(),
        "required": bool(EXPERIMENTAL.get("required", False)),
        "window": ANALYSIS.get("window"),
        "pressure_mean": ANALYSIS.get("pressure_mean"),
        "h_still": ANALYSIS.get("h_still"),
        "heatmap_axes": HEATMAP_AXES,
        "reference": REFERENCE,
        "tables": TABLE_NAMES,
        "fixed": {k: v for k, v in SWEEP.fixed.items() if k not in ("t_end", "output_interval")},
    }


def all_targets():
    return (
        list(COMBINED.values())
        + [METRICS]
        + [f for files in TABLES.values() for f in files]
        + list(FIGURES.values())
    )
