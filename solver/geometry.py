"""Particle generation from a case's geometry (no external pre-processor).

Every particle sits on the dp lattice of solver/lattice.py, as GenCase places them (DualSPHysics
wiki, section 5.4 Pre-processing; Dominguez et al. 2022, Comput. Part. Mech. 9, 867): boundary
particles are exactly dp apart along each solid's own axes, and each solid's modelled surface
lies half a spacing beyond its outermost layer, on the lattice plane nearest to the nominal
surface. Fluid blocks hold the lattice points strictly inside them, less those within dp/2 of a
modelled solid. The built fluid mass is compared with the nominal one (block volume * rho0).
"""
from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import boundary
from .defaults import FLUID_MASS_WARN_FRACTION
from .derived import Derived
from .eos import hydrostatic_density
from .lattice import Modelled, cell_centres, fitting_spacings, fluid_cells, model_solids
from .shapes import inside, to_frame, to_global

# the FluidMassWarning looks for spacings that fit the blocks within this fraction of dp
_FIT_SPAN = 0.25
# points this close to a modelled surface count as on it [m per m of dp]
_ON_SURFACE = 1e-9


class FluidMassWarning(UserWarning):
    """The fluid built on the dp lattice differs from the nominal fluid mass by more than the limit."""


@dataclass
class Part:
    """A group of boundary particles that share a role."""

    name: str
    kind: str           # tank | wall | gate | obstacle
    start: int          # first index in the boundary arrays
    count: int


@dataclass
class Particles:
    """Initial particle set: fluid and boundary positions, densities and labels."""

    fluid_pos: np.ndarray          # (nf, 3) [m]
    fluid_rho: np.ndarray          # (nf,) [kg/m^3]
    bound_pos: np.ndarray          # (nb, 3) [m]
    bound_rho: np.ndarray          # (nb,) [kg/m^3]
    bound_body: np.ndarray         # (nb,) int32 index into body_names, -1 if none
    bound_gate: np.ndarray         # (nb,) int32 1 for gate particles
    bound_mode: np.ndarray         # (nb,) int32 boundary.DBC or boundary.MDBC
    bound_ghost: np.ndarray        # (nb, 3) ghost node minus particle position (mDBC) [m]
    parts: list[Part] = field(default_factory=list)
    body_names: list[str] = field(default_factory=list)
    solids: list[Modelled] = field(default_factory=list)   # the solids as modelled on the lattice
    fluid_mass_nominal: float = 0.0                        # rho0 * the fluid blocks' volume [kg]


def tank_shell(tank: Modelled, layers: int, lid: bool) -> np.ndarray:
    """Lattice points in `layers` cells outside the tank interior: floor, side walls, lid if ``lid``."""
    first, end = tank.first - layers, tank.end + layers
    if not lid:
        end[2] = tank.end[2]
    pts = cell_centres(first, end, tank.dp)
    return pts[~inside(pts, tank.lo, tank.hi, 0.0)]


def solid_box(solid: Modelled) -> np.ndarray:
    """A wall or gate: every lattice cell of its modelled box."""
    return cell_centres(solid.first, solid.end, solid.dp)


def obstacle_shell(solid: Modelled, layers: int) -> np.ndarray:
    """A rotated obstacle: the cells of its own lattice within `layers` of its sides and top."""
    local = cell_centres(solid.first, solid.end, solid.dp)
    depth = np.minimum.reduce([local[:, 0] - solid.lo[0], solid.hi[0] - local[:, 0], local[:, 1] - solid.lo[1],
                               solid.hi[1] - local[:, 1], solid.hi[2] - local[:, 2]])
    return to_global(local[depth < layers * solid.dp], solid.centre, solid.angle_deg)


def near_solid(pts: np.ndarray, solid: Modelled) -> np.ndarray:
    """Points inside a modelled solid or closer than dp/2 to it (the tank: outside its interior).

    The box is inflated by dp/2 along its own axes (not rounded at the edges).
    """
    reach = (0.5 - _ON_SURFACE) * solid.dp
    if solid.kind == "tank":
        return ~inside(pts, solid.lo + reach, solid.hi - reach, 0.0)
    return inside(to_frame(pts, solid.centre, solid.angle_deg), solid.lo, solid.hi, reach)


def inside_solid(pts: np.ndarray, solid: Modelled, rise: float = 0.0) -> np.ndarray:
    """Mask of points strictly inside a modelled solid, the gate raised by ``rise`` [m].

    The tank's solid is what lies beyond its wetted faces (the side walls up to its height; the
    lid only with ``tank.lid``).
    """
    if solid.kind == "tank":
        beyond = np.zeros(len(pts), bool)
        below_top = pts[:, 2] < solid.hi[2]
        for axis, side in solid.faces:
            out = pts[:, axis] < solid.lo[axis] if side == 0 else pts[:, axis] > solid.hi[axis]
            beyond |= out & (below_top | (axis == 2))
        return beyond
    local = to_frame(pts, solid.centre, solid.angle_deg)
    if solid.kind == "gate":
        local[:, 2] -= rise
    return inside(local, solid.lo, solid.hi, 0.0)


def count_inside_solids(pts: np.ndarray, solids: list[Modelled], gate_rise: float) -> int:
    """How many points lie inside any modelled solid (each point counted once).

    A fluid particle there has crossed the modelled surface that its boundary treatment should
    keep it off: a direct, geometric measure of penetration (docs/measurements.md, section 4;
    DualSPHysics v5.4's mDBC2 no-penetration correction is aimed at it).
    """
    hit = np.zeros(len(pts), bool)
    for solid in solids:
        hit |= inside_solid(pts, solid, gate_rise)
    return int(hit.sum())


def fluid_points(case: dict[str, Any], solids: list[Modelled]) -> np.ndarray:
    """Lattice points strictly inside every fluid block, less those within dp/2 of a modelled solid."""
    dp = case["dp"]
    blocks = []
    for block in case["fluid"]:
        cells = [fluid_cells(block["min"][k], block["max"][k], dp) for k in range(3)]
        blocks.append(cell_centres(np.array([c[0] for c in cells]), np.array([c[1] for c in cells]), dp))
    fluid = np.concatenate(blocks)
    occupied = np.zeros(len(fluid), bool)
    for solid in solids:
        occupied |= near_solid(fluid, solid)
    return fluid[~occupied]


def nominal_fluid_mass(case: dict[str, Any]) -> float:
    """rho0 times the summed volume of the fluid blocks as given [kg]."""
    return case["rho0"] * sum(float(np.prod(np.subtract(b["max"], b["min"]))) for b in case["fluid"])


def check_fluid_mass(built: float, nominal: float, dp: float, blocks: list[dict[str, Any]]) -> None:
    """Warn (FluidMassWarning) when the built fluid mass is off the nominal one by more than the
    limit, naming the nearest spacings at which the blocks would be built to their extents and
    volume within half that limit (lattice.fitting_spacings)."""
    off = built / nominal - 1.0
    if abs(off) > FLUID_MASS_WARN_FRACTION:
        near = fitting_spacings(blocks, dp, 0.5 * FLUID_MASS_WARN_FRACTION, _FIT_SPAN)
        hint = (f" (within {100 * _FIT_SPAN:g} % of dp, the blocks are built to their extents and volume within "
                f"{0.5 * FLUID_MASS_WARN_FRACTION:.0%} at " + " and ".join(f"dp = {c:g} m" for c in near) + ")"
                ) if near else ""
        warnings.warn(
            f"the fluid built on the dp = {dp:g} m lattice holds {built:.6g} kg, {off:+.1%} off the nominal "
            f"{nominal:.6g} kg (block volume * rho0; limit {FLUID_MASS_WARN_FRACTION:.0%}): a block whose extent is "
            f"not a whole multiple of dp loses or gains up to dp/2 at each face; choose dp to divide the blocks' "
            f"extents{hint}, or move their faces onto the lattice planes k dp", FluidMassWarning, stacklevel=3)


def initial_depth(pts: np.ndarray, blocks: list[dict[str, Any]], reach: float) -> np.ndarray:
    """Depth below the top of the fluid block above each point (0 where no block is within reach)."""
    depth = np.zeros(len(pts))
    for block in blocks:
        lo, hi = np.asarray(block["min"], float), np.asarray(block["max"], float)
        near = (np.all(pts[:, :2] > lo[:2] - reach, axis=1) & np.all(pts[:, :2] < hi[:2] + reach, axis=1)
                & (pts[:, 2] < hi[2]))
        depth = np.where(near, np.maximum(depth, hi[2] - pts[:, 2]), depth)
    return depth


def _solid_particles(solid: Modelled, case: dict[str, Any], layers: int) -> tuple[np.ndarray, np.ndarray]:
    """A solid's particles and the treatment of each."""
    if solid.kind == "tank":
        pts = tank_shell(solid, layers, bool(case["tank"].get("lid", False)))
        return pts, boundary.tank_modes(pts, solid, case)
    pts = obstacle_shell(solid, layers) if solid.kind == "obstacle" else solid_box(solid)
    return pts, np.full(len(pts), boundary.solid_mode(solid.spec, solid.kind, case), np.int32)


def tank_face_bodies(shell: np.ndarray, tank: Modelled, body_names: list[str]) -> np.ndarray:
    """Body index per boundary particle (-1: none), set here for the tank faces named ``tank.<face>``.

    A tank face as a body is every shell particle beyond the face's modelled plane, its edges and
    corners with the neighbouring faces included: the fluid pushes across the plane on all of
    them. A particle behind two named faces (an edge) counts for the one listed last. The tank's
    particles come first in the boundary arrays.
    """
    body = np.full(len(shell), -1, np.int32)
    behind = boundary.tank_faces(shell, tank)
    for i, name in enumerate(body_names):
        if name.startswith(boundary.TANK_BODY_PREFIX):
            body[behind[name[len(boundary.TANK_BODY_PREFIX):]]] = i
    return body


def _labels(parts: list[Part], shell: np.ndarray, tank: Modelled, body_names: list[str], nb: int):
    """Body index and gate flag of every boundary particle."""
    body = np.full(nb, -1, np.int32)
    body[: parts[0].count] = tank_face_bodies(shell, tank, body_names)
    gate = np.zeros(nb, np.int32)
    for part in parts:
        sl = slice(part.start, part.start + part.count)
        if part.name in body_names:
            body[sl] = body_names.index(part.name)
        if part.kind == "gate":
            gate[sl] = 1
    return body, gate


def build_particles(case: dict[str, Any], derived: Derived) -> Particles:
    """Generate all particles of a case; the fluid starts at its hydrostatic density.

    Boundary particles start at rho0 or, with ``boundary_init: hydrostatic``, at the still-water
    density of their depth below the fluid block above them (within 2h). The ghost node of each
    boundary particle is its mirror image across the modelled surface (boundary.closest).
    Warns (FluidMassWarning) when the fluid mass is off the nominal one by more than
    defaults.FLUID_MASS_WARN_FRACTION.
    """
    solids = model_solids(case)
    built = [_solid_particles(s, case, derived.layers) for s in solids]
    parts, start = [], 0
    for solid, (pts, _) in zip(solids, built):
        parts.append(Part(solid.name, solid.kind, start, len(pts)))
        start += len(pts)
    bound = np.concatenate([b[0] for b in built])
    ghost = 2.0 * (np.concatenate([boundary.closest(s, b[0]) for s, b in zip(solids, built)]) - bound)
    body_names = list(case["bodies"])
    body, gate = _labels(parts, built[0][0], solids[0], body_names, len(bound))
    fluid = fluid_points(case, solids)
    nominal = nominal_fluid_mass(case)
    check_fluid_mass(len(fluid) * derived.mass, nominal, case["dp"], case["fluid"])

    def rho(pts: np.ndarray, reach: float) -> np.ndarray:
        depth = initial_depth(pts, case["fluid"], reach)
        return hydrostatic_density(depth, case["rho0"], case["gravity"], derived.b)

    bound_rho = rho(bound, 2.0 * derived.h) if case["boundary_init"] == "hydrostatic" else \
        np.full(len(bound), case["rho0"])
    return Particles(fluid_pos=fluid, fluid_rho=rho(fluid, 0.0), bound_pos=bound,
                     bound_rho=bound_rho, bound_body=body, bound_gate=gate,
                     bound_mode=np.concatenate([b[1] for b in built]), bound_ghost=ghost,
                     parts=parts, body_names=body_names, solids=solids, fluid_mass_nominal=nominal)


def _attribute_name(name: str) -> str:
    """A solid's name as part of a netCDF attribute name (letters, digits and _ only)."""
    return re.sub(r"[^A-Za-z0-9_]", "_", name)


def geometry_attributes(parts: Particles, mass: float) -> dict[str, Any]:
    """Run-file attributes of the built geometry (docs/data-contracts.md section 1).

    fluid_mass_built / fluid_mass_nominal [kg] and their ratio; per solid, surface_deviation_<name>:
    the largest |modelled - nominal| position over its wetted faces [m]; surface_deviations: every
    face's signed value, 'solid.face: +0.0100' in m (faces in the solid's own frame).
    """
    built = len(parts.fluid_pos) * mass
    attrs: dict[str, Any] = {"fluid_mass_built": built, "fluid_mass_nominal": parts.fluid_mass_nominal,
                             "fluid_mass_ratio": built / parts.fluid_mass_nominal}
    faces = []
    for solid in parts.solids:
        dev = solid.deviations()
        attrs[f"surface_deviation_{_attribute_name(solid.name)}"] = max((abs(v) for v in dev.values()), default=0.0)
        faces += [f"{solid.name}.{face}: {value:+.6g}" for face, value in dev.items()]
    attrs["surface_deviations"] = "; ".join(faces) + " (m, modelled minus nominal, along the face's axis)"
    return attrs
