"""Small helpers shared by the workflow's Snakemake scripts (logging, parameters, sys.path)."""

from __future__ import annotations

import logging
import os
import sys
import warnings


def setup_logging(log_path: str, name: str) -> logging.Logger:
    """Log to the rule's log file; Python warnings go there too."""
    logging.basicConfig(
        filename=log_path,
        level=logging.INFO,
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
    logging.captureWarnings(True)
    warnings.simplefilter("default")
    return logging.getLogger(name)


def data_dir_or_none(params: dict):
    """The configured experimental data directory, or None (the loader's default)."""
    return params.get("data_dir") or None


def reference_or_none(params: dict):
    """analysis.reference (axis values of the reference run), or None: the finest run of all."""
    return params.get("reference") or None


def pressure_mean_or_none(params: dict):
    """analysis.pressure_mean [s] (width of the moving mean on both pressure series), or None."""
    return params.get("pressure_mean") or None


def window_or_none(params: dict):
    w = params.get("window")
    return tuple(w) if w else None


# Snakemake sets __file__ to the script's real path (workflow/scripts/...): the project root
# (holding the `analysis` and `solver` packages) goes first on sys.path, so the scripts use the
# checkout that holds this Snakefile even inside a conda environment without the project.
PROJECT_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if PROJECT_ROOT not in sys.path:
    sys.path.insert(0, PROJECT_ROOT)
