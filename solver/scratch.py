"""Per-thread scratch arrays whose parts never share a cache line.

The hot loops give each thread a block of a scratch array (``work[numba.get_thread_id()]``): the
stencil rows of the particle it is on, the 4x4 system of an mDBC ghost node, its share of the
boundary density rates.  A thread rewrites its block for every particle, so two threads whose
blocks touch one cache line invalidate each other's copy of it at every write ("false sharing").

That is what happened: the stencil rows were 9 x 2 int64 = 144 bytes per thread, so the two
threads' blocks shared a line unless NumPy's allocation (16-byte aligned, at an offset that differs
from process to process) happened to put the seam on a line boundary.  The same case on 2 threads
then ran at one of two speeds, fixed for the life of the process: ``spheric2_117k_impact``, 60
steps, took 1.80-1.90 s in some processes and 2.17-2.24 s in others (1.62-1.84 s with these
blocks; one thread 3.12-3.26 s in every process; docs/performance.md item 21).

Each block here starts on a ``BLOCK_ALIGN``-byte boundary and is padded to a whole number of
them: 128 bytes, two 64-byte lines, because the L2 prefetchers of current x86 cores fetch lines
in aligned pairs (the reason C++'s ``hardware_destructive_interference_size`` is 128 on x86-64).
"""
from __future__ import annotations

import math

import numba
import numpy as np

BLOCK_ALIGN = 128   # [bytes]


def per_thread(shape: tuple[int, ...], dtype=np.float64) -> np.ndarray:
    """A zeroed array of shape (threads, n0', *shape[1:]), n0' >= shape[0] the smallest count that
    makes each thread's block a multiple of BLOCK_ALIGN bytes, every block starting on such a
    boundary.  (The loops index only their first shape[0] entries; the rest is padding.)"""
    dtype = np.dtype(dtype)
    threads = numba.config.NUMBA_NUM_THREADS
    inner = math.prod(shape[1:])
    per_entry = inner * dtype.itemsize
    # the smallest n0' >= shape[0] with n0' * per_entry a multiple of BLOCK_ALIGN
    step = BLOCK_ALIGN // math.gcd(per_entry, BLOCK_ALIGN)
    n0 = -(-max(shape[0], 1) // step) * step
    block = n0 * inner
    spare = BLOCK_ALIGN // dtype.itemsize
    raw = np.zeros(threads * block + spare, dtype)
    start = (-raw.ctypes.data % BLOCK_ALIGN) // dtype.itemsize
    return raw[start:start + threads * block].reshape((threads, n0) + tuple(shape[1:]))
