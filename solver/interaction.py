"""The pair loops: rates of change of velocity and density for fluid and boundary particles.

Gather form (docs/performance.md): each fluid particle sums its neighbours into local variables
and writes once, so the loop runs in parallel with ``prange``, needs no atomics, and gives every
particle the same sums for any thread count.  Fluid particles see fluid and boundary neighbours;
boundary particles see fluid neighbours only (DBC, Crespo et al. 2007, Comput. Mater. Contin. 5,
173).  A fluid-boundary pair is computed once, by the fluid particle, which also gives the
boundary particle its half (the DBC density rate) as an integer fixed-point sum per thread;
integer sums do not depend on their order, so these rates too are the same for any thread count
(``collect_boundary_rates``).  The pair arithmetic is single precision, the sums per particle
double (single.py, docs/performance.md).

Equations (docs/physics.md sections 4-5; Monaghan 1992, 2005):
  d rho_a/dt = sum_b m_b v_ab . grad_a W_ab [rho_a/rho_b] + D_a  (continuity + density diffusion)
  d v_a/dt   = -sum_b m_b ((p_a + p_b)/(rho_a rho_b) + Pi_ab) grad_a W_ab + g
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from .cells import MAX_ROWS, neighbour_rows, row_range
from .kernel import wendland_grad_factor_unchecked
from .single import LANES, candidates
from .state import AX, AY, AZ, DRHO, VISC_DT, X, Y, Z
from .scratch import per_thread
from .simd import FOUR, HALF, ONE, R2_MIN, TWO, ZERO, fmax
from .pairs import (approach_rate, artificial_viscosity, continuity_term, density_diffusion, hydrostatic_difference,
                    inverse_distance2, momentum_factor)


def row_work() -> np.ndarray:
    """Per-thread scratch for the stencil rows of one particle (the loops allocate nothing), each
    thread's rows on cache lines of their own (scratch.py)."""
    return per_thread((MAX_ROWS, 2), np.int64)


@njit(cache=True, inline="always")
def _pair_kinematics(xi, yi, zi, vxi, vyi, vzi, b, j, hi, support2, inv_h, k):
    """r_ab, r_ab^2, inside (1 within the support and j < hi, else 0; 0 for r = 0), F masked by
    inside, v_ab . r_ab."""
    rx = xi - b.x[j]
    ry = yi - b.y[j]
    rz = zi - b.z[j]
    r2 = rx * rx + ry * ry + rz * rz
    inside = ONE if (r2 < support2) and (r2 >= R2_MIN) and (j < hi) else ZERO
    f = inside * wendland_grad_factor_unchecked(min(math.sqrt(r2) * inv_h, TWO), k.a_d, k.h)
    vdotr = (vxi - b.vx[j]) * rx + (vyi - b.vy[j]) * ry + (vzi - b.vz[j]) * rz
    return rx, ry, rz, r2, inside, f, vdotr


@njit(cache=True, inline="always")
def _sum_neighbours(i, a, b, lo, hi, k, alpha, ddt_coef, diffusion, wall, dbc_rates, b_term, local_cbar):
    """The sums (ax, ay, az, drho, visc_dt, count) of particle a[i] over its neighbours b[lo:hi]
    within 2h; count is the number of neighbours.

    Single precision (single.py): ``a`` and ``b`` are float32 views and ``k`` float32 constants, so
    the loop runs 8 candidates per AVX2 instruction (16 with AVX-512, vector_width.py); the caller adds
    the row sums in float64.
    Branch-free, so that the compiler runs it on several candidates at once (SIMD): a candidate
    outside the support gets inside = 0 and adds exactly nothing (the Wendland factor is also zero
    there); the pair with itself (r = 0) is excluded the same way.  ``diffusion`` (a compile-time
    constant) adds the delta-SPH term with coefficient ``ddt_coef``: fluid-fluid pairs only.  With
    ``wall`` (a compile-time constant: the neighbours are boundary particles) the viscosity and the
    time-step term see b's viscous velocity b.tv*, the continuity term b's velocity (DualSPHysics
    v5.4 mDBC2, JSphCpu.cpp InteractionForcesFluid: tangenvel and motionvel; without mDBC2 both
    are the wall's velocity).  The parity options (parity.py) enter as 0/1 factors of k.
    With ``dbc_rates`` (a compile-time constant; only with ``wall``), each neighbour b also gets its
    DBC density rate from particle a, the pair's other half, written into ``b_term[j]`` (float32
    scratch; ``_add_fixed_point`` adds it up).  ``local_cbar`` (a compile-time constant): the
    viscosity's cbar is the pair's mean sound speed (``visc_cbar: local``), else the constant
    k.cbar_c0, so that the default loop does not load the neighbours' sound speeds.
    """
    support2 = FOUR * k.h * k.h
    inv_h = ONE / k.h
    xi, yi, zi = a.x[i], a.y[i], a.z[i]
    vxi, vyi, vzi = a.vx[i], a.vy[i], a.vz[i]
    ei, pi, ci, inv_rhoi = a.rho_excess[i], a.p[i], a.c[i], a.inv_rho[i]
    ratio_i = k.cont_ratio * (k.rho0 + ei)          # continuity: m_b (cont_one + ratio_i / rho_b)
    sax, say, saz, sdrho, vmax, count = ZERO, ZERO, ZERO, ZERO, ZERO, ZERO
    span, hi = candidates(lo, hi)
    for j in span:
        rx, ry, rz, r2, inside, f, vdotr = _pair_kinematics(xi, yi, zi, vxi, vyi, vzi, b, j, hi, support2, inv_h, k)
        ej = b.rho_excess[j]
        inv_rhoj = b.inv_rho[j]
        inv_d2 = inverse_distance2(r2, k.eta2)
        sdrho += continuity_term(k.mass * (k.cont_one + ratio_i * inv_rhoj), vdotr, f)
        if dbc_rates:      # DBC: d rho_b/dt += m_a v_ba . grad_b W_ba [rho_b / rho_a] (= v_ab . r_ab F)
            term = continuity_term(k.mass * (k.cont_one + k.cont_ratio * (k.rho0 + ej) * inv_rhoi), vdotr, f)
            b_term[j] = term
        if diffusion:      # rho_a - rho_b = excess_a - excess_b
            rho_h = hydrostatic_difference(rz, k.hydro_coef, k.hydro_c2, k.hydro_c3)
            sdrho += density_diffusion(ddt_coef * k.mass, ei, ej, inv_rhoj, rho_h, f, r2, inv_d2)
        if wall:
            vdotr = (vxi - b.tvx[j]) * rx + (vyi - b.tvy[j]) * ry + (vzi - b.tvz[j]) * rz
        rho_bar = k.rho0 + HALF * (ei + ej)
        c_bar = k.cbar_c0 + k.cbar_local * (ci + b.c[j]) if local_cbar else k.cbar_c0
        visc = artificial_viscosity(alpha, k.h, vdotr, inv_d2, c_bar, rho_bar)
        kk = momentum_factor(k.mass, pi, b.p[j], inv_rhoi, inv_rhoj, visc, f)
        sax -= kk * rx
        say -= kk * ry
        saz -= kk * rz
        vmax = fmax(vmax, inside * approach_rate(vdotr, inv_d2, k.visc_dt_mirror))
        count += inside
    return sax, say, saz, sdrho, vmax, count


@njit(cache=True, inline="always")
def _add_fixed_point(terms, lo, hi, inv_quantum, sums):
    """sums[j] += terms[j] / quantum as int64 for the candidates of one row (the padded range:
    the terms past hi are 0).  A loop of its own, so that the pair loop stays 16 float32 lanes
    wide (int64 lanes would halve it)."""
    span, _ = candidates(lo, hi)
    for j in span:
        sums[j] += np.int64(terms[j] * inv_quantum)


@njit(cache=True, inline="always")
def _add_row(acc, part):
    """The float64 running sums (ax, ay, az, drho, visc_dt) plus one row's float32 sums (max for visc_dt)."""
    return (acc[0] + np.float64(part[0]), acc[1] + np.float64(part[1]), acc[2] + np.float64(part[2]),
            acc[3] + np.float64(part[3]), fmax(acc[4], np.float64(part[4])))


@njit(cache=True, parallel=True, fastmath=True, error_model="numpy")
def fluid_rates(nf, pos, fluid, bound, fstart, bstart, g, k, gravity, work, out, b_rates, b_terms, inv_quantum,
                dbc_rates):
    """Acceleration, density rate and time-step term of every fluid particle into the rows of
    ``out`` (state.AX .. state.VISC_DT), float64; and the boundary particles' DBC density rates
    from their fluid neighbours, as per-thread fixed-point sums into ``b_rates`` (threads x
    boundary particles + LANES, int64, zero on entry; ``collect_boundary_rates`` sums them) when
    ``dbc_rates``: False where no boundary particle is DBC (all mDBC), which saves those terms
    (measured: a 1.09 x faster fluid loop under mDBC, docs/performance.md item 14).

    The viscosity's cbar is c0 (``visc_cbar: c0``, DualSPHysics' choice): the loop does not load
    the neighbours' sound speeds (docs/performance.md item 19); ``fluid_rates_local_cbar`` is the
    same loop for ``visc_cbar: local``.  Two functions rather than a flag, so that a run compiles
    only the one it uses.
    pos: the float64 fluid state (its x, y, z rows place the stencil exactly as the sort did);
    fluid, bound: float32 views (single.py); k: float32 pair constants; gravity [m/s^2] float64.
    With k.ddt_partial = 1 (DualSPHysics' DDT type 2, parity.ddt_partial) a particle with a
    boundary neighbour gets no density diffusion.
    Outputs are a plain array: Numba 0.68 silently drops writes inside prange to arrays held in
    a tuple."""
    for i in prange(nf):
        _store_rates(out, i, gravity, _particle_rates(i, pos, fluid, bound, fstart, bstart, g, k, work, b_rates,
                                                      b_terms, inv_quantum, dbc_rates, False))


@njit(cache=True, parallel=True, fastmath=True, error_model="numpy")
def fluid_rates_local_cbar(nf, pos, fluid, bound, fstart, bstart, g, k, gravity, work, out, b_rates, b_terms,
                           inv_quantum, dbc_rates):
    """``fluid_rates`` with cbar the pair's mean sound speed (``visc_cbar: local``)."""
    for i in prange(nf):
        _store_rates(out, i, gravity, _particle_rates(i, pos, fluid, bound, fstart, bstart, g, k, work, b_rates,
                                                      b_terms, inv_quantum, dbc_rates, True))


@njit(cache=True, inline="always")
def _store_rates(out, i, gravity, sums):
    """Particle i's sums (ax, ay, az, drho, visc_dt) into the rows of ``out``, with gravity [m/s^2] in -z."""
    sax, say, saz, sdrho, vmax = sums
    out[AX, i] = sax
    out[AY, i] = say
    out[AZ, i] = saz - gravity
    out[DRHO, i] = sdrho
    out[VISC_DT, i] = vmax


@njit(cache=True, inline="always")
def _particle_rates(i, pos, fluid, bound, fstart, bstart, g, k, work, b_rates, b_terms, inv_quantum, dbc_rates,
                    local_cbar):
    """Fluid particle i's sums (ax, ay, az without gravity, drho, visc_dt) over its boundary
    neighbours, then its fluid neighbours (``fluid_rates``)."""
    t = numba.get_thread_id()
    rows = work[t]
    b_rate = b_rates[t]
    b_term = b_terms[t]
    n = neighbour_rows(pos[X, i], pos[Y, i], pos[Z, i], g, rows)
    acc = (0.0, 0.0, 0.0, 0.0, 0.0)
    walls = 0.0
    for r in range(n):      # boundary neighbours first: their count decides fourtakas_partial
        lo, hi = bstart[rows[r, 0]], bstart[rows[r, 1]]
        if dbc_rates:       # (two calls with constant flags: two compiled loops, no test per pair)
            part = _sum_neighbours(i, fluid, bound, lo, hi, k, k.alpha_bound, ZERO, False, True, True, b_term,
                                   local_cbar)
            _add_fixed_point(b_term, lo, hi, inv_quantum, b_rate)
        else:
            part = _sum_neighbours(i, fluid, bound, lo, hi, k, k.alpha_bound, ZERO, False, True, False, b_term,
                                   local_cbar)
        acc = _add_row(acc, part)
        walls += np.float64(part[5])
    ddt_coef = ZERO if walls > 0.0 and k.ddt_partial > ZERO else k.ddt_coef
    for r in range(n):
        acc = _add_row(acc, _sum_neighbours(i, fluid, fluid, fstart[rows[r, 0]], fstart[rows[r, 1]], k, k.alpha,
                                            ddt_coef, True, False, False, b_term, local_cbar))
    return acc


# the fixed-point range of the boundary density rates: |d rho/dt| up to this many times
# rho0 c0 / h (a wall particle's rate is of order rho0 |v| / h, and |v| << c0 in a weakly
# compressible flow) fits in 62 bits, and a rate of rho0 c0 / h is resolved to about 2e-16 of it
FIXED_POINT_RANGE = 1.0e3


def fixed_point_quantum(rho0: float, c0: float, h: float) -> float:
    """The unit [kg/(m^3 s)] of the fixed-point boundary density rates (``collect_boundary_rates``)."""
    return FIXED_POINT_RANGE * rho0 * c0 / h / 2.0**62


def boundary_rate_sums(nb: int) -> tuple[np.ndarray, np.ndarray]:
    """Per-thread fixed-point sums of the boundary density rates, zeroed, and per-thread float32
    scratch for one row's terms (fluid_rates' b_rates and b_terms)."""
    return per_thread((nb + LANES,), np.int64), per_thread((nb + LANES,), np.float32)


@njit(cache=True, parallel=True)
def collect_boundary_rates(b_rates, nb, bmode, quantum, drho):
    """DBC density rate [kg/(m^3 s)] of every boundary particle from the per-thread fixed-point
    sums of ``fluid_rates``, which it zeroes for the next evaluation; 0 for mDBC particles (their
    density comes from the ghost node).

    The pair terms are those of DBC's boundary continuity equation (Crespo et al. 2007; with
    DualSPHysics' rho_b / rho_a factor under ``continuity: dsph``, JSphCpu.cpp
    InteractionForcesBound), each computed once, by the fluid particle of the pair.  Integer sums
    do not depend on their order, so the rates are bitwise the same for any thread count although
    a boundary particle collects from fluid particles that different threads visit.
    Returns the number of sums beyond +-2^62 quanta (0 unless the flow has broken down).
    """
    threads = b_rates.shape[0]
    limit = np.int64(2) ** 62
    beyond = 0
    for i in prange(nb):
        total = np.int64(0)
        for t in range(threads):
            total += b_rates[t, i]
            b_rates[t, i] = 0
        drho[i] = np.float64(total) * quantum if bmode[i] == 0 else 0.0
        if total > limit or total < -limit:
            beyond += 1
    return beyond


@njit(cache=True, parallel=True)
def count_pairs(n, x, y, z, fx, fy, fz, fstart, g, h, work):
    """Number of (particle, fluid neighbour) pairs within 2h, for throughput figures."""
    support2 = 4.0 * h * h
    total = 0
    for i in prange(n):
        rows = work[numba.get_thread_id()]
        nr = neighbour_rows(x[i], y[i], z[i], g, rows)
        local = 0
        for r in range(nr):
            for j in row_range(fstart[rows[r, 0]], fstart[rows[r, 1]]):
                rx = x[i] - fx[j]
                ry = y[i] - fy[j]
                rz = z[i] - fz[j]
                r2 = rx * rx + ry * ry + rz * rz
                if r2 < support2 and r2 >= 1e-18:
                    local += 1
        total += local
    return total
