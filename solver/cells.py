"""Cell-linked lists: a uniform grid of cells of side 2h / CELL_DIVISIONS (narrower in x), particles reordered by cell.

Monaghan & Lattanzio 1985 (linked lists); Dominguez et al. 2011, Int. J. Numer. Meth. Fluids 67,
2026 (cell-sorted arrays as in DualSPHysics).  Cell c = cx + nx (cy + ny cz).

Why cells smaller than the support, with 8-lane vectors: with cells of side 2h a particle checks
the 27 cells around it, a volume of (6h)^3 = 216 h^3, for neighbours within a sphere of 33.5 h^3:
84 % of the distance checks find nothing.  With cells of side 2h / D and the stencil of
``neighbour_rows`` (only the rows of cells that reach within 2h of the particle, each trimmed in
x to the cells that do), the checked volume shrinks towards the sphere, but a particle has
(2 D + 1)^2 rows instead of 9, and every row ends in a reduction of its vector sums.  With
16-lane vectors the rows of h-cells are one or two vectors long, so those reductions cost more
than the extra candidates of 2h-cells: D is 2 for AVX2 and 1 for AVX-512 (vector_width.py).

In x the cells are ``X_SPLIT`` times narrower still.  The cells of one x-row are contiguous in the
sorted arrays, so one row is one index range, and with narrow x-cells that range is trimmed to
within a fraction of a cell of the support instead of whole cells: a row of 2h-cells spans 6h
untrimmed, and 4h plus h/2 trimmed (measured: about 1.2 x faster pair loops, docs/performance.md
item 11).  One support radius of padding cells on every side lets the stencil run without bounds
checks.
Particles outside the grid, or flagged invalid, go to a last "excluded" bin.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .vector_width import FLOAT32_LANES

# cells per support radius 2h: cells of side h with 8 float32 lanes (AVX2), of side 2h with 16
# (AVX-512), where a long row fills whole vectors and the per-row reductions of the short rows of
# h-cells cost more than the extra candidates (docs/performance.md, item 1; measured)
CELL_DIVISIONS = 1 if FLOAT32_LANES >= 16 else 2
# most stencil rows a point can have: (2 D + 1)^2
MAX_ROWS = (2 * CELL_DIVISIONS + 1) ** 2
# cells in x per cell side in y and z: the particles of a stencil row (fixed y, z) are contiguous
# and sorted by x in steps of this fraction of a cell, so a row is trimmed in x to within a
# fraction of the support instead of whole cells (docs/performance.md, item 11; measured)
X_SPLIT = 4



@njit(cache=True, inline="always")
def row_range(lo, hi):
    """range(lo, hi) over unsigned indices, for the loops over one stencil row.

    Numba wraps a signed index that may be negative (a[-1] is the last element); that select on
    every lane makes LLVM load the candidates with gather instructions instead of contiguous
    vector loads (measured: 1.4 x slower pair loops).  Unsigned indices cannot be negative.
    """
    return range(np.uint64(lo), np.uint64(hi))

class GridArgs(NamedTuple):
    """The grid as the compiled loops see it (one argument instead of ten)."""

    ox: float          # origin of the region that holds particles [m]
    oy: float
    oz: float
    inv_size: float    # 1 / cell side in y and z [1/m]
    inv_size_x: float  # 1 / cell side in x [1/m]: X_SPLIT times inv_size
    nx: int            # cells per axis, padding included
    ny: int
    nz: int
    pad: int           # padding cells per side in y and z = cells per support radius 2h
    pad_x: int         # padding cells per side in x = pad * X_SPLIT


@dataclass(frozen=True)
class Grid:
    """Uniform cell grid, finer in x: cell (cx, cy, cz) covers origin + (c - pad) * side ...
    origin + (c - pad + 1) * side per axis, with side = size / x_split in x and size in y, z."""

    origin: tuple[float, float, float]
    size: float
    nx: int
    ny: int
    nz: int
    pad: int = CELL_DIVISIONS
    x_split: int = X_SPLIT

    @property
    def ncells(self) -> int:
        return self.nx * self.ny * self.nz

    @property
    def sides(self) -> tuple[float, float, float]:
        """Cell side per axis [m]."""
        return self.size / self.x_split, self.size, self.size

    @property
    def pads(self) -> tuple[int, int, int]:
        """Padding cells per side, per axis."""
        return self.pad * self.x_split, self.pad, self.pad

    @property
    def upper(self) -> tuple[float, float, float]:
        """Upper corner of the region that holds particles [m]."""
        return tuple(o + (n - 2 * p) * s for o, n, p, s in zip(self.origin, (self.nx, self.ny, self.nz),
                                                                 self.pads, self.sides))

    def args(self) -> GridArgs:
        return GridArgs(self.origin[0], self.origin[1], self.origin[2], 1.0 / self.size,
                        self.x_split / self.size, self.nx, self.ny, self.nz, self.pad, self.pad * self.x_split)


def make_grid(lower: np.ndarray, upper: np.ndarray, support: float, divisions: int = CELL_DIVISIONS,
              x_split: int = X_SPLIT) -> Grid:
    """Grid covering [lower, upper] with cells of side support / divisions (in x a further
    x_split times finer), plus one support radius of padding cells on every side."""
    size = support / divisions
    sides = (size / x_split, size, size)
    pads = (divisions * x_split, divisions, divisions)
    counts = [max(1, math.ceil((u - lo) / s)) + 2 * p for lo, u, s, p in zip(lower, upper, sides, pads)]
    return Grid(tuple(float(v) for v in lower), float(size), *counts, pad=divisions, x_split=x_split)


@njit(cache=True, inline="always")
def cell_of(x, y, z, g):
    """Cell index of a point, or -1 outside the region that holds particles."""
    fx = (x - g.ox) * g.inv_size_x
    fy = (y - g.oy) * g.inv_size
    fz = (z - g.oz) * g.inv_size
    inner = g.nx - 2 * g.pad_x, g.ny - 2 * g.pad, g.nz - 2 * g.pad
    if fx < 0.0 or fx >= inner[0] or fy < 0.0 or fy >= inner[1] or fz < 0.0 or fz >= inner[2]:
        return -1
    return (int(fx) + g.pad_x) + g.nx * ((int(fy) + g.pad) + g.ny * (int(fz) + g.pad))


@njit(cache=True, inline="always")
def _gap(k, f):
    """Distance (cell units) from coordinate f to the cell slab [k, k + 1)."""
    return max(0.0, k - f, f - (k + 1.0))


@njit(cache=True)
def neighbour_rows(x, y, z, g, rows):
    """The index ranges of cells that may hold neighbours within 2h of a point; returns their count.

    rows[k, 0] .. rows[k, 1] - 1 are the cells of row k: a row (fixed cy, cz) is skipped when it lies
    2h or more from the point, and trimmed in x to the (fine, X_SPLIT per y-z side) cells that come
    within 2h.  A point outside the grid has no rows.  Every pair loop uses this one stencil (a
    superset: pairs still test r < 2h).
    """
    return _rows_within(x, y, z, g, float(g.pad), rows)


@njit(cache=True)
def rows_within(x, y, z, reach, g, rows):
    """``neighbour_rows`` for a shorter reach [m] (at most 2h): only the rows, trimmed in x, that
    come within ``reach`` of the point.  The cells and their order are those of the 2h stencil, so
    a loop that keeps only the pairs within ``reach`` visits them in the same order."""
    return _rows_within(x, y, z, g, min(reach * g.inv_size, float(g.pad)), rows)


@njit(cache=True, inline="always")
def _rows_within(x, y, z, g, reach, rows):
    """The stencil rows within ``reach`` (in y-z cell units, at most g.pad) of a point."""
    if cell_of(x, y, z, g) < 0:
        return 0
    fx = (x - g.ox) * g.inv_size_x + g.pad_x
    fy = (y - g.oy) * g.inv_size + g.pad
    fz = (z - g.oz) * g.inv_size + g.pad
    cx, cy, cz = int(fx), int(fy), int(fz)
    reach2 = reach * reach
    to_x = g.inv_size_x / g.inv_size     # y-z cell units -> x cell units
    n = 0
    for kz in range(cz - g.pad, cz + g.pad + 1):
        gz = _gap(kz, fz)
        for ky in range(cy - g.pad, cy + g.pad + 1):
            gy = _gap(ky, fy)
            rest = reach2 - gz * gz - gy * gy
            if rest <= 0.0:
                continue
            half = math.sqrt(rest) * to_x
            lo = max(int(fx - half), cx - g.pad_x)
            hi = min(int(fx + half), cx + g.pad_x)
            base = (kz * g.ny + ky) * g.nx
            rows[n, 0] = base + lo
            rows[n, 1] = base + hi + 1
            n += 1
    return n


@njit(cache=True, inline="always")
def count_in_box(c, start, g):
    """Particles (of the set whose cell starts are `start`) in the cells within one support radius
    per axis around cell c: a cheap superset test, no square roots, to skip particles with nothing near."""
    total = 0
    for kz in range(-g.pad, g.pad + 1):
        for ky in range(-g.pad, g.pad + 1):
            base = c + (kz * g.ny + ky) * g.nx
            total += start[base + g.pad_x + 1] - start[base - g.pad_x]
    return total


@njit(cache=True, parallel=True)
def assign_cells(x, y, z, rho, n, g, rho_min, rho_max, cell):
    """Cell index of each particle; the excluded bin (nx*ny*nz) for those outside or out of range."""
    excluded = g.nx * g.ny * g.nz
    for i in prange(n):
        c = cell_of(x[i], y[i], z[i], g)
        r = rho[i]
        cell[i] = c if (c >= 0 and r >= rho_min and r <= rho_max) else excluded


@njit(cache=True)
def counting_sort(cell, n, nbins, start, order):
    """Stable counting sort: order[k] is the particle at sorted position k; start[c] the first of cell c.

    start has nbins + 1 entries, so the particles of cell c are start[c] .. start[c + 1] - 1.
    """
    for c in range(nbins + 1):
        start[c] = 0
    for i in range(n):
        start[cell[i] + 1] += 1
    for c in range(nbins):
        start[c + 1] += start[c]
    fill = start[:nbins].copy()
    for i in range(n):
        c = cell[i]
        order[fill[c]] = i
        fill[c] += 1


@njit(cache=True, parallel=True)
def gather_rows(src, order, n, dst):
    """dst[k, i] = src[k, order[i]] for every row k (reorders a structure of arrays at once)."""
    rows = src.shape[0]
    for i in prange(n):
        j = order[i]
        for k in range(rows):
            dst[k, i] = src[k, j]


class CellList:
    """Sorts one particle set (a 2-D float array of rows, plus int rows) by cell."""

    def __init__(self, grid: Grid, n: int):
        self.grid = grid
        self.cell = np.empty(n, np.int64)
        self.order = np.empty(n, np.int64)
        self.start = np.zeros(grid.ncells + 2, np.int64)

    def sort(self, data: np.ndarray, scratch: np.ndarray, n: int, rho_row: int, rho_range: tuple,
             ints: np.ndarray | None = None, int_scratch: np.ndarray | None = None) -> int:
        """Write the first n columns of data (and ints) sorted by cell into the scratch arrays.

        Returns the count not excluded.  The caller swaps data and scratch (no copy back).
        """
        g = self.grid.args()
        assign_cells(data[0], data[1], data[2], data[rho_row], n, g, rho_range[0], rho_range[1], self.cell)
        counting_sort(self.cell, n, self.grid.ncells + 1, self.start, self.order)
        gather_rows(data, self.order, n, scratch)
        if ints is not None:
            gather_rows(ints, self.order, n, int_scratch)
        return int(self.start[self.grid.ncells])
