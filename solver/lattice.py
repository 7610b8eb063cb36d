"""Solids and fluid blocks on the dp lattice, as DualSPHysics' GenCase builds them.

GenCase creates particles only at the nodes of one 3-D Cartesian mesh of spacing dp, fixed in
space, and keeps the nodes that lie inside each drawn shape (DualSPHysics wiki, "Running
DualSPHysics", section 5.4 Pre-processing, figure 5-7; Dominguez et al. 2022, "DualSPHysics: from
fluid dynamics to multiphysics problems", Comput. Part. Mech. 9, 867-895, section 3). A solid's
particles are therefore exactly dp apart, and its surface lies on a lattice plane, not
necessarily where the shape was drawn.

Here the lattice points are the cell centres (i + 1/2) dp, i an integer, on each axis. The
planes k dp between them are where modelled surfaces lie: half a spacing beyond the outermost
boundary layer (English et al. 2022, Comp. Part. Mech. 9, 1-15, the boundary interface), so the
tank interior's corner (0, 0, 0) is a lattice corner. This is GenCase's mesh shifted by dp/2,
with each solid drawn dp/2 inside its nominal surface.

Rules (docs/case-geometry.md, "On the dp lattice"):

- A solid face moves to the nearest lattice plane; half-way between two planes it goes to the
  lower one (``plane``), so two solids that share a face share its plane. Every face then lies
  within dp/2 of its nominal position. A solid thinner than that gets the one cell holding its
  mid-point.
- A fluid block holds the lattice points strictly inside it (``fluid_cells``), never one on a
  face; the points within dp/2 of a modelled solid are removed (solver/geometry.py).
- A rotated obstacle lies on its own lattice: the tank's, turned by angle_deg about the vertical
  through the obstacle's centre (identical to the tank's for angle 0). GenCase would draw it on
  the tank's mesh, as a staircase; its own lattice keeps the faces flat.
- ``thicken: true`` builds a wall or gate thinner than MIN_MDBC_LAYERS cells that many cells
  thick, by adding cells on its dry side: the side no fluid block touches (both sides when both
  or neither are wet, the extra cell downstream).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .defaults import MIN_MDBC_LAYERS

TANK_FACES = ("x0", "xL", "y0", "yW", "floor", "lid")
_TANK_FACE_OF = {(0, 0): "x0", (0, 1): "xL", (1, 0): "y0", (1, 1): "yW", (2, 0): "floor", (2, 1): "lid"}
# faces of a wall, gate or obstacle, in the solid's own frame (the probes' face labels)
_FACE_OF = {(0, 0): "-x", (0, 1): "+x", (1, 0): "-y", (1, 1): "+y", (2, 0): "-z", (2, 1): "+z"}
# coordinates this close to a half-way point (in units of dp) count as half-way: round-off
_TIE = 1e-9
# deviations are reported to this many decimals [m]: round-off of k dp is far below it
_DIGITS = 12


def plane(coord: float, dp: float) -> int:
    """Index k of the lattice plane k dp nearest to coord; half-way goes to the lower plane."""
    return math.ceil(coord / dp - 0.5 - _TIE)


def solid_cells(lo: float, hi: float, dp: float) -> tuple[int, int]:
    """Cells [first, last + 1) of a solid spanning lo..hi on one axis: faces on the nearest planes.

    At least one cell: a solid thinner than that gets the cell holding its mid-point.
    """
    first, end = plane(lo, dp), plane(hi, dp)
    if end > first:
        return first, end
    mid = math.floor(0.5 * (lo + hi) / dp)
    return mid, mid + 1


def fluid_cells(lo: float, hi: float, dp: float) -> tuple[int, int]:
    """Cells [first, last + 1) whose centre (i + 1/2) dp lies strictly inside lo..hi."""
    return math.floor(lo / dp - 0.5 + _TIE) + 1, plane(hi, dp)


def block_extent_errors(blocks: list[dict[str, Any]], dp: float) -> list[float]:
    """Relative error of each fluid block's built extent along each axis at spacing dp: the
    lattice cells it holds (``fluid_cells``) times dp, against max - min."""
    errors = []
    for block in blocks:
        for k in range(3):
            first, end = fluid_cells(block["min"][k], block["max"][k], dp)
            errors.append((end - first) * dp / (block["max"][k] - block["min"][k]) - 1.0)
    return errors


def _fits(blocks: list[dict[str, Any]], dp: float, tolerance: float) -> bool:
    """Every block's extent along each axis, and the blocks' total volume, within tolerance."""
    errors = block_extent_errors(blocks, dp)
    nominal = [math.prod(b["max"][k] - b["min"][k] for k in range(3)) for b in blocks]
    built = [v * math.prod(1.0 + e for e in errors[3 * i:3 * i + 3]) for i, v in enumerate(nominal)]
    return max(abs(e) for e in errors) <= tolerance and abs(sum(built) / sum(nominal) - 1.0) <= tolerance


def fitting_spacings(blocks: list[dict[str, Any]], dp: float, tolerance: float, span: float,
                     digits: int = 3) -> list[float]:
    """Spacings within +-span * dp, rounded to ``digits`` significant digits, at which every fluid
    block is built to within ``tolerance`` (a fraction) of its extent along each axis and the
    blocks hold their nominal volume to the same tolerance: the nearest one below dp and the
    nearest above, where they exist."""
    scale = 10.0 ** (math.floor(math.log10(dp)) - digits + 1)
    steps = range(math.ceil(dp * (1 - span) / scale), math.floor(dp * (1 + span) / scale) + 1)
    fits = [round(k * scale, 15) for k in steps if _fits(blocks, k * scale, tolerance)]
    below = [c for c in fits if c < dp]
    above = [c for c in fits if c > dp]
    return ([below[-1]] if below else []) + ([above[0]] if above else [])


def cell_centres(first: np.ndarray, end: np.ndarray, dp: float) -> np.ndarray:
    """Centres of every cell of the integer box [first, end), as an (n, 3) array [m]."""
    axes = [(np.arange(first[k], end[k]) + 0.5) * dp for k in range(3)]
    gx, gy, gz = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([gx.ravel(), gy.ravel(), gz.ravel()])


@dataclass
class Modelled:
    """A solid as built on the lattice: a box of whole cells in the solid's own frame.

    For the tank the box is the interior, and the solid lies outside it. faces: the (axis, side)
    pairs of the wetted surface, side 0 the min face.
    """

    name: str
    kind: str                      # tank | wall | gate | obstacle
    first: np.ndarray              # (3,) int: first cell on each of the frame's axes
    end: np.ndarray                # (3,) int: one past the last cell
    nominal_lo: np.ndarray         # (3,) nominal box in the frame [m]
    nominal_hi: np.ndarray
    dp: float
    faces: list[tuple[int, int]] = field(default_factory=list)
    centre: np.ndarray = field(default_factory=lambda: np.zeros(2))   # frame's turning axis (x, y) [m]
    angle_deg: float = 0.0
    spec: dict = field(default_factory=dict)    # the case's entry for this solid

    @property
    def lo(self) -> np.ndarray:
        return self.first * self.dp

    @property
    def hi(self) -> np.ndarray:
        return self.end * self.dp

    def deviations(self) -> dict[str, float]:
        """Signed position of each wetted face, modelled minus nominal, along its frame axis [m]."""
        names = _TANK_FACE_OF if self.kind == "tank" else _FACE_OF
        return {names[(a, s)]: round(float((self.hi if s else self.lo)[a] - (self.nominal_hi if s else self.nominal_lo)[a]),
                                     _DIGITS) for a, s in self.faces}


def tank_cells(case: dict[str, Any]) -> np.ndarray:
    """Cells across the tank interior on each axis (its far faces on the nearest planes)."""
    t, dp = case["tank"], case["dp"]
    return np.array([max(1, plane(t[k], dp)) for k in ("length", "width", "height")])


def model_tank(case: dict[str, Any]) -> Modelled:
    """The tank interior on the lattice; the lid is a wetted face only with ``tank.lid``."""
    t = case["tank"]
    faces = [(a, s) for a in range(3) for s in (0, 1) if not (a == 2 and s == 1 and not t.get("lid", False))]
    return Modelled("tank", "tank", np.zeros(3, int), tank_cells(case), np.zeros(3),
                    np.array([t["length"], t["width"], t["height"]], float), case["dp"], faces, spec=t)


def _wet_sides(box: dict[str, Any], axis: int, case: dict[str, Any]) -> tuple[bool, bool]:
    """Whether a fluid block touches the box's min and max face on axis (within dp, overlapping across)."""
    dp, lo, hi = case["dp"], box["min"], box["max"]
    wet = [False, False]
    for block in case["fluid"]:
        across = all(block["min"][b] < hi[b] and block["max"][b] > lo[b] for b in range(3) if b != axis)
        wet[0] |= across and abs(block["max"][axis] - lo[axis]) <= dp
        wet[1] |= across and abs(block["min"][axis] - hi[axis]) <= dp
    return wet[0], wet[1]


def thin_axis(box: dict[str, Any]) -> int:
    """The box's thinner horizontal axis (0 = x, 1 = y): its thickness as a wall."""
    return int(np.argmin([box["max"][0] - box["min"][0], box["max"][1] - box["min"][1]]))


def layers_across(box: dict[str, Any], dp: float) -> int:
    """Cells across a wall or gate's thinner horizontal side on the lattice, before any thickening."""
    a = thin_axis(box)
    first, end = solid_cells(box["min"][a], box["max"][a], dp)
    return end - first


def _thicken(first: np.ndarray, end: np.ndarray, box: dict[str, Any], case: dict[str, Any]) -> None:
    """Grow a wall thinner than MIN_MDBC_LAYERS cells on its dry side (in place), inside the tank."""
    a = thin_axis(box)
    need = MIN_MDBC_LAYERS - (end[a] - first[a])
    if need <= 0:
        return
    wet_lo, wet_hi = _wet_sides(box, a, case)
    if wet_lo != wet_hi:
        down, up = (0, need) if wet_lo else (need, 0)
    else:
        down, up = need // 2, need - need // 2
    first[a], end[a] = first[a] - down, end[a] + up
    limit = tank_cells(case)[a]
    shift = max(0, -first[a]) - max(0, end[a] - limit)
    first[a], end[a] = first[a] + shift, end[a] + shift


def model_box(box: dict[str, Any], kind: str, name: str, case: dict[str, Any]) -> Modelled:
    """A wall or gate on the lattice (thickened if asked); wetted faces: those not on the tank's boundary."""
    dp = case["dp"]
    cells = [solid_cells(box["min"][k], box["max"][k], dp) for k in range(3)]
    first, end = np.array([c[0] for c in cells]), np.array([c[1] for c in cells])
    if box.get("thicken", False):
        _thicken(first, end, box, case)
    limit = tank_cells(case)
    faces = [(a, s) for a in range(3) for s in (0, 1) if (first[a] > 0 if s == 0 else end[a] < limit[a])]
    return Modelled(name, kind, first, end, np.asarray(box["min"], float), np.asarray(box["max"], float), dp, faces,
                    spec=box)


def model_obstacle(ob: dict[str, Any], name: str, case: dict[str, Any]) -> Modelled:
    """A rotated obstacle on its own lattice (the tank's, turned about its centre); it stands on the floor.

    Wetted faces: the four sides, and the top where it lies below the tank's (modelled) top.
    """
    dp, centre = case["dp"], np.asarray(ob["center"], float)
    half = 0.5 * np.asarray(ob["size"], float)
    lo = np.array([centre[0] - half[0], centre[1] - half[1], 0.0])
    hi = np.array([centre[0] + half[0], centre[1] + half[1], float(ob["height"])])
    cells = [solid_cells(lo[k], hi[k], dp) for k in range(3)]
    first, end = np.array([c[0] for c in cells]), np.array([c[1] for c in cells])
    faces = [(0, 0), (0, 1), (1, 0), (1, 1)] + ([(2, 1)] if end[2] < tank_cells(case)[2] else [])
    return Modelled(name, "obstacle", first, end, lo, hi, dp, faces, centre, float(ob.get("angle_deg", 0.0)), ob)


def model_solids(case: dict[str, Any]) -> list[Modelled]:
    """Every solid of a case on the lattice: the tank first, then walls, gate and obstacles."""
    out = [model_tank(case)]
    boxes = [(w, "wall") for w in case["walls"]] + ([(case["gate"], "gate")] if case["gate"] is not None else [])
    for i, (box, kind) in enumerate(boxes):
        out.append(model_box(box, kind, box.get("name", f"{kind}{i}"), case))
    for i, ob in enumerate(case["obstacles"]):
        out.append(model_obstacle(ob, ob.get("name", f"obstacle{i}"), case))
    return out
