"""The run's netCDF file (docs/data-contracts.md section 1): measurements, coordinates, units, parameters.

CF 1.8: every variable and coordinate carries its own ``units`` (UDUNITS strings; "1" for a
dimensionless number) and ``long_name``. The run parameters and derived constants are global
attributes, which CF gives no units of their own: ``attribute_units`` lists them instead
("dp: m; kappa: 1; ..."). Provenance (code version, git commit, library versions, creation time,
the resolved case as YAML and its SHA-256) comes from solver/provenance.py.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any, Callable

import numpy as np
import xarray as xr

from .defaults import PARAMETERS
from .probe_mean import AVERAGED, INTERVAL_MEAN
from .write_errors import WriteError

VARIABLES = {
    # name: (dims, units, long_name)
    "water_level": (("time", "gauge"), "m", "free-surface height above the tank floor (MeasureTool mass rule)"),
    "pressure": (("time", "probe"), "Pa", "gauge pressure, Shepard-normalised SPH interpolation"),
    "probe_kernel_sum": (("time", "probe"), "1", "Shepard sum of the fluid at the probe, sum V_b W (MeasureTool's "
                         "kcorr); the probe reads 0 Pa where it is below probe_min_shepard"),
    "wall_pressure": (("time", "probe"), "Pa", "gauge pressure of the first wall layer at the probe's face "
                      "point, kernel-weighted over the boundary particles facing along its normal"),
    "force": (("time", "component"), "N", "total force of the fluid on the bodies"),
    "dt": (("time",), "s", "variable CFL time step of the last step before the sample"),
    "fluid_mass": (("time",), "kg", "mass of the fluid particles still in the simulation"),
    "kinetic_energy": (("time",), "J", "kinetic energy of the fluid"),
    "excluded": (("time",), "1", "fluid particles excluded so far (left the domain or density range)"),
    "fluid_in_solids": (("time",), "1", "fluid particles whose centre lies inside a modelled solid (tank walls "
                        "and floor, walls, gate, obstacles): fluid that has penetrated a boundary"),
}
# integer-valued sample series, stored as integers
INTEGER_VARIABLES = ("excluded", "fluid_in_solids")

# Units (UDUNITS) of the numeric global attributes: run parameters, derived constants, counts.
ATTRIBUTE_UNITS = {
    "dp": "m", "kappa": "1", "t_end": "s", "output_interval": "s", "alpha": "1", "visco_bound_factor": "1",
    "delta": "1", "coef_sound": "1", "h_swl": "m", "cfl": "1", "rho0": "kg m-3", "gravity": "m s-2",
    "rho_min": "kg m-3", "rho_max": "kg m-3", "boundary_layers": "1", "gauge_spacing": "1",
    "gauge_mass_limit": "1", "probe_min_shepard": "1", "probe_offset": "1", "threads": "1",
    "max_excluded_fraction": "1", "dt_min": "s",
    "checkpoint_interval": "s", "snapshot_interval": "s",
    "h": "m", "c0": "m s-1", "particle_mass": "kg", "boundary_layers_used": "1", "probe_offset_m": "m",
    "gate_acceleration": "m s-2", "gate_lift": "m",
    "n_fluid": "1", "n_boundary": "1", "steps": "1", "wall_time_s": "s", "excluded_particles": "1",
    "excluded_left_domain": "1", "excluded_density": "1", "dt_min_used": "s", "restarts": "1",
    "fluid_mass_built": "kg", "fluid_mass_nominal": "kg", "fluid_mass_ratio": "1",
}
# Units of the numeric global attributes named by a prefix: surface_deviation_<solid> (solver/geometry.py).
ATTRIBUTE_UNIT_PREFIXES = {"surface_deviation_": "m"}


def record_sample(samples: dict[str, list], sample: dict[str, Any], k: int) -> None:
    """Append sample number k to the per-quantity lists. A quantity that the solver of a resumed
    checkpoint did not record yet gets its earlier samples filled as not recorded (NaN; -1 for
    counts), so that every list stays as long as ``time``."""
    for key, value in sample.items():
        column = samples.setdefault(key, [])
        if len(column) < k:
            missing = -1 if isinstance(value, (int, np.integer)) else np.full(np.shape(value), np.nan)
            column.extend([missing] * (k - len(column)))
        column.append(value)


def build_dataset(samples: dict[str, list], sensors, attrs: dict[str, Any]) -> xr.Dataset:
    """Stack the per-sample lists into a Dataset with CF-style units and every run parameter."""
    data_vars = {}
    inner = {"gauge": len(sensors.gauge_names), "probe": len(sensors.probe_names), "component": 3}
    for name, (dims, units, long_name) in VARIABLES.items():
        values = np.asarray(samples.get(name, []), np.int64 if name in INTEGER_VARIABLES else float)
        if len(dims) == 2:   # (an empty list, before the first sample, gives shape (0, inner))
            values = values.reshape(len(values), inner[dims[1]])
        data_vars[name] = xr.Variable(dims, values, {"units": units, "long_name": long_name})
    if attrs.get("probe_sampling") == INTERVAL_MEAN:    # CF cell_methods: each sample is a time mean
        for name in AVERAGED:
            data_vars[name].attrs["cell_methods"] = (
                "time: mean (comment: over the output interval that ends at each sample, from the reading at "
                "every time step; the first sample is the reading at t = 0)")
    coords = {
        "time": ("time", np.asarray(samples.get("time", []), float), {"units": "s", "long_name": "simulated time"}),
        "gauge": ("gauge", np.array(sensors.gauge_names, dtype=object), {"long_name": "water-level gauge name"}),
        "gauge_x": ("gauge", sensors.gauge_xy[:, 0], {"units": "m", "long_name": "gauge x"}),
        "gauge_y": ("gauge", sensors.gauge_xy[:, 1], {"units": "m", "long_name": "gauge y"}),
        "probe": ("probe", np.array(sensors.probe_names, dtype=object), {"long_name": "pressure probe name"}),
        "probe_x": ("probe", sensors.probe_pos[:, 0], {"units": "m", "long_name": "sampled point x"}),
        "probe_y": ("probe", sensors.probe_pos[:, 1], {"units": "m", "long_name": "sampled point y"}),
        "probe_z": ("probe", sensors.probe_pos[:, 2], {"units": "m", "long_name": "sampled point z"}),
        "probe_face_shift": ("probe", sensors.probe_face_shift,
                             {"units": "m", "long_name": "probe's face point moved from the nominal to the modelled "
                                                         "(lattice) surface, along the outward normal"}),
        "component": ("component", np.array(["x", "y", "z"], dtype=object), {"long_name": "force component"}),
    }
    ds = xr.Dataset(data_vars, coords)
    ds.attrs.update(_netcdf_attrs(attrs))
    return ds


def run_attributes(case: dict[str, Any], derived, counts: dict[str, Any], sensors) -> dict[str, Any]:
    """Global attributes: every run parameter, the derived constants, counts and provenance."""
    from .provenance import provenance_attributes

    attrs: dict[str, Any] = {"Conventions": "CF-1.8",
                             "title": f"SPH dam-break run of case {case.get('name', '')!r}"}
    attrs.update({name: case[name] for name in PARAMETERS})
    attrs.update(case=case.get("name", ""), h=derived.h, h_swl=derived.h_swl, c0=derived.c0,
                 particle_mass=derived.mass, boundary_layers_used=derived.layers,
                 probe_offset_m=sensors.probe_offset, bodies=",".join(case["bodies"]))
    if case["gate"] is not None:
        attrs.update(gate_acceleration=case["gate"]["acceleration"], gate_lift=case["gate"]["lift"])
    attrs.update(counts)
    attrs["attribute_units"] = attribute_units(attrs)
    attrs.update(provenance_attributes(case))
    return attrs


def attribute_units(attrs: dict[str, Any]) -> str:
    """'key: unit; ...' for the numeric global attributes that ATTRIBUTE_UNITS (or a prefix) knows."""
    out = []
    for key, value in attrs.items():
        unit = ATTRIBUTE_UNITS.get(key) or next((u for p, u in ATTRIBUTE_UNIT_PREFIXES.items() if key.startswith(p)),
                                                None)
        if unit is not None and isinstance(value, (int, float)) and not isinstance(value, bool):
            out.append(f"{key}: {unit}")
    return "; ".join(out)


def _netcdf_attrs(attrs: dict[str, Any]) -> dict[str, Any]:
    """netCDF attributes must be numbers or strings: booleans become 0/1, None an empty string."""
    out = {}
    for key, value in attrs.items():
        if isinstance(value, bool):
            value = int(value)
        elif value is None:
            value = ""
        out[key] = value
    return out


def write_atomic(ds: xr.Dataset, path: str | Path) -> Path:
    """Write to a temporary file beside the target, then rename: no truncated file under the name."""
    return atomic_file(path, ds.to_netcdf)


def atomic_file(path: str | Path, writer: Callable[[str], Any], durable: bool = False) -> Path:
    """Call ``writer(tmp)`` on a temporary name in the target's folder, then ``os.replace`` it onto
    ``path``; on any error (or a kill) the target keeps its previous content or stays absent.

    The file gets the permissions a plain ``open`` would give (mkstemp's are 0600). ``durable``:
    fsync the file and its folder too, so that the rename survives a power cut (checkpoints).
    A failure to write (a full disk, a read-only folder; netCDF reports some as RuntimeError)
    raises write_errors.WriteError naming the path and the cause.
    """
    path = Path(path)
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        os.close(fd)
        writer(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        if durable:
            with open(tmp, "rb") as fh:
                os.fsync(fh.fileno())
        os.replace(tmp, path)
        if durable:
            _fsync_dir(path.parent)
    except BaseException as exc:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(exc, (OSError, RuntimeError)):
            raise WriteError(path, exc) from exc
        raise
    return path


def failure_path(out: str | Path) -> Path:
    """Where a failed run keeps its partial measurements: RUN.nc -> RUN.failed.nc (beside it)."""
    out = Path(out)
    if out.suffix:
        return out.with_name(f"{out.stem}.failed{out.suffix}")
    return out.with_name(f"{out.name}.failed.nc")


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
