"""Where the instruments are: gauge sample lines and pressure-probe positions from a case.

A probe is given on a solid's nominal face, but the solid is built on the dp lattice, whose
surface may lie up to dp/2 from it (lattice.py).  The probe's face point is moved along the face's
axis onto the modelled surface, so that the sample sits probe_offset * h in front of the surface
the fluid sees, and the wall reading looks at the wall layer that is there.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .lattice import Modelled
from .shapes import rotation_z, to_frame, to_global

# outward normal of each vertical face of an obstacle, in its local frame
FACE_NORMALS = {"+x": (1.0, 0.0), "-x": (-1.0, 0.0), "+y": (0.0, 1.0), "-y": (0.0, -1.0)}


@dataclass
class Sensors:
    gauge_names: list[str]
    gauge_xy: np.ndarray        # (ng, 2) [m]
    gauge_z: np.ndarray         # (nz,) sample heights above the floor [m]
    probe_names: list[str]
    probe_face: np.ndarray      # (np, 3) point on the modelled face (the case's, moved onto the lattice surface) [m]
    probe_pos: np.ndarray       # (np, 3) sampled point: face point + offset * normal [m]
    probe_normal: np.ndarray    # (np, 3) the face's outward unit normal (0 for a probe given without one)
    probe_offset: float         # distance in front of the face [m]
    probe_face_shift: np.ndarray   # (np,) modelled minus nominal face position along the normal [m]


# a probe's point this close to a solid's nominal face plane lies on that face [m]
ON_FACE_TOLERANCE = 1e-6
# a probe's normal whose cosine with a face's outward normal reaches this is that face's normal
SAME_NORMAL_COS = 0.999


def face_point(case: dict[str, Any], probe: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """A probe's point on its face and the face's outward unit normal."""
    if "obstacle" in probe:
        ob = next(o for o in case["obstacles"] if o.get("name") == probe["obstacle"])
        lx, ly = ob["size"]
        nx, ny = FACE_NORMALS[probe["face"]]
        rot = rotation_z(ob.get("angle_deg", 0.0))
        local = np.array([nx * lx / 2, ny * ly / 2])
        xy = rot @ local + np.asarray(ob["center"], float)
        normal = np.append(rot @ np.array([nx, ny]), 0.0)
        return np.array([xy[0], xy[1], probe["z"]]), normal
    normal = np.asarray(probe.get("normal", (0.0, 0.0, 0.0)), float)
    norm = np.linalg.norm(normal)
    return np.array([probe["x"], probe["y"], probe["z"]], float), normal / norm if norm > 0 else normal


def on_modelled_face(point: np.ndarray, normal: np.ndarray, solids: list[Modelled]) -> np.ndarray:
    """The point moved from the nominal face it lies on onto that face's modelled surface.

    The face is the wetted face of a solid whose nominal plane holds the point (within
    ON_FACE_TOLERANCE, inside the face's extent) and whose fluid-side normal is the probe's
    normal; the point moves along the face's axis by the face's deviation (Modelled.deviations).
    A point on no such face, or a probe without a normal, stays where it is.
    """
    if not np.any(normal):
        return point
    for solid in solids:
        p = to_frame(point[None, :], solid.centre, solid.angle_deg)[0]
        n = to_frame(normal[None, :], np.zeros(2), solid.angle_deg)[0]
        for axis, side in solid.faces:
            fluid_side = (1.0 if side else -1.0) * (-1.0 if solid.kind == "tank" else 1.0)
            nominal = (solid.nominal_hi if side else solid.nominal_lo)[axis]
            inside = all(solid.nominal_lo[b] - ON_FACE_TOLERANCE <= p[b] <= solid.nominal_hi[b] + ON_FACE_TOLERANCE
                         for b in range(3) if b != axis)
            if n[axis] * fluid_side >= SAME_NORMAL_COS and abs(p[axis] - nominal) <= ON_FACE_TOLERANCE and inside:
                p[axis] = (solid.hi if side else solid.lo)[axis]
                return to_global(p[None, :], solid.centre, solid.angle_deg)[0]
    return point


def place_sensors(case: dict[str, Any], h: float, solids: list[Modelled] | None = None) -> Sensors:
    """Gauge lines from the floor to the tank top every gauge_spacing * dp; probes on the modelled
    faces of ``solids`` (lattice.model_solids; None: on the nominal faces), offset along normals."""
    dz = case["gauge_spacing"] * case["dp"]
    gauge_z = np.arange(0.0, case["tank"]["height"] + 0.5 * dz, dz)
    offset = case["probe_offset"] * h
    faces, positions, normals, shifts = [], [], [], []
    for probe in case["probes"]:
        nominal, normal = face_point(case, probe)
        point = on_modelled_face(nominal, normal, solids or [])
        faces.append(point)
        positions.append(point + offset * normal)
        normals.append(normal)
        shifts.append(float(np.dot(point - nominal, normal)))
    return Sensors(
        gauge_names=[g["name"] for g in case["gauges"]],
        gauge_xy=np.array([[g["x"], g["y"]] for g in case["gauges"]], float).reshape(-1, 2),
        gauge_z=gauge_z,
        probe_names=[p["name"] for p in case["probes"]],
        probe_face=np.array(faces, float).reshape(-1, 3),
        probe_pos=np.array(positions, float).reshape(-1, 3),
        probe_normal=np.array(normals, float).reshape(-1, 3),
        probe_offset=offset,
        probe_face_shift=np.array(shifts, float),
    )
