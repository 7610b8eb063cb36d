"""The run CLI: netCDF data contract (docs/data-contracts.md section 1) and clear errors on bad input."""
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from solver.defaults import PARAMETERS

CASE = "config/cases/hydrostatic.yaml"


def solver(*args):
    return subprocess.run([sys.executable, "-m", "solver", *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "run.nc"
    proc = solver("run", CASE, "--out", str(out), "--set", "t_end=0.04", "--set", "output_interval=0.01")
    assert proc.returncode == 0, proc.stderr
    assert "particle-steps/s" in proc.stderr      # the one-line summary
    return out


def test_netcdf_carries_the_contract(run_file):
    ds = xr.open_dataset(run_file)
    assert set(ds.dims) == {"time", "gauge", "probe", "component"}
    expected = {"water_level": ("time", "gauge"), "pressure": ("time", "probe"), "force": ("time", "component"),
                "dt": ("time",), "fluid_mass": ("time",), "kinetic_energy": ("time",)}
    units = {"water_level": "m", "pressure": "Pa", "force": "N", "dt": "s", "fluid_mass": "kg",
             "kinetic_energy": "J"}
    for name, dims in expected.items():
        assert ds[name].dims == dims
        assert ds[name].attrs["units"] == units[name]
        assert np.all(np.isfinite(ds[name].values))
    assert ds.wall_pressure.dims == ("time", "probe") and ds.wall_pressure.attrs["units"] == "Pa"
    for coord in ("gauge_x", "gauge_y", "probe_x", "probe_y", "probe_z"):
        assert ds[coord].attrs["units"] == "m"
    assert ds.time.attrs["units"] == "s"
    np.testing.assert_allclose(ds.time.values, [0.0, 0.01, 0.02, 0.03, 0.04], atol=1e-12)
    assert list(ds.component.values) == ["x", "y", "z"]
    assert list(ds.gauge.values) == ["G1"]
    for name in PARAMETERS:
        assert name in ds.attrs, name
    for name in ("h", "h_swl", "c0", "n_fluid", "n_boundary", "steps", "wall_time_s", "excluded_particles",
                 "version", "case", "fluid_mass_built", "fluid_mass_nominal", "surface_deviation_tank",
                 "surface_deviations"):
        assert name in ds.attrs, name
    units = dict(item.split(": ") for item in ds.attrs["attribute_units"].split("; "))
    assert units["fluid_mass_built"] == "kg" and units["surface_deviation_tank"] == "m"
    assert ds.attrs["h"] == pytest.approx(ds.attrs["kappa"] * np.sqrt(3) * ds.attrs["dp"])
    assert ds.attrs["c0"] == pytest.approx(ds.attrs["coef_sound"] * np.sqrt(9.81 * ds.attrs["h_swl"]))
    assert ds.attrs["t_end"] == 0.04          # the override reached the run


@pytest.mark.parametrize("override, words", [
    ("no_such_key=1", ["no_such_key", "allowed"]),
    ("dp=abc", ["dp", "float", "str"]),
    ("dp=-0.01", ["dp", "-0.01", "> 0"]),
    ("bc=mirror", ["bc", "mirror", "dbc_all"]),
    ("kappa=0", ["kappa", "> 0"]),
    ("tank.depth=1", ["tank.depth", "no such key"]),
    ("gauges.0.x=5.0", ["gauges.0", "outside the tank"]),
    ("dp", ["KEY=VALUE"]),
])
def test_bad_override_is_named_and_writes_nothing(tmp_path, override, words):
    out = tmp_path / "run.nc"
    proc = solver("run", CASE, "--out", str(out), "--set", override)
    assert proc.returncode == 2
    for word in words:
        assert word in proc.stderr, (word, proc.stderr)
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_bad_case_file_key_is_named(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(CASE).read() + "\nviscosity_model: laminar\n")
    out = tmp_path / "run.nc"
    proc = solver("run", str(bad), "--out", str(out))
    assert proc.returncode == 2
    assert "viscosity_model" in proc.stderr
    assert not out.exists()
