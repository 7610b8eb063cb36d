"""mDBC2 (DualSPHysics v5.4) and its no-penetration correction, on top of mDBC (solver/mdbc.py).

mDBC2 (``mdbc_slip: noslip`` or ``freeslip``; DualSPHysics v5.4 SlipMode 2 / 3, JSphCpu_mdbc.cpp
InteractionMdbc2CorrectionT2; English et al. 2022 section 2.3 for the velocity mirror):
  - a particle whose ghost node has no fluid within 2h is switched off: it gets rho0 and drops out
    of the fluid's sums (DualSPHysics gives it mass 0, BMODE_MDBC2OFF), so a dry wall neither
    pushes nor pulls;
  - the ghost density is the corrected value rho_g itself (no gradient extrapolation) where the
    kernel sum sum V W >= 0.1 and the matrix is invertible (|det| >= 1e-3) and well conditioned
    (dp^2 ||A||_inf ||A^-1||_inf <= 50), else Shepard (kept >= rho0 where sum V W < 0.1);
  - pressure cloning: p_b = c0^2 (rho_g - rho0) + rho0 ((g - a_wall) . n) ((x_b - x_g) . n), with
    n the unit normal and g the gravity vector, and rho_b = rho0 + p_b / c0^2 (Mdbc2PressClone),
    held over the step without the DBC clamp at rho0;
  - the ghost velocity v_g is the Shepard mean of the fluid's; the boundary particle takes
    v_b = 2 v_wall - v_g (no-slip) or v_g (free slip), and the fluid's viscosity sees its
    tangential part (v_b - (v_b . n) n), while the continuity term keeps the wall's velocity.
No-penetration (``mdbc_no_penetration``; DualSPHysics v5.4 MDBC2_NoPen, JSphCpu.cpp
InteractionForcesFluid and ComputeSymplecticCorr): see ``no_penetration_velocities``.
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from .cells import neighbour_rows, row_range, rows_within
from .mdbc import flag_wet_ghosts, share_evenly, stencil_ghost_sums
from .state import GX, GY, GZ, ON, RHO, TVX, TVY, TVZ, VX, VY, VZ, X, Y, Z

# DualSPHysics v5.4 JSphCpu_mdbc.cpp InteractionMdbc2CorrectionT2: below this kernel sum sum V W
# the ghost density is Shepard's, kept >= rho0 [-]; above this scaled condition number
# dp^2 ||A||_inf ||A^-1||_inf the corrected value is replaced by Shepard's [-]
MDBC2_MIN_KERNEL_SUM = 0.1
MDBC2_MAX_CONDITION = 50.0
# slip modes (case key mdbc_slip; vel0 is plain mDBC, solver/mdbc.py)
NOSLIP, FREESLIP = 0, 1


@njit(cache=True)
def invert4(a, inv, lu):
    """Inverse of the 4x4 matrix a into inv; returns det(a), 0 for a singular matrix (inv then
    unspecified).  Gaussian elimination with partial pivoting, as ``mdbc.solve4``, done once on
    the copy ``lu`` (4x4 scratch) for the four unit right-hand sides together: the operations per
    column of four calls of ``solve4`` (the same numbers to round-off; the compiled loops may
    fuse multiply-adds differently), with the matrix eliminated once instead of four times.
    Not shared with ``solve4``: one elimination for 4 x m right-hand sides serving both made
    plain mDBC's ``solve4`` 1.8 x slower (1.91 against 1.06 ms per 12,839 systems, one thread,
    in one process), so the one-column solve keeps its own loop."""
    lu[:, :] = a
    for r in range(4):
        for c in range(4):
            inv[r, c] = 1.0 if r == c else 0.0
    det = 1.0
    for col in range(4):
        piv = col
        for r in range(col + 1, 4):
            if abs(lu[r, col]) > abs(lu[piv, col]):
                piv = r
        if lu[piv, col] == 0.0:
            return 0.0
        if piv != col:
            det = -det
            for k in range(4):
                lu[col, k], lu[piv, k] = lu[piv, k], lu[col, k]
                inv[col, k], inv[piv, k] = inv[piv, k], inv[col, k]
        det *= lu[col, col]
        for r in range(col + 1, 4):
            factor = lu[r, col] / lu[col, col]
            for k in range(col, 4):
                lu[r, k] -= factor * lu[col, k]
            for c in range(4):
                inv[r, c] -= factor * inv[col, c]
    for c in range(4):                  # back-substitution, one column at a time, in place
        for r in range(3, -1, -1):
            acc = inv[r, c]
            for k in range(r + 1, 4):
                acc -= lu[r, k] * inv[k, c]
            inv[r, c] = acc / lu[r, r]
    return det


@njit(cache=True, inline="always")
def _inf_norm(m):
    """The infinity norm (largest absolute row sum) of a 4x4 matrix."""
    best = 0.0
    for r in range(4):
        best = max(best, abs(m[r, 0]) + abs(m[r, 1]) + abs(m[r, 2]) + abs(m[r, 3]))
    return best


@njit(cache=True, inline="always")
def _mdbc2_excess(s, scratch, h, dp, det_min):
    """rho_g - rho0 at the ghost node from its sums (of e = rho - rho0), DualSPHysics v5.4's mDBC2
    choice: Shepard (>= 0) where sum V W < MDBC2_MIN_KERNEL_SUM; the corrected value where the
    unscaled matrix A is invertible and dp^2 ||A||_inf ||A^-1||_inf <= MDBC2_MAX_CONDITION; else Shepard.

    A in SI units from the h-scaled sums of ``ghost_sums``: A[0, 0] = w0, A[0, k] = h w_k,
    A[k, 0] = g_k / h, A[k, l] = g_kl; right-hand side [wr, gr_k / h].
    """
    (w0, w1, w2, w3, wr, g1, g2, g3, g11, g12, g13, g22, g23, g33, gr1, gr2, gr3) = s[:17]
    shepard = wr / w0
    if w0 < MDBC2_MIN_KERNEL_SUM:
        return max(shepard, 0.0)
    a, inv = scratch[0], scratch[1]
    inv_h = 1.0 / h
    a[0, 0], a[0, 1], a[0, 2], a[0, 3] = w0, h * w1, h * w2, h * w3
    a[1, 0], a[1, 1], a[1, 2], a[1, 3] = g1 * inv_h, g11, g12, g13
    a[2, 0], a[2, 1], a[2, 2], a[2, 3] = g2 * inv_h, g12, g22, g23
    a[3, 0], a[3, 1], a[3, 2], a[3, 3] = g3 * inv_h, g13, g23, g33
    det = invert4(a, inv, scratch[2])
    if abs(det) < det_min:
        return shepard
    if dp * dp * _inf_norm(a) * _inf_norm(inv) > MDBC2_MAX_CONDITION:
        return shepard
    return inv[0, 0] * wr + (inv[0, 1] * gr1 + inv[0, 2] * gr2 + inv[0, 3] * gr3) * inv_h


@njit(cache=True, inline="always")
def _switch_off(bs, i, rho0):
    """An mDBC2 particle with no fluid near its ghost node: rho0, off, and the tangential part of
    the wall's velocity (DualSPHysics v5.4 InteractionMdbc2CorrectionT2, BMODE_MDBC2OFF)."""
    bs[RHO, i] = rho0
    bs[ON, i] = 0.0
    _set_tangential(bs, i, bs[VX, i], bs[VY, i], bs[VZ, i])


@njit(cache=True, inline="always")
def _set_tangential(bs, i, vx, vy, vz):
    """bs[TVX.., i] = v - (v . n) n with n the unit normal along the ghost offset (Mdbc2TangenVel)."""
    gx, gy, gz = bs[GX, i], bs[GY, i], bs[GZ, i]
    inv = 1.0 / math.sqrt(gx * gx + gy * gy + gz * gz)
    nx, ny, nz = gx * inv, gy * inv, gz * inv
    vn = vx * nx + vy * ny + vz * nz
    bs[TVX, i] = vx - vn * nx
    bs[TVY, i] = vy - vn * ny
    bs[TVZ, i] = vz - vn * nz


@njit(cache=True, parallel=True)
def _switch_off_dry(nb, bs, bmode, wet, rho0):
    for i in prange(nb):
        if bmode[i] == 1 and not wet[i]:
            _switch_off(bs, i, rho0)


@njit(cache=True, parallel=True, fastmath=True, error_model="numpy")
def _ghost_states2(wet, bs, fluid, fstart, g, k, centre, det_min, dp, c0, gravity, gate, gate_acc, slip,
                   work, rows_work, stencils, stored):
    rho0 = np.float64(k.rho0)
    h = np.float64(k.h)
    for w in prange(wet.shape[0]):
        i = wet[w]
        ox, oy, oz = bs[GX, i], bs[GY, i], bs[GZ, i]
        gx, gy, gz = bs[X, i] + ox, bs[Y, i] + oy, bs[Z, i] + oz
        sx, sy, sz = np.float32(gx - centre[0]), np.float32(gy - centre[1]), np.float32(gz - centre[2])
        if stored:
            sums = stencil_ghost_sums(sx, sy, sz, fluid, fstart, stencils.rows[i], stencils.counts[i], k, True)
        else:
            rows = rows_work[numba.get_thread_id()]
            sums = stencil_ghost_sums(sx, sy, sz, fluid, fstart, rows, neighbour_rows(gx, gy, gz, g, rows), k, True)
        w0, vx, vy, vz = sums[0], sums[17], sums[18], sums[19]
        if w0 <= 0.0:      # no fluid within 2h of the ghost node (DualSPHysics: "unsubmerged")
            _switch_off(bs, i, rho0)
            continue
        excess = _mdbc2_excess(sums, work[numba.get_thread_id()], h, dp, det_min)
        # pressure cloning: p_b = c0^2 e_g + rho0 ((g - a_wall) . n) ((x_b - x_g) . n), g = (0, 0, -gravity)
        dist = math.sqrt(ox * ox + oy * oy + oz * oz)
        nz = oz / dist
        wall_acc = gate_acc if gate[i] == 1 else 0.0        # the wall's vertical acceleration [m/s^2]
        p_b = c0 * c0 * excess + rho0 * dist * (gravity + wall_acc) * nz
        bs[RHO, i] = rho0 + p_b / (c0 * c0)
        bs[ON, i] = 1.0
        vx, vy, vz = vx / w0, vy / w0, vz / w0          # Shepard velocity of the ghost node
        if slip == NOSLIP:                               # v_b = 2 v_wall - v_g
            vx, vy, vz = 2.0 * bs[VX, i] - vx, 2.0 * bs[VY, i] - vy, 2.0 * bs[VZ, i] - vz
        _set_tangential(bs, i, vx, vy, vz)


def mdbc2_state(nb, bound, bs, bmode, fluid, fstart, g, k, centre, det_min, dp, c0, gravity, gate, gate_acc,
                slip, work, rows_work, stencils, stored, flag):
    """mDBC2: density (pressure cloning), on flag and viscous velocity of every mDBC particle, into
    the rows RHO, ON and TVX.. of the boundary state ``bs`` (module docstring).

    bound: the float64 view of ``bs`` (state.particles); fluid: the fluid's float32 copy, k the
    float32 pair constants; dp [m], c0 [m/s], gravity [m/s^2] (acting in -z); gate: the gate flag
    per boundary particle and gate_acc the gate's present upward acceleration [m/s^2] (the wall
    acceleration of the pressure cloning; fixed walls: 0); slip: NOSLIP or FREESLIP.  Scratch as
    for ``mdbc_density``.
    """
    rho0 = np.float64(k.rho0)
    flag_wet_ghosts(nb, bound, bs[GX], bs[GY], bs[GZ], bmode, fstart, g, rho0, flag)
    _switch_off_dry(nb, bs, bmode, flag, rho0)
    wet = share_evenly(np.flatnonzero(flag[:nb]))
    _ghost_states2(wet, bs, fluid, fstart, g, k, centre, det_min, dp, c0, gravity, gate, gate_acc, slip, work,
                   rows_work, stencils, stored)


@njit(cache=True, parallel=True)
def no_penetration_velocities(nf, fs, bs, bmode, bstart, g, dp, in_offsets, rows_work, out):
    """The no-penetration correction of DualSPHysics v5.4 (MDBC2_NoPen; JSphCpu.cpp
    InteractionForcesFluid, "No Penetration Correction", and ComputeNoPenVel) for every fluid
    particle, into out[0:3] (the velocity correction per axis [m/s], 0 on an axis with no
    request) and out[3] (the number of requests over the three axes; 0 = none).

    For each mDBC particle b of the first layer (ghost offset L = |x_g - x_b| < 1.75 dp) within
    1.25 dp of fluid particle a, with unit normal n and normal distance n . r_ab below 0.75 L,
    each axis c with |n_c| > 0.001 dp is treated on its own: where a approaches the wall along
    that axis ((v_a - v_wall)_c n_c < 0) and r_c n_c < 0.75 u, b asks for
        dv_c = -(3 - 4 max(|r_c / n_c| / u, 0.25)) (v_a - v_wall)_c n_c^2,
    and the requests are averaged per axis.  The corrector then replaces the velocity update of
    each corrected axis only (integrator.py, ``apply_no_penetration``).

    The length unit u (case key ``mdbc_nopen_ratio``):
    - in_offsets False ("dsph"): u = 1 m, as DualSPHysics releases it.  At the spacings where the
      correction acts (|r| <= 1.25 dp, well below 0.25 m) the factor is then 2 unless the normal
      nearly lies in the wall's plane along c, so an approaching component is mirrored.
    - in_offsets True ("offset"): u = L, which makes the ratio dimensionless and measures it in
      the same unit as DualSPHysics' own layer test (n . r_ab < 0.75 L).  On a flat wall the
      factor is then 2 within L/4 of b, 1 at the modelled surface (L/2: the approach is stopped)
      and 0 at the layer limit 3L/4, continuous in the distance.  This reading is this project's,
      not a released DualSPHysics formula; docs/physics.md gives the runs that measured it.
    fs, bs: the float64 states at the corrector's evaluation.
    """
    near, layer, tiny = 1.25 * dp, 1.75 * dp, 0.001 * dp
    for i in prange(nf):
        rows = rows_work[numba.get_thread_id()]
        xi, yi, zi = fs[X, i], fs[Y, i], fs[Z, i]
        n = rows_within(xi, yi, zi, near, g, rows)     # (the 2h stencil trimmed to 1.25 dp: same order)
        sx = sy = sz = cx = cy = cz = 0.0
        for r in range(n):
            for j in row_range(bstart[rows[r, 0]], bstart[rows[r, 1]]):
                if bmode[j] != 1:
                    continue
                rx, ry, rz = xi - bs[X, j], yi - bs[Y, j], zi - bs[Z, j]
                if rx * rx + ry * ry + rz * rz >= near * near:
                    continue
                gx, gy, gz = bs[GX, j], bs[GY, j], bs[GZ, j]
                norm = math.sqrt(gx * gx + gy * gy + gz * gz)
                nx, ny, nz = gx / norm, gy / norm, gz / norm
                if not (nx * rx + ny * ry + nz * rz < 0.75 * norm and norm < layer):
                    continue
                unit = norm if in_offsets else 1.0
                dsx, dcx = _axis_request(fs[VX, i] - bs[VX, j], nx, rx, tiny, unit)
                dsy, dcy = _axis_request(fs[VY, i] - bs[VY, j], ny, ry, tiny, unit)
                dsz, dcz = _axis_request(fs[VZ, i] - bs[VZ, j], nz, rz, tiny, unit)
                sx, sy, sz, cx, cy, cz = sx + dsx, sy + dsy, sz + dsz, cx + dcx, cy + dcy, cz + dcz
        out[0, i] = sx / cx if cx > 0.0 else 0.0
        out[1, i] = sy / cy if cy > 0.0 else 0.0
        out[2, i] = sz / cz if cz > 0.0 else 0.0
        out[3, i] = cx + cy + cz


@njit(cache=True, inline="always")
def _axis_request(dv, nc, rc, tiny, unit):
    """One boundary particle's no-penetration request on one axis: (dv_c, 1) or (0, 0)
    (DualSPHysics v5.4 JSphCpu.cpp ComputeNoPenVel; see ``no_penetration_velocities``).
    dv: (v_a - v_wall)_c [m/s]; nc: the unit normal's component; rc: (x_a - x_b)_c [m];
    unit: the length [m] the ratio |rc / nc| is measured in (1 m as released, or the ghost offset)."""
    if rc * nc < 0.75 * unit and abs(nc) > tiny and dv * nc < 0.0:
        factor = 3.0 - 4.0 * max(abs(rc / nc) / unit, 0.25)
        return -factor * dv * nc * nc, 1.0
    return 0.0, 0.0
