"""Modified dynamic boundary conditions (mDBC): boundary density from a mirrored ghost node.

English, Dominguez, Vacondio, Crespo, Stansby, Lind, Chiapponi, Gomez-Gesteira 2022, "Modified
dynamic boundary conditions (mDBC) for general-purpose smoothed particle hydrodynamics (SPH):
application to tank sloshing, dam break and fish pass problems", Comp. Part. Mech. 9, 1-15,
eqs. 6-9:

  At the ghost node x_g, a first-order consistent (kernel-gradient-corrected) interpolation over
  fluid particles f gives rho_g and grad rho_g from the 4x4 system
      sum_f V_f [W, (x_f - x_g) W; grad W, (x_f - x_g) (x) grad W] [rho_g; grad rho_g]
          = sum_f V_f rho_f [W; grad W],     grad W = grad_{x_g} W(x_g - x_f),
  and the boundary particle takes the linear extrapolation rho_b = rho_g + (x_b - x_g) . grad rho_g.

Where the system is ill-conditioned (|det| of the h-scaled matrix below ``det_min``, few fluid
neighbours) the Shepard value sum V_f rho_f W / sum V_f W is used; with no fluid near the ghost
node the density stays rho0.  Boundary densities are kept >= rho0, as for DBC, so that walls do
not attract fluid.  Slip mode ``mdbc_slip: vel0``: the wall's own velocity (zero for fixed
walls), DualSPHysics' "DBC vel=0" default (SlipMode 1).

mDBC2 (``mdbc_slip: noslip`` or ``freeslip``) and its no-penetration correction: solver/mdbc2.py.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np
from numba import njit, prange

from .cells import MAX_ROWS, cell_of, count_in_box, neighbour_rows
from .kernel import wendland_grad_factor_unchecked, wendland_w_unchecked
from .scratch import per_thread
from .simd import FOUR, ONE, TWO, ZERO
from .single import candidates

# |det| of the h-scaled correction matrix below which the Shepard fallback is used
# (DualSPHysics' mDBC determinant limit, 1e-3).
DET_MIN = 1e-3


@njit(cache=True)
def solve4(a, b, out):
    """Solve the 4x4 system a x = b by Gaussian elimination with partial pivoting; returns det(a).

    a and b are overwritten.  A zero pivot returns det 0 and leaves out unspecified.
    """
    det = 1.0
    for col in range(4):
        piv = col
        for r in range(col + 1, 4):
            if abs(a[r, col]) > abs(a[piv, col]):
                piv = r
        if a[piv, col] == 0.0:
            return 0.0
        if piv != col:
            det = -det
            for k in range(4):
                a[col, k], a[piv, k] = a[piv, k], a[col, k]
            b[col], b[piv] = b[piv], b[col]
        det *= a[col, col]
        for r in range(col + 1, 4):
            factor = a[r, col] / a[col, col]
            for k in range(col, 4):
                a[r, k] -= factor * a[col, k]
            b[r] -= factor * b[col]
    for r in range(3, -1, -1):
        acc = b[r]
        for k in range(r + 1, 4):
            acc -= a[r, k] * out[k]
        out[r] = acc / a[r, r]
    return det


class GhostStencils(NamedTuple):
    """The stencil rows (cells.neighbour_rows) of every mDBC particle's ghost node, in boundary order.

    A fixed wall's ghost nodes do not move, so once the boundary rests their rows are found once
    and every step then only reads them (measured: the mDBC densities 1.17 x faster,
    docs/performance.md item 13).  While the gate rises the boundary is re-sorted at every
    evaluation, and the rows are found per wet ghost node instead, as they are needed.
    """

    rows: np.ndarray     # (nb, MAX_ROWS, 2) int32: first and one-past-last cell of each row
    counts: np.ndarray   # (nb,) int32: rows of each ghost node; 0 for non-mDBC particles


def ghost_stencils(nb: int) -> GhostStencils:
    """Zeroed stencil storage for nb boundary particles (72 bytes each)."""
    return GhostStencils(np.zeros((nb, MAX_ROWS, 2), np.int32), np.zeros(nb, np.int32))


@njit(cache=True, parallel=True)
def find_ghost_stencils(nb, bound, gox, goy, goz, bmode, g, stencils, rows_work):
    """Fill ``stencils`` with the rows of every mDBC particle's (bmode == 1) ghost node."""
    out_rows, out_counts = stencils.rows, stencils.counts    # (see flag_wet_ghosts: no writes through a tuple)
    for i in prange(nb):
        n = 0
        if bmode[i] == 1:
            rows = rows_work[numba.get_thread_id()]
            n = neighbour_rows(bound.x[i] + gox[i], bound.y[i] + goy[i], bound.z[i] + goz[i], g, rows)
            for r in range(n):
                out_rows[i, r, 0] = rows[r, 0]
                out_rows[i, r, 1] = rows[r, 1]
        out_counts[i] = n


@njit(cache=True, parallel=True)
def flag_wet_ghosts(nb, bound, gox, goy, goz, bmode, fstart, g, rho0, flag):
    """Flag the mDBC particles whose ghost node has fluid near it; the others (dry walls) get rho0."""
    brho = bound.rho     # (writes inside prange through a tuple's attribute are lost in Numba 0.68;
    #                     through an array taken from it before the loop they are kept)
    for i in prange(nb):
        flag[i] = False
        if bmode[i] != 1:
            continue
        c = cell_of(bound.x[i] + gox[i], bound.y[i] + goy[i], bound.z[i] + goz[i], g)
        if c >= 0 and count_in_box(c, fstart, g) > 0:
            flag[i] = True
        else:
            brho[i] = rho0


@njit(cache=True, inline="always")
def stencil_ghost_sums(sx, sy, sz, fluid, fstart, rows, n, k, with_velocity):
    """The sums of ``ghost_sums`` over the first n stencil rows ``rows`` (float32 per row,
    float64 across rows).  ``with_velocity``: pass a constant, so that the compiled loop keeps or
    drops the velocity sums."""
    sums = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for r in range(n):
        row = ghost_sums(sx, sy, sz, fluid, fstart[rows[r, 0]], fstart[rows[r, 1]], k, with_velocity)
        sums = add_sums(sums, row)
    return sums


@njit(cache=True, parallel=True, fastmath=True, error_model="numpy")
def _ghost_densities(wet, bound, gox, goy, goz, fluid, fstart, g, k, centre, det_min, work, rows_work, stencils,
                     stored):
    brho = bound.rho
    rho0 = np.float64(k.rho0)
    for w in prange(wet.shape[0]):
        i = wet[w]
        gx = bound.x[i] + gox[i]
        gy = bound.y[i] + goy[i]
        gz = bound.z[i] + goz[i]
        # the ghost node in the frame of the float32 copies (single.py)
        sx, sy, sz = np.float32(gx - centre[0]), np.float32(gy - centre[1]), np.float32(gz - centre[2])
        if stored:
            sums = stencil_ghost_sums(sx, sy, sz, fluid, fstart, stencils.rows[i], stencils.counts[i], k, False)
        else:
            rows = rows_work[numba.get_thread_id()]
            sums = stencil_ghost_sums(sx, sy, sz, fluid, fstart, rows, neighbour_rows(gx, gy, gz, g, rows), k, False)
        excess = _extrapolate(sums, work[numba.get_thread_id()], gox[i], goy[i], goz[i], 1.0 / k.h, det_min)
        brho[i] = rho0 + max(excess, 0.0)


def mdbc_density(nb, bound, gox, goy, goz, bmode, fluid, fstart, g, k, centre, det_min, work, rows_work, stencils,
                 stored, flag):
    """Overwrite the density bound.rho of every mDBC boundary particle (bmode == 1) from its ghost node.

    bound: the float64 boundary view; fluid: the fluid's float32 copy and k the float32 pair
    constants (single.py; the sums are single precision per stencil row, double across rows, and
    the 4x4 solve double); centre: the origin of the copies' positions [m].
    gox, goy, goz: ghost node minus particle position [m]; stencils: the ghost nodes' rows
    (GhostStencils), used where ``stored`` (found by find_ghost_stencils at the present boundary
    order and positions), else found here with the stencil scratch rows_work.  work: scratch of
    shape (threads, 3, 4, 4) and flag a bool scratch of nb, so that nothing is allocated but the
    list of wet ghost nodes, which ``share_evenly`` deals out to the threads.
    """
    flag_wet_ghosts(nb, bound, gox, goy, goz, bmode, fstart, g, np.float64(k.rho0), flag)
    wet = share_evenly(np.flatnonzero(flag[:nb]))
    _ghost_densities(wet, bound, gox, goy, goz, fluid, fstart, g, k, centre, det_min, work, rows_work, stencils, stored)


def share_evenly(items: np.ndarray) -> np.ndarray:
    """``items`` reordered so that the equal contiguous chunks of a static ``prange`` give thread t
    the items t, t + T, t + 2T, ... (T threads).

    The wet ghost nodes come in cell order, and neighbouring ones cost alike: on SPHERIC2 at
    t = 0.7 s the first half held 59 % of the candidates, so one thread had most of the work.
    Interleaved, the threads get even shares (measured: the mDBC densities 1.09 x faster,
    docs/performance.md item 15); each ghost node is computed alone, so nothing else changes.
    """
    threads = numba.get_num_threads()
    return np.concatenate([items[t::threads] for t in range(threads)]) if threads > 1 else items


@njit(cache=True, inline="always")
def add_sums(s, t):
    """Element-wise sum of two 20-tuples of ghost-node sums (the row's float32 ones into float64)."""
    return (s[0] + t[0], s[1] + t[1], s[2] + t[2], s[3] + t[3], s[4] + t[4], s[5] + t[5], s[6] + t[6],
            s[7] + t[7], s[8] + t[8], s[9] + t[9], s[10] + t[10], s[11] + t[11], s[12] + t[12],
            s[13] + t[13], s[14] + t[14], s[15] + t[15], s[16] + t[16], s[17] + t[17], s[18] + t[18],
            s[19] + t[19])


@njit(cache=True, inline="always")
def ghost_sums(gx, gy, gz, fluid, lo, hi, k, with_velocity):
    """The 17 distinct sums of the 4x4 system of the ghost node (gx, gy, gz) over fluid[lo:hi],
    then (where ``with_velocity``, else zeros) sum V W v, the numerator of mDBC2's Shepard velocity
    (DualSPHysics v5.4 InteractionMdbc2CorrectionT2, velp1): 20 sums.

    With x = (x_f - x_g)/h, V the volume, W the kernel and G = -F h V (grad_g W = G x / h ... scaled):
      row 0:      sum V W [1, x1, x2, x3],       rhs sum V W e
      rows 1-3:   sum G x_k [1, x1, x2, x3],    rhs sum G x_k e     (the 3x3 block is symmetric)
    where e = rho_f - rho0: the system is linear in rho and sum V [W, G x] rho0 = rho0 x (first
    column), so solving with e gives rho_g - rho0 and grad rho exactly, and keeps the single-
    precision sums free of the large common part rho0.
    Single precision (float32 copies, positions relative to the grid centre); branch-free
    (candidates outside 2h, or past hi in the padded range, add zero), so the loop runs 8 or 16 lanes.
    """
    h = k.h
    support2 = FOUR * h * h
    inv_h = ONE / h
    w0 = w1 = w2 = w3 = wr = g1 = g2 = g3 = g11 = g12 = g13 = g22 = g23 = g33 = gr1 = gr2 = gr3 = ZERO
    vx = vy = vz = ZERO
    span, hi = candidates(lo, hi)
    for j in span:
        rx = fluid.x[j] - gx              # x_f - x_g
        ry = fluid.y[j] - gy
        rz = fluid.z[j] - gz
        r2 = rx * rx + ry * ry + rz * rz
        inside = ONE if (r2 < support2) and (j < hi) else ZERO
        q = min(math.sqrt(r2) * inv_h, TWO)
        e = fluid.rho_excess[j]
        vol = inside * k.mass * fluid.inv_rho[j]
        kw = wendland_w_unchecked(q, k.a_d) * vol
        kg = -wendland_grad_factor_unchecked(q, k.a_d, h) * h * vol    # grad_g W = F (x_g - x_f), scaled by h
        x1, x2, x3 = rx * inv_h, ry * inv_h, rz * inv_h
        w0 += kw
        w1 += kw * x1
        w2 += kw * x2
        w3 += kw * x3
        wr += kw * e
        g1 += kg * rx
        g2 += kg * ry
        g3 += kg * rz
        g11 += kg * rx * x1
        g12 += kg * rx * x2
        g13 += kg * rx * x3
        g22 += kg * ry * x2
        g23 += kg * ry * x3
        g33 += kg * rz * x3
        gr1 += kg * rx * e
        gr2 += kg * ry * e
        gr3 += kg * rz * e
        if with_velocity:         # (one loop for both: the candidates are loaded and weighed once)
            vx += kw * fluid.vx[j]
            vy += kw * fluid.vy[j]
            vz += kw * fluid.vz[j]
    return (w0, w1, w2, w3, wr, g1, g2, g3, g11, g12, g13, g22, g23, g33, gr1, gr2, gr3, vx, vy, vz)


@njit(cache=True, inline="always")
def _extrapolate(s, scratch, ox, oy, oz, inv_h, det_min):
    """rho_b - rho0 from the ghost node's sums (of e = rho - rho0): the corrected value and
    gradient, or Shepard if ill-conditioned; 0 with no fluid near."""
    (w0, w1, w2, w3, wr, g1, g2, g3, g11, g12, g13, g22, g23, g33, gr1, gr2, gr3) = s[:17]
    if w0 <= 0.0:
        return 0.0
    a = scratch[0]
    rhs = scratch[1, 0]
    sol = scratch[2, 0]
    a[0, 0], a[0, 1], a[0, 2], a[0, 3] = w0, w1, w2, w3
    a[1, 0], a[1, 1], a[1, 2], a[1, 3] = g1, g11, g12, g13
    a[2, 0], a[2, 1], a[2, 2], a[2, 3] = g2, g12, g22, g23
    a[3, 0], a[3, 1], a[3, 2], a[3, 3] = g3, g13, g23, g33
    rhs[0], rhs[1], rhs[2], rhs[3] = wr, gr1, gr2, gr3
    shepard = wr / w0
    det = solve4(a, rhs, sol)
    if abs(det) >= det_min:
        # e_b = e_g + (x_b - x_g) . grad rho, with sol[1:] = h grad rho and (ox, oy, oz) = x_g - x_b
        return sol[0] - (ox * sol[1] + oy * sol[2] + oz * sol[3]) * inv_h
    return shepard


def mdbc_work() -> np.ndarray:
    """Per-thread scratch for mdbc_density, each thread's part on cache lines of its own (scratch.py)."""
    return per_thread((3, 4, 4))
