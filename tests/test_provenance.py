"""Provenance in run.nc (commit, versions, creation time, the resolved case) and the CF check of
run.nc and of a combined dataset (issue 13, item 4).

The CF check uses cf-xarray (with its pint-based UDUNITS registry for the ``units`` strings):
the reference checker ``cfchecks`` needs the udunits2 C library, which pip cannot install, so a
fresh clone's ``pip install -e .[test]`` could not run it (it also downloads the standard-name
tables). Run by hand (cfchecker 4.1.0, local tables), cfchecks reports 0 errors and 0 warnings on
run.nc and on the combined files once the string label coordinates (gauge, probe, component, a
string axis such as bc) are left out; those it flags (CF 6.1 wants labels as char auxiliary
coordinates), and this check does not look at them.
"""
import datetime as dt
import hashlib
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
import yaml

from solver.case import complete_case, load_case, validate_case

CASE = "config/cases/hydrostatic.yaml"
SETS = ["t_end=0.04", "output_interval=0.01"]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("prov") / "run.nc"
    args = [sys.executable, "-m", "solver", "run", CASE, "--out", str(out), "--quiet"]
    for item in SETS:
        args += ["--set", item]
    proc = subprocess.run(args, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return out


def cf_problems(ds: xr.Dataset) -> list[str]:
    """What keeps a dataset from CF 1.8 as this project writes it: a Conventions attribute, no
    global ``units``, and on every numeric variable and coordinate a long_name (or standard_name)
    and units that parse as UDUNITS; cf-xarray must read the dataset's CF attributes."""
    from cf_xarray.units import units as udunits

    problems = []
    if not str(ds.attrs.get("Conventions", "")).startswith("CF-"):
        problems.append(f"Conventions={ds.attrs.get('Conventions')!r}")
    if "units" in ds.attrs:
        problems.append("a global 'units' attribute (CF defines units per variable)")
    for name, var in ds.variables.items():
        if not ({"long_name", "standard_name"} & set(var.attrs)):
            problems.append(f"{name}: no long_name or standard_name")
        if not np.issubdtype(var.dtype, np.number):
            continue
        if "units" not in var.attrs:
            problems.append(f"{name}: no units")
            continue
        try:
            udunits(var.attrs["units"])
        except Exception as exc:  # noqa: BLE001 - any parse failure is a problem to report
            problems.append(f"{name}: units {var.attrs['units']!r} do not parse ({exc})")
    ds.cf.keys()   # cf-xarray reads the CF attributes (raises on malformed ones)
    return problems


def test_run_file_carries_commit_versions_and_time(run_file):
    with xr.open_dataset(run_file) as ds:
        attrs = dict(ds.attrs)
    from solver import __version__
    assert attrs["version"] == __version__
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], capture_output=True, text=True)
    if commit.returncode == 0:
        assert attrs["git_commit"] == commit.stdout.strip()
        assert attrs["git_dirty"] in ("true", "false")
    else:
        assert attrs["git_commit"] == "unknown"
    for lib in ("numpy", "numba", "xarray", "netCDF4"):
        assert attrs[f"{lib}_version"] == __import__(lib).__version__
    created = dt.datetime.fromisoformat(attrs["date_created"])
    assert created.utcoffset() == dt.timedelta(0)
    assert abs((dt.datetime.now(dt.timezone.utc) - created).total_seconds()) < 3600


def test_resolved_case_loads_back_and_matches_its_hash(run_file):
    with xr.open_dataset(run_file) as ds:
        text, digest = ds.attrs["case_yaml"], ds.attrs["case_sha256"]
    assert hashlib.sha256(text.encode()).hexdigest() == digest
    stored = yaml.safe_load(text)
    assert stored == load_case(CASE, SETS)               # every key, overrides applied
    assert stored["tank"] and stored["fluid"] and stored["gauges"] and stored["probes"]
    again = complete_case(stored)                         # and it is a valid case file itself
    validate_case(again)
    assert again == stored


def test_attribute_units_cover_every_numeric_parameter(run_file):
    from solver.defaults import PARAMETERS
    from solver.output import ATTRIBUTE_UNITS

    numeric = [n for n, p in PARAMETERS.items() if p.kind in (int, float)]
    assert [n for n in numeric if n not in ATTRIBUTE_UNITS] == []
    with xr.open_dataset(run_file) as ds:
        listed = dict(item.split(": ") for item in ds.attrs["attribute_units"].split("; "))
    assert listed["dp"] == "m" and listed["c0"] == "m s-1" and listed["n_fluid"] == "1"


def test_run_file_passes_the_cf_check(run_file):
    with xr.open_dataset(run_file) as ds:
        assert cf_problems(ds) == []
        assert ds["excluded"].dtype.kind == "i"


def test_combined_dataset_passes_the_cf_check_with_integer_counts(run_file, tmp_path):
    sys.path.insert(0, os.path.join(ROOT, "workflow", "scripts"))
    from combine import combine

    axes = {"kappa": [1.0, 1.2, 1.5], "n_p": [1.0]}
    points = [{"kappa": 1.0, "n_p": 1.0}, {"kappa": 1.2, "n_p": 1.0}]   # kappa 1.5 not run
    sweep = {"case": "hydrostatic", "s": 0.01, "axes": axes, "points": points, "labels": ["a", "b"]}
    outputs = {g: str(tmp_path / f"{g}.nc") for g in ("levels", "pressures", "forces", "diagnostics")}
    outputs["runs"] = str(tmp_path / "runs.csv")
    combine([str(run_file)] * 2, sweep, outputs)
    for group in ("levels", "pressures", "forces", "diagnostics"):
        with xr.open_dataset(outputs[group]) as ds:
            assert cf_problems(ds) == [], group
    with xr.open_dataset(outputs["pressures"]) as ds, xr.open_dataset(run_file) as run:
        assert ds["probe_kernel_sum"].attrs["units"] == "1"
        np.testing.assert_array_equal(ds["probe_kernel_sum"].sel(kappa=1.2, n_p=1.0), run["probe_kernel_sum"])
        assert ds["wall_pressure"].attrs["units"] == "Pa"
        np.testing.assert_array_equal(ds["wall_pressure"].sel(kappa=1.2, n_p=1.0), run["wall_pressure"])
    with xr.open_dataset(outputs["diagnostics"]) as ds:
        for count in ("n_fluid", "n_boundary", "steps", "excluded_particles"):
            assert ds[count].dtype.kind == "i", count
            assert int(ds[count].sel(kappa=1.5, n_p=1.0)) == -1
        for series in ("excluded", "fluid_in_solids"):      # counts over time stay integers too
            assert ds[series].dtype.kind == "i", series
            assert (ds[series].sel(kappa=1.5, n_p=1.0) == -1).all()
            assert (ds[series].sel(kappa=1.0, n_p=1.0) == 0).all()    # still water, DBC: none
        assert int(ds["n_fluid"].sel(kappa=1.0, n_p=1.0)) == 1000
        assert ds["kappa"].attrs["units"] == "1" and ds["h"].attrs["units"] == "m"
    import pandas as pd
    runs = pd.read_csv(outputs["runs"])
    with xr.open_dataset(run_file) as ds:
        assert list(runs["case_sha256"]) == [ds.attrs["case_sha256"]] * 2
        assert list(runs["git_commit"]) == [ds.attrs["git_commit"]] * 2
    assert runs["n_fluid"].dtype.kind == "i"


def test_git_state_fails_soft_outside_a_checkout_and_without_git(tmp_path, monkeypatch):
    from solver import provenance

    monkeypatch.setattr(provenance, "_run_start_state", None)          # no run recorded in this process
    monkeypatch.setattr(provenance, "_PACKAGE_DIR", tmp_path)          # not a git checkout
    assert provenance.git_state() == ("unknown", "unknown")
    monkeypatch.undo()
    monkeypatch.setattr(provenance, "_run_start_state", None)
    monkeypatch.setenv("PATH", str(tmp_path))                           # no git on PATH
    assert provenance.git_state() == ("unknown", "unknown")
    assert provenance.provenance_attributes(load_case(CASE, SETS))["git_commit"] == "unknown"


def test_file_names_the_commit_its_run_started_from(monkeypatch):
    """A commit made while a run goes on (HEAD moves) must not relabel its file."""
    from solver import provenance

    monkeypatch.setattr(provenance, "_run_start_state", None)
    monkeypatch.setattr(provenance, "git_state", lambda: ("a" * 40, "false"))
    provenance.record_code_state()                                      # the run starts
    monkeypatch.setattr(provenance, "git_state", lambda: ("b" * 40, "true"))   # HEAD moves
    attrs = provenance.provenance_attributes(load_case(CASE, SETS))     # the file is written
    assert (attrs["git_commit"], attrs["git_dirty"]) == ("a" * 40, "false")
    assert "a" * 40 in attrs["source"]
