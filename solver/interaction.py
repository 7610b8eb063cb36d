"""The pair loops: rates of change of velocity and density for fluid and boundary particles.

Gather form (docs/performance.md): each particle sums its neighbours into local variables and
writes once, so the loops run in parallel with ``prange``, need no atomics, and give every
particle the same sums for any thread count.  Fluid particles see fluid and boundary neighbours;
boundary particles see fluid neighbours only (DBC, Crespo et al. 2007, Comput. Mater. Contin. 5,
173), and only those with fluid near them are visited (``active_boundary``), so that the threads
share the work evenly.  The pair arithmetic is single precision, the sums per particle double
(single.py, docs/performance.md).

Equations (docs/physics.md sections 4-5; Monaghan 1992, 2005):
  d rho_a/dt = sum_b m_b v_ab . grad_a W_ab [rho_a/rho_b] + D_a  (continuity + density diffusion)
  d v_a/dt   = -sum_b m_b ((p_a + p_b)/(rho_a rho_b) + Pi_ab) grad_a W_ab + g
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from .cells import MAX_ROWS, cell_of, count_in_box, neighbour_rows, row_range
from .kernel import wendland_grad_factor_unchecked
from .single import candidates
from .state import AX, AY, AZ, DRHO, VISC_DT, X, Y, Z
from .simd import FOUR, HALF, ONE, R2_MIN, TWO, ZERO, fmax
from .pairs import (approach_rate, artificial_viscosity, continuity_term, density_diffusion, hydrostatic_difference,
                    inverse_distance2, momentum_factor)


def row_work() -> np.ndarray:
    """Per-thread scratch for the stencil rows of one particle (the loops allocate nothing)."""
    return np.zeros((numba.config.NUMBA_NUM_THREADS, MAX_ROWS, 2), np.int64)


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
def _sum_neighbours(i, a, b, lo, hi, k, alpha, ddt_coef, diffusion, wall):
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
        if diffusion:      # rho_a - rho_b = excess_a - excess_b
            rho_h = hydrostatic_difference(rz, k.hydro_coef, k.hydro_c2, k.hydro_c3)
            sdrho += density_diffusion(ddt_coef * k.mass, ei, ej, inv_rhoj, rho_h, f, r2, inv_d2)
        if wall:
            vdotr = (vxi - b.tvx[j]) * rx + (vyi - b.tvy[j]) * ry + (vzi - b.tvz[j]) * rz
        rho_bar = k.rho0 + HALF * (ei + ej)
        c_bar = k.cbar_c0 + k.cbar_local * (ci + b.c[j])
        visc = artificial_viscosity(alpha, k.h, vdotr, inv_d2, c_bar, rho_bar)
        kk = momentum_factor(k.mass, pi, b.p[j], inv_rhoi, inv_rhoj, visc, f)
        sax -= kk * rx
        say -= kk * ry
        saz -= kk * rz
        vmax = fmax(vmax, inside * approach_rate(vdotr, inv_d2, k.visc_dt_mirror))
        count += inside
    return sax, say, saz, sdrho, vmax, count


@njit(cache=True, inline="always")
def _add_row(acc, part):
    """The float64 running sums (ax, ay, az, drho, visc_dt) plus one row's float32 sums (max for visc_dt)."""
    return (acc[0] + np.float64(part[0]), acc[1] + np.float64(part[1]), acc[2] + np.float64(part[2]),
            acc[3] + np.float64(part[3]), fmax(acc[4], np.float64(part[4])))


@njit(cache=True, parallel=True, fastmath=True, error_model="numpy")
def fluid_rates(nf, pos, fluid, bound, fstart, bstart, g, k, gravity, work, out):
    """Acceleration, density rate and time-step term of every fluid particle into the rows of
    ``out`` (state.AX .. state.VISC_DT), float64.

    pos: the float64 fluid state (its x, y, z rows place the stencil exactly as the sort did);
    fluid, bound: float32 views (single.py); k: float32 pair constants; gravity [m/s^2] float64.
    With k.ddt_partial = 1 (DualSPHysics' DDT type 2, parity.ddt_partial) a particle with a
    boundary neighbour gets no density diffusion.
    Outputs are a plain array: Numba 0.68 silently drops writes inside prange to arrays held in
    a tuple."""
    for i in prange(nf):
        rows = work[numba.get_thread_id()]
        n = neighbour_rows(pos[X, i], pos[Y, i], pos[Z, i], g, rows)
        acc = (0.0, 0.0, 0.0, 0.0, 0.0)
        walls = 0.0
        for r in range(n):      # boundary neighbours first: their count decides fourtakas_partial
            part = _sum_neighbours(i, fluid, bound, bstart[rows[r, 0]], bstart[rows[r, 1]], k, k.alpha_bound,
                                   ZERO, False, True)
            acc = _add_row(acc, part)
            walls += np.float64(part[5])
        ddt_coef = ZERO if walls > 0.0 and k.ddt_partial > ZERO else k.ddt_coef
        for r in range(n):
            acc = _add_row(acc, _sum_neighbours(i, fluid, fluid, fstart[rows[r, 0]], fstart[rows[r, 1]], k, k.alpha,
                                                ddt_coef, True, False))
        sax, say, saz, sdrho, vmax = acc
        out[AX, i] = sax
        out[AY, i] = say
        out[AZ, i] = saz - gravity
        out[DRHO, i] = sdrho
        out[VISC_DT, i] = vmax


@njit(cache=True, parallel=True)
def _flag_fluid_near(nb, bound, bmode, fstart, g, flag):
    for i in prange(nb):
        c = cell_of(bound.x[i], bound.y[i], bound.z[i], g)
        flag[i] = bmode[i] == 0 and c >= 0 and count_in_box(c, fstart, g) > 0


def active_boundary(nb, bound, bmode, fstart, g, flag) -> np.ndarray:
    """Indices of the DBC boundary particles with fluid in the cells around them (the others rest)."""
    _flag_fluid_near(nb, bound, bmode, fstart, g, flag)
    return np.flatnonzero(flag[:nb])


@njit(cache=True, parallel=True, fastmath=True, error_model="numpy")
def boundary_rates(active, pos, bound, fluid, fstart, g, k, work, drho):
    """DBC density rate [kg/(m^3 s)] of the boundary particles listed in ``active``: the continuity
    sum, with DualSPHysics' rho_a / rho_b factor under ``continuity: dsph`` (JSphCpu.cpp
    InteractionForcesBound; parity.continuity_factors).

    pos: the float64 boundary state (stencil placement); bound, fluid: float32 views; k: float32
    constants.  The caller zeroes drho first: resting and mDBC particles (density from their ghost
    node) get 0.  Branch-free over candidates like ``_sum_neighbours``; row sums in float32.
    """
    support2 = FOUR * k.h * k.h
    inv_h = ONE / k.h
    for a in prange(active.shape[0]):
        i = active[a]
        rows = work[numba.get_thread_id()]
        n = neighbour_rows(pos[X, i], pos[Y, i], pos[Z, i], g, rows)
        xi, yi, zi = bound.x[i], bound.y[i], bound.z[i]
        vxi, vyi, vzi = bound.vx[i], bound.vy[i], bound.vz[i]
        m_one = k.mass * k.cont_one                                  # rho_a / rho_b factor (parity.py)
        m_ratio = k.mass * k.cont_ratio * (k.rho0 + bound.rho_excess[i])
        sdrho = 0.0
        for r in range(n):
            row_sum = ZERO
            span, hi = candidates(fstart[rows[r, 0]], fstart[rows[r, 1]])
            for j in span:
                f, vdotr = _pair_kinematics(xi, yi, zi, vxi, vyi, vzi, fluid, j, hi, support2, inv_h, k)[5:]
                row_sum += continuity_term(m_one + m_ratio * fluid.inv_rho[j], vdotr, f)
            sdrho += np.float64(row_sum)
        drho[i] = sdrho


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
