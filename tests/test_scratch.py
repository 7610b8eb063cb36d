"""Per-thread scratch (solver/scratch.py): no two threads' blocks may share a cache line pair."""
import numba
import numpy as np
import pytest

from solver.interaction import boundary_rate_sums, row_work
from solver.mdbc import mdbc_work
from solver.scratch import BLOCK_ALIGN, per_thread


def _blocks(a: np.ndarray) -> list[tuple[int, int]]:
    """(first byte, one past the last byte) of each thread's block."""
    return [(a[t].ctypes.data, a[t].ctypes.data + a[t].nbytes) for t in range(a.shape[0])]


@pytest.mark.parametrize("shape, dtype", [((9, 2), np.int64), ((3, 4, 4), np.float64), ((0,), np.int64),
                                          ((1013,), np.float32), ((5,), np.int8)])
def test_each_threads_block_has_lines_of_its_own(shape, dtype):
    a = per_thread(shape, dtype)
    assert a.shape[0] == numba.config.NUMBA_NUM_THREADS
    assert a.shape[1] >= shape[0] and a.shape[2:] == shape[1:]
    assert a.dtype == dtype and a.flags.c_contiguous and not a.any()
    for lo, hi in _blocks(a):
        # a block starts on a 128-byte boundary and ends on one, so the next block's first
        # line pair is not this block's last
        assert lo % BLOCK_ALIGN == 0 and hi % BLOCK_ALIGN == 0


def test_blocks_do_not_overlap_and_writes_stay_in_their_block():
    a = per_thread((9, 2), np.int64)
    for t in range(a.shape[0]):
        a[t] = t + 1
    for t in range(a.shape[0]):
        assert (a[t] == t + 1).all()
    spans = sorted(_blocks(a))
    assert all(prev_hi <= lo for (_, prev_hi), (lo, _) in zip(spans, spans[1:]))


def test_the_solvers_scratch_uses_separate_blocks():
    for a in (row_work(), mdbc_work(), *boundary_rate_sums(100)):
        assert all(lo % BLOCK_ALIGN == 0 and hi % BLOCK_ALIGN == 0 for lo, hi in _blocks(a))
