"""Physics guards: stop a run that has gone wrong, saying where and when (exit code 3 in the CLI).

- Non-finite values (NaN, inf) in the fluid's position, velocity or density, or in a boundary
  density: checked after the predictor and after the corrector of every step (before the next
  cell sort, which would otherwise silently exclude a NaN particle as "out of the domain").
- Excluded particles (left the domain, or density outside rho_min..rho_max): the solver excludes
  and counts them, as DualSPHysics does; the run stops once more than ``max_excluded_fraction`` of
  the initial fluid particles are gone.
- Time step: the run stops when the CFL step falls below ``dt_min`` (0: DT_MIN_FACTOR cfl h / c0).

Particles are named by their index in the initial particle set (row ``fid`` of the simulation,
which travels with the particles through every cell sort), so a report can be traced back to the
case's geometry.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit

from .defaults import DT_MIN_FACTOR
from .state import AX, AY, AZ, BODY, C, RHO, SAVED, VISC_DT, VX, VY, VZ, X, Y, Z

FLUID_CHECKED_ROWS = RHO + 1      # position, velocity, density
FLUID_ROW_NAMES = ("x", "y", "z", "vx", "vy", "vz", "rho")


class PhysicsError(RuntimeError):
    """The run cannot go on: the physics has broken down (non-finite values, particles lost, dt collapse).

    ``kind`` is one of ``nonfinite``, ``excluded``, ``dt_min``, ``lost``; ``step``, ``time`` and
    ``particle`` (initial index, -1 when not one particle) say where.
    """

    def __init__(self, message: str, kind: str = "physics", step: int = -1, time: float = math.nan,
                 particle: int = -1, position: tuple | None = None):
        super().__init__(message)
        self.kind = kind
        self.step = step
        self.time = time
        self.particle = particle
        self.position = position

    def attrs(self) -> dict[str, Any]:
        """Global attributes of the failure file."""
        pos = self.position if self.position is not None else (math.nan,) * 3
        return {"failure": str(self), "failure_kind": self.kind, "failure_step": int(self.step),
                "failure_time": float(self.time), "failure_particle": int(self.particle),
                "failure_x": float(pos[0]), "failure_y": float(pos[1]), "failure_z": float(pos[2])}


@njit(cache=True)
def first_nonfinite(s, rows, n):
    """(row, column) of the first non-finite value in s[:rows, :n] by column, or (-1, -1)."""
    best_i = -1
    best_k = -1
    for k in range(rows):
        for i in range(n if best_i < 0 else best_i):
            if not math.isfinite(s[k, i]):
                best_i = i
                best_k = k
                break
    return best_k, best_i


def resolve_dt_min(case: dict[str, Any], h: float, c0: float) -> float:
    """dt_min [s]: the case's value, or DT_MIN_FACTOR * cfl * h / c0 when it is 0."""
    return case["dt_min"] if case["dt_min"] > 0.0 else DT_MIN_FACTOR * case["cfl"] * h / c0


def _where(sim) -> str:
    return f"at step {sim.steps}, t = {sim.t:.6g} s"


def _fmt(pos) -> str:
    return "(" + ", ".join(f"{v:.6g}" for v in pos) + ") m"


def check_finite(sim, stage: str) -> None:
    """Raise PhysicsError naming the first fluid (or boundary) particle with a non-finite value."""
    k, i = first_nonfinite(sim.fs, FLUID_CHECKED_ROWS, sim.nf)
    if i >= 0:
        fs = sim.fs
        value = float(fs[k, i])
        pos = (fs[X, i], fs[Y, i], fs[Z, i])
        # the position at the start of the step (saved by the predictor)
        last = (fs[SAVED + X, i], fs[SAVED + Y, i], fs[SAVED + Z, i])
        where = _fmt(pos) if all(math.isfinite(v) for v in pos) else f"{_fmt(pos)}, at the step's start {_fmt(last)}"
        pid = int(sim.fid[0, i])
        raise PhysicsError(
            f"non-finite fluid {FLUID_ROW_NAMES[k]} = {value!r} after the {stage} {_where(sim)}: "
            f"fluid particle {pid} (initial index) at {where}, rho = {fs[RHO, i]:.6g} kg/m^3, "
            f"v = ({fs[VX, i]:.6g}, {fs[VY, i]:.6g}, {fs[VZ, i]:.6g}) m/s",
            kind="nonfinite", step=sim.steps, time=sim.t, particle=pid,
            position=pos if all(math.isfinite(v) for v in pos) else last)
    k, i = first_nonfinite(sim.bs[RHO:RHO + 1], 1, sim.nb)
    if i >= 0:
        bs = sim.bs
        pos = (bs[X, i], bs[Y, i], bs[Z, i])
        raise PhysicsError(
            f"non-finite boundary density {float(bs[RHO, i])!r} after the {stage} {_where(sim)}: boundary particle {i} "
            f"(body {int(sim.bi[BODY, i])}) at {_fmt(pos)}",
            kind="nonfinite", step=sim.steps, time=sim.t, particle=-1, position=pos)


def record_excluded(sim, active: int) -> None:
    """After a cell sort: classify the particles just excluded (columns active..nf-1) and stop the run
    when the excluded fraction exceeds max_excluded_fraction."""
    c, g = sim.case, sim.grid
    fs = sim.fs
    sl = slice(active, sim.nf)
    lo = np.asarray(g.origin)
    hi = np.asarray(g.upper)
    pos = fs[X:Z + 1, sl]
    inside = np.all((pos >= lo[:, None]) & (pos < hi[:, None]), axis=0)
    rho = fs[RHO, sl]
    in_range = (rho >= c["rho_min"]) & (rho <= c["rho_max"])
    n_domain = int(np.count_nonzero(~inside))
    sim.excluded_domain += n_domain
    sim.excluded_density += int(np.count_nonzero(inside & ~in_range))
    total = sim.excluded + (sim.nf - active)
    limit = c["max_excluded_fraction"]
    if total <= limit * sim.n_fluid0:
        return
    j = 0   # report the first one just excluded, preferring one that left the domain
    if n_domain and inside[0]:
        j = int(np.argmin(inside))
    i = active + j
    p = (fs[X, i], fs[Y, i], fs[Z, i])
    reason = (f"left the domain {_fmt(lo)}..{_fmt(hi)}" if not inside[j] else
              f"density {fs[RHO, i]:.6g} kg/m^3 outside rho_min..rho_max = {c['rho_min']:g}..{c['rho_max']:g}")
    pid = int(sim.fid[0, i])
    raise PhysicsError(
        f"{total} of {sim.n_fluid0} fluid particles excluded ({total / sim.n_fluid0:.3%} > "
        f"max_excluded_fraction = {limit:g}) {_where(sim)} ({sim.excluded_domain} left the domain, "
        f"{sim.excluded_density} out of the density range); among the latest: fluid particle {pid} (initial index) "
        f"at {_fmt(p)}, v = ({fs[VX, i]:.6g}, {fs[VY, i]:.6g}, {fs[VZ, i]:.6g}) m/s, {reason}",
        kind="excluded", step=sim.steps, time=sim.t, particle=pid, position=p)


def check_boundary_rates(sim, beyond: int) -> None:
    """Raise PhysicsError when boundary density rates left the fixed-point range of
    interaction.collect_boundary_rates (about 1e3 rho0 c0 / h): the flow has broken down."""
    if beyond == 0:
        return
    raise PhysicsError(
        f"{beyond} boundary density rate(s) beyond the fixed-point range (|d rho/dt| > "
        f"{2.0**62 * sim._rate_quantum:.3g} kg/(m^3 s)) {_where(sim)}",
        kind="nonfinite", step=sim.steps, time=sim.t)


def check_time_step(sim, dt: float) -> None:
    """Raise PhysicsError when the CFL step is not finite or below dt_min, naming the limiting particle."""
    if math.isfinite(dt) and dt >= sim.dt_min:
        return
    n, r, h = sim.nf, sim.rates, sim.d.h
    finite_or_inf = lambda a: np.where(np.isfinite(a), a, np.inf)   # noqa: E731  (a NaN limits most)
    force2 = finite_or_inf(r[AX, :n] ** 2 + r[AY, :n] ** 2 + r[AZ, :n] ** 2)
    visc = finite_or_inf(r[VISC_DT, :n])
    sound = finite_or_inf(sim.fpc[C, :n])
    i_f, i_v, i_c = int(np.argmax(force2)), int(np.argmax(visc)), int(np.argmax(sound))
    dt_f = math.sqrt(h / math.sqrt(force2[i_f])) if force2[i_f] > 0 else math.inf
    dt_cv = h / (sound[i_c] + h * visc[i_v])
    if dt_f <= dt_cv:
        i, what = i_f, f"the largest acceleration, |a| = {math.sqrt(force2[i_f]):.4g} m/s^2"
    elif h * visc[i_v] >= sound[i_c]:
        i, what = i_v, f"the largest viscous rate, |v_ab . r_ab| / (r_ab^2 + eta^2) = {visc[i_v]:.4g} 1/s"
    else:
        i, what = i_c, f"the largest sound speed, c = {sound[i_c]:.4g} m/s"
    fs = sim.fs
    p = (fs[X, i], fs[Y, i], fs[Z, i])
    pid = int(sim.fid[0, i])
    raise PhysicsError(
        f"time step {dt:.4g} s below dt_min = {sim.dt_min:.4g} s {_where(sim)}; limited by fluid particle {pid} "
        f"(initial index) at {_fmt(p)}, {what}, rho = {fs[RHO, i]:.6g} kg/m^3",
        kind="dt_min", step=sim.steps, time=sim.t, particle=pid, position=p)
