"""Single-precision copies of the particle state for the pair loops (mixed precision).

The state is integrated in float64; the pair loops read float32 copies made once per evaluation,
so that each SIMD instruction works on 8 neighbours instead of 4 (AVX2; 16 with AVX-512,
vector_width.py).  This is the scheme of DualSPHysics' CPU code (Dominguez et al. 2022, Comput.
Part. Mech. 9, 867, section 3.1: pair arithmetic in single precision; with "Pos-Double" the
positions stay double), made safe by two shifts that keep the quantities that enter differences small:

- positions are stored relative to the centre of the grid, so |x| <= half the domain and a
  float32 position is exact to about 1e-7 m for a domain of 3 m: r_ab carries an error of about
  1e-6 of h;
- density is stored as the excess rho - rho0, so the density difference of the diffusion term,
  rho_a - rho_b, is exact to about 1e-6 kg/m^3 rather than 1e-4 (float32 of 1000).

Pressure, sound speed and 1/rho come from the float64 equation of state and are rounded once.
The pair loops sum each cell row in float32 and the row sums in float64 (interaction.py).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .cells import row_range
from .state import C, INV_RHO, P, RHO, VX, VY, VZ, X, Y, Z, PairConstants
from .vector_width import FLOAT32_LANES

# float32 lanes of one vector (8 for AVX2, 16 for AVX-512: vector_width.py); the copies have this
# many spare columns after the last particle, so that the pair loops may read whole vectors past
# the end of a candidate range (padded_end)
LANES = FLOAT32_LANES

# rows of the float32 copy; the boundary's copy has three more, the velocity its fluid neighbours'
# viscosity sees (STVX..: the wall's own, or its mDBC2 tangential velocity, solver/mdbc2.py)
SX, SY, SZ, SVX, SVY, SVZ, SRHO_EXCESS, SP, SC, SINV_RHO = range(10)
SINGLE_ROWS = 10
STVX, STVY, STVZ = 10, 11, 12
BOUNDARY_SINGLE_ROWS = 13
# float32 x of an mDBC2 boundary particle that is switched off: farther from every particle than
# any kernel support, so it adds exactly nothing to any pair sum (mdbc2.py), yet finite, so that
# the masked pair terms stay 0 rather than 0 * inf [m]
PARKED_X = 1.0e18


class SingleParticles(NamedTuple):
    """One particle set as the pair loops read it, float32, in cell order: position relative to
    the grid centre [m], velocity [m/s], density excess rho - rho0 [kg/m^3], pressure [Pa], sound
    speed [m/s], 1/rho [m^3/kg], and the velocity a fluid neighbour's viscosity sees [m/s] (the
    velocity itself, except for mDBC2 boundary particles)."""

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vz: np.ndarray
    rho_excess: np.ndarray
    p: np.ndarray
    c: np.ndarray
    inv_rho: np.ndarray
    tvx: np.ndarray
    tvy: np.ndarray
    tvz: np.ndarray


# bytes of alignment of every row of the copies (one AVX-512 vector, a cache line)
ALIGN_BYTES = 64


def aligned_rows(n: int, rows: int = SINGLE_ROWS) -> np.ndarray:
    """A zeroed float32 array of ``rows`` rows for n particles plus LANES spare columns, each
    row starting on a 64-byte boundary.

    An array from NumPy's allocator is only 16-byte aligned, with an offset that differs from run
    to run; aligned rows keep the vector loads' placement the same in every process. This was
    added to cure a 1e-11 m difference between a resumed and an uninterrupted run, and did not:
    that difference came from Numba's freshly compiled code against its cached copy
    (docs/performance.md, "Reproducibility"). It is kept as harmless, not as a fix.
    """
    per_row = ALIGN_BYTES // 4
    cols = -(-(n + LANES) // per_row) * per_row
    raw = np.zeros(rows * cols + per_row, np.float32)
    start = (-raw.ctypes.data % ALIGN_BYTES) // 4
    return raw[start:start + rows * cols].reshape(rows, cols)


def single_constants(k: PairConstants) -> PairConstants:
    """The pair constants as float32 (so that they do not promote the pair arithmetic)."""
    return PairConstants(*(np.float32(v) for v in k))


@njit(cache=True, parallel=True)
def fill_single(state, eos_rows, n, centre, rho0, out):
    """Write the float32 copy of the first n particles of ``state`` (with its EOS rows) into ``out``."""
    cx, cy, cz = centre[0], centre[1], centre[2]
    for i in prange(n):
        out[SX, i] = state[X, i] - cx
        out[SY, i] = state[Y, i] - cy
        out[SZ, i] = state[Z, i] - cz
        out[SVX, i] = state[VX, i]
        out[SVY, i] = state[VY, i]
        out[SVZ, i] = state[VZ, i]
        out[SRHO_EXCESS, i] = state[RHO, i] - rho0
        out[SP, i] = eos_rows[P, i]
        out[SC, i] = eos_rows[C, i]
        out[SINV_RHO, i] = eos_rows[INV_RHO, i]


@njit(cache=True, parallel=True)
def fill_viscous_rows(state, mode, n, mdbc2, tv_rows, on_row, mdbc, out):
    """The boundary copy's rows STVX.. and the switched-off mDBC2 particles (after ``fill_single``).

    Without mDBC2 every particle's viscous velocity is its own (the wall's) velocity.  With it
    (``mdbc2``), an mDBC particle (mode == mdbc) takes the state rows ``tv_rows``..+2, and one
    whose state row ``on_row`` is 0 is parked at PARKED_X: DualSPHysics v5.4 gives it mass 0
    (JSphCpu.cpp InteractionForcesFluid, BMODE_MDBC2OFF), which removes it from every fluid sum.
    """
    for i in prange(n):      # (every row loaded, then selected: no masked loads or stores,
        #                         which are slow where the mask is empty; integrator.predict_boundary)
        own = mdbc2 and mode[i] == mdbc
        tvx, tvy, tvz, on = state[tv_rows, i], state[tv_rows + 1, i], state[tv_rows + 2, i], state[on_row, i]
        vx, vy, vz, x = state[VX, i], state[VY, i], state[VZ, i], out[SX, i]
        out[STVX, i] = tvx if own else vx
        out[STVY, i] = tvy if own else vy
        out[STVZ, i] = tvz if own else vz
        out[SX, i] = PARKED_X if own and on == 0.0 else x


def single_view(rows: np.ndarray) -> SingleParticles:
    """The pair-loop view of a float32 copy made by ``fill_single`` (a fluid copy's viscous velocity
    is its velocity: the same rows)."""
    tv = (SVX, SVY, SVZ) if rows.shape[0] == SINGLE_ROWS else (STVX, STVY, STVZ)
    return SingleParticles(*(rows[r] for r in range(SINGLE_ROWS)), *(rows[r] for r in tv))


@njit(cache=True, inline="always")
def padded_end(lo, hi):
    """End of the candidate range lo .. hi rounded up to whole SIMD vectors (LANES).

    A stencil row holds 10-40 candidates.  Left to itself the vectoriser runs the last hi - lo mod
    LANES of them in a scalar loop, which costs as much as the vector part; reading
    up to LANES - 1 candidates past hi instead (masked out by j < hi, and the float32 copies have
    LANES spare columns at the end) keeps every row in the vector loop.
    """
    return lo + (hi - lo + LANES - 1) // LANES * LANES


@njit(cache=True, inline="always")
def candidates(lo, hi):
    """The candidate indices lo .. padded_end(lo, hi), and hi, unsigned (cells.row_range says why)."""
    return row_range(lo, padded_end(lo, hi)), np.uint64(hi)
