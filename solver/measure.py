"""Measurements sampled while the solver runs (docs/measurements.md).

- Water level (the SWL gauge of DualSPHysics, JDsGaugeItem.cpp, JGaugeSwl::CalculeCpuT; Capasso et
  al. 2021, eqs. 14-15): along the vertical through a gauge, the kernel-weighted mass
  m(z) = sum_b m_b W(z - r_b) over fluid particles, sampled from the floor up. Inside a uniform
  fluid m(z) equals the density (the kernel integrates to one), so the reference is rho0 and a
  sample is wet where m(z) >= gauge_mass_limit * rho0. Walking up from the bottom sample, the free
  surface is the first wet-to-dry crossing after the first wet sample, interpolated linearly
  between the two samples; fluid higher up the vertical (a jet or spray above the water) is not
  read as depth.
- Pressure at a point: Shepard-normalised SPH interpolation over fluid particles,
  p(x) = sum_b p_b V_b W / sum_b V_b W (Shepard 1968), 0 when the Shepard sum is below
  the case key probe_min_shepard (no fluid at the probe; MeasureTool's -kclimit).
- Wall pressure at a probe (``wall_pressure``): the pressure of the wall itself at the probe's
  point on its face, p = sum_b p_b W(x_b - x_face) / sum_b W over the boundary particles of the
  first layer (ghost offset below WALL_LAYER_FACTOR dp) within 2h whose normal lies within
  WALL_NORMAL_COS of the face's.  mDBC and mDBC2 give these particles the fluid's pressure
  (mDBC2's pressure cloning adds the hydrostatic step to their depth), so this reads the load on
  the wall rather than the fluid in front of it; under DBC it reads the DBC particles' own
  pressure.  NaN for a probe with no such particle (one given without a face normal).
- Force on a body: the sum over its boundary particles of the pressure and viscous forces that the
  fluid exerts, F = sum_b sum_a m_a m_b ((p_a + p_b)/(rho_a rho_b) + Pi_ab) grad_a W_ab (the
  reaction of the momentum equation's boundary term).
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from .cells import neighbour_rows
from .kernel import wendland_grad_factor, wendland_w
from .pairs import artificial_viscosity, inverse_distance2, momentum_factor


@njit(cache=True, parallel=True)
def kernel_sums(px, py, pz, fluid, fstart, g, k, rows_work, out_mass, out_vol, out_pv):
    """At each point: sum m_b W [kg/m^3], sum V_b W [-] and sum p_b V_b W [Pa] over fluid particles."""
    h = k.h
    support2 = 4.0 * h * h
    for q in prange(px.shape[0]):
        sm = 0.0
        sv = 0.0
        spv = 0.0
        rows = rows_work[numba.get_thread_id()]
        n = neighbour_rows(px[q], py[q], pz[q], g, rows)
        for r in range(n):
            # a plain signed range: sampling is 0.1 % of a run, so the unsigned row_range of the
            # pair loops (which avoids gathers) buys nothing here
            for j in range(fstart[rows[r, 0]], fstart[rows[r, 1]]):
                rx = px[q] - fluid.x[j]
                ry = py[q] - fluid.y[j]
                rz = pz[q] - fluid.z[j]
                r2 = rx * rx + ry * ry + rz * rz
                if r2 < support2:
                    w = wendland_w(math.sqrt(r2) / h, k.a_d)
                    vol = k.mass / fluid.rho[j]
                    sm += k.mass * w
                    sv += vol * w
                    spv += fluid.p[j] * vol * w
        out_mass[q] = sm
        out_vol[q] = sv
        out_pv[q] = spv


@njit(cache=True, parallel=True)
def boundary_forces(nb, bound, bbody, fluid, fstart, g, k, rows_work, out):
    """Force of the fluid on every boundary particle that belongs to a body [N], rows x, y, z."""
    h = k.h
    support2 = 4.0 * h * h
    for i in prange(nb):
        out[0, i] = 0.0
        out[1, i] = 0.0
        out[2, i] = 0.0
        if bbody[i] < 0:
            continue
        rows = rows_work[numba.get_thread_id()]
        n = neighbour_rows(bound.x[i], bound.y[i], bound.z[i], g, rows)
        bx, by, bz = bound.x[i], bound.y[i], bound.z[i]
        sx = 0.0
        sy = 0.0
        sz = 0.0
        for r in range(n):
            for j in range(fstart[rows[r, 0]], fstart[rows[r, 1]]):
                rx = fluid.x[j] - bx          # r_ab with a the fluid particle
                ry = fluid.y[j] - by
                rz = fluid.z[j] - bz
                r2 = rx * rx + ry * ry + rz * rz
                if r2 >= support2 or r2 < 1e-18:
                    continue
                f = wendland_grad_factor(math.sqrt(r2) / h, k.a_d, h)
                vdotr = (fluid.vx[j] - bound.vx[i]) * rx + (fluid.vy[j] - bound.vy[i]) * ry + \
                    (fluid.vz[j] - bound.vz[i]) * rz
                c_bar = k.cbar_c0 + k.cbar_local * (fluid.c[j] + bound.c[i])     # as in the pair loops (visc_cbar)
                visc = artificial_viscosity(k.alpha_bound, h, vdotr, inverse_distance2(r2, k.eta2), c_bar,
                                            0.5 * (fluid.rho[j] + bound.rho[i]))
                kk = k.mass * momentum_factor(k.mass, fluid.p[j], bound.p[i], fluid.inv_rho[j], bound.inv_rho[i], visc, f)
                sx += kk * rx
                sy += kk * ry
                sz += kk * rz
        out[0, i] = sx
        out[1, i] = sy
        out[2, i] = sz


# wall_pressures: the first boundary layer has |x_g - x_b| = dp (its centre lies dp/2 behind the
# modelled surface); the second 3 dp.  Boundary particles whose unit normal is within about 30
# degrees of the probe face's normal count (edge particles, with diagonal normals, do not).
WALL_LAYER_FACTOR = 1.75
WALL_NORMAL_COS = 0.85


@njit(cache=True, parallel=True)
def wall_pressures(px, py, pz, nx, ny, nz, bound, gox, goy, goz, bstart, g, k, layer, rows_work, out):
    """Kernel-weighted mean pressure [Pa] of the first-layer boundary particles facing along
    (nx, ny, nz) within 2h of each face point (px, py, pz); NaN where there are none (module
    docstring).  layer: the largest ghost offset of the first layer [m]."""
    h = k.h
    support2 = 4.0 * h * h
    for q in prange(px.shape[0]):
        sw = 0.0
        spw = 0.0
        rows = rows_work[numba.get_thread_id()]
        n = neighbour_rows(px[q], py[q], pz[q], g, rows)
        for r in range(n):
            for j in range(bstart[rows[r, 0]], bstart[rows[r, 1]]):
                rx = px[q] - bound.x[j]
                ry = py[q] - bound.y[j]
                rz = pz[q] - bound.z[j]
                r2 = rx * rx + ry * ry + rz * rz
                dist = math.sqrt(gox[j] * gox[j] + goy[j] * goy[j] + goz[j] * goz[j])
                if r2 >= support2 or dist >= layer:
                    continue
                if (gox[j] * nx[q] + goy[j] * ny[q] + goz[j] * nz[q]) < WALL_NORMAL_COS * dist:
                    continue
                w = wendland_w(math.sqrt(r2) / h, k.a_d)
                sw += w
                spw += bound.p[j] * w
        out[q] = spw / sw if sw > 0.0 else np.nan


def free_surface_levels(mass_profile: np.ndarray, z: np.ndarray, threshold: float) -> np.ndarray:
    """Free-surface height of each gauge from its mass profile (gauges x samples, z rising) [m].

    DualSPHysics' SWL rule (JDsGaugeItem.cpp, JGaugeSwl::CalculeCpuT; Capasso et al. 2021,
    eqs. 14-15), applied to each profile by ``first_surface_crossing``. Levels are heights above
    the tank floor because the samples start there.
    """
    return np.array([first_surface_crossing(profile, z, threshold) for profile in mass_profile])


def first_surface_crossing(profile: np.ndarray, z: np.ndarray, threshold: float) -> float:
    """The first wet-to-dry crossing of threshold, walking up the samples z from the bottom [m].

    A sample is wet where profile >= threshold (DualSPHysics counts a sample exactly at the limit
    as neither wet nor dry; that differs only on an exact tie). The surface lies between the last wet sample k of
    the first wet run and the dry sample k + 1 above it, interpolated linearly in the mass:
    z_k + (m_k - threshold) / (m_k - m_{k+1}) (z_{k+1} - z_k). Fluid above that dry sample is
    ignored. The edge cases follow JGaugeSwl::CalculeCpuT:

    - no wet sample at all: the bottom sample's z (0 for a gauge line that starts at the floor);
    - wet from the first wet sample up to the top sample: the top sample's z.
    """
    wet = profile >= threshold
    first_wet = int(np.argmax(wet))
    if not wet[first_wet]:
        return float(z[0])
    dry_above = np.nonzero(~wet[first_wet:])[0]
    if dry_above.size == 0:
        return float(z[-1])
    k = first_wet + int(dry_above[0]) - 1        # last wet sample below the first dry one
    frac = (profile[k] - threshold) / (profile[k] - profile[k + 1])
    return float(z[k] + frac * (z[k + 1] - z[k]))


def shepard_pressure(sum_vol: np.ndarray, sum_pv: np.ndarray, min_shepard: float) -> np.ndarray:
    """Shepard-normalised pressure sum p V W / sum V W [Pa]; 0 where the probe is dry."""
    wet = sum_vol >= min_shepard
    return np.where(wet, sum_pv / np.where(wet, sum_vol, 1.0), 0.0)
