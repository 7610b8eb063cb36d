"""Where the instruments are: gauge sample lines and pressure-probe positions from a case."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .shapes import rotation_z

# outward normal of each vertical face of an obstacle, in its local frame
FACE_NORMALS = {"+x": (1.0, 0.0), "-x": (-1.0, 0.0), "+y": (0.0, 1.0), "-y": (0.0, -1.0)}


@dataclass
class Sensors:
    gauge_names: list[str]
    gauge_xy: np.ndarray        # (ng, 2) [m]
    gauge_z: np.ndarray         # (nz,) sample heights above the floor [m]
    probe_names: list[str]
    probe_face: np.ndarray      # (np, 3) point on the face as given by the case [m]
    probe_pos: np.ndarray       # (np, 3) sampled point: face point + offset * normal [m]
    probe_normal: np.ndarray    # (np, 3) the face's outward unit normal (0 for a probe given without one)
    probe_offset: float         # distance in front of the face [m]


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


def place_sensors(case: dict[str, Any], h: float) -> Sensors:
    """Gauge lines from the floor to the tank top every gauge_spacing * dp; probes offset along normals."""
    dz = case["gauge_spacing"] * case["dp"]
    gauge_z = np.arange(0.0, case["tank"]["height"] + 0.5 * dz, dz)
    offset = case["probe_offset"] * h
    faces, positions, normals = [], [], []
    for probe in case["probes"]:
        point, normal = face_point(case, probe)
        faces.append(point)
        positions.append(point + offset * normal)
        normals.append(normal)
    return Sensors(
        gauge_names=[g["name"] for g in case["gauges"]],
        gauge_xy=np.array([[g["x"], g["y"]] for g in case["gauges"]], float).reshape(-1, 2),
        gauge_z=gauge_z,
        probe_names=[p["name"] for p in case["probes"]],
        probe_face=np.array(faces, float).reshape(-1, 3),
        probe_pos=np.array(positions, float).reshape(-1, 3),
        probe_normal=np.array(normals, float).reshape(-1, 3),
        probe_offset=offset,
    )
