"""The SIMD width the compiled loops are built for: 512-bit vectors where the CPU has AVX-512.

LLVM's x86 back end compiles for 256-bit vectors even on CPUs with AVX-512 (its tuning flag
``prefer-256-bit``, set for Intel server parts since Skylake-SP, whose clock dropped in 512-bit
code; LLVM leaves it clear for AMD Zen 4, so a 256-bit build sets it explicitly).  The pair
loops (interaction.py) are float32 and branch-free, and run 1.3 x faster with
512-bit vectors on this project's 2-core Xeon (Emerald Rapids; docs/performance.md).  So, on
import of the package, Numba is asked to compile for the host CPU with that flag cleared, and
the candidate ranges are padded to 16 float32 lanes instead of 8 (single.padded_end).

Nothing changes but speed and round-off: the sums over one stencil row are split over 16
lanes instead of 8.  The result stays independent of the thread count.

Environment:
- ``DAMBREAK_VECTOR_BITS``: ``auto`` (default: 512 on a CPU with AVX-512F/VL/BW/DQ, else 256),
  ``256`` or ``512``.  ``512`` on a CPU without AVX-512 falls back to 256.
- A user who sets Numba's own target (``NUMBA_CPU_NAME`` or ``NUMBA_CPU_FEATURES``) keeps it;
  the loops are then padded for 256-bit vectors.

Numba reads its target when it compiles the first function of the process, so this must run
before any ``njit`` function is called: solver/__init__.py imports this module first.
"""
from __future__ import annotations

import os
from collections.abc import Mapping

import llvmlite.binding as llvm
import numba

ENV_KEY = "DAMBREAK_VECTOR_BITS"
ALLOWED = ("auto", "256", "512")
# the AVX-512 subsets the float32 loops use (masked loads, compares and selects on 16 lanes)
AVX512_FEATURES = ("avx512f", "avx512vl", "avx512bw", "avx512dq")


def host_has_avx512() -> bool:
    """Whether this CPU has the AVX-512 subsets in AVX512_FEATURES (False where LLVM cannot tell)."""
    try:
        features = llvm.get_host_cpu_features()
    except RuntimeError:          # LLVM cannot read the features on every platform
        return False
    return all(features.get(name, False) for name in AVX512_FEATURES)


def own_numba_target(env: Mapping[str, str]) -> bool:
    """Whether the user set Numba's compile target (NUMBA_CPU_NAME or NUMBA_CPU_FEATURES)."""
    return bool(env.get("NUMBA_CPU_NAME") or env.get("NUMBA_CPU_FEATURES"))


def choose_bits(env: Mapping[str, str], has_avx512: bool) -> int:
    """The vector width in bits (256 or 512) for the environment ``env`` and the host's AVX-512."""
    value = env.get(ENV_KEY, "auto").strip().lower() or "auto"
    if value not in ALLOWED:
        raise ValueError(f"{ENV_KEY}={env.get(ENV_KEY)!r} is not allowed: use one of {', '.join(ALLOWED)}")
    if own_numba_target(env):
        return 256                # the user's own Numba target: leave it as it is
    return 512 if value in ("auto", "512") and has_avx512 else 256


def configure(env: Mapping[str, str] = os.environ) -> int:
    """Set Numba's compile target for the chosen width; returns the width in bits."""
    has_avx512 = host_has_avx512()
    bits = choose_bits(env, has_avx512)
    if has_avx512 and not own_numba_target(env):
        # set the flag either way: LLVM's tuning for some AVX-512 CPUs (AMD Zen 4) leaves it
        # clear, so that code built for "256" would use 512-bit vectors without it
        numba.config.CPU_NAME = llvm.get_host_cpu_name()
        flag = "-prefer-256-bit" if bits == 512 else "+prefer-256-bit"
        numba.config.CPU_FEATURES = llvm.get_host_cpu_features().flatten() + "," + flag
    return bits


VECTOR_BITS = configure()
# float32 values per vector: the padding of every candidate range (single.padded_end)
FLOAT32_LANES = VECTOR_BITS // 32
