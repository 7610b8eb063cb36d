"""The SIMD width choice (solver/vector_width.py): the environment rule, and that Numba really
compiles 512-bit code when the package chose 512 bits (and 256-bit code when told 256)."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from solver import single, vector_width
from solver.vector_width import ENV_KEY, choose_bits

# compiled in a fresh process, after ``import solver``: prints the count of 512-bit registers in
# the assembly of a float32 loop the vectoriser widens as far as the target allows
PROBE = """
import numpy as np
import solver
from numba import njit

@njit(fastmath=True, error_model="numpy")
def norm_sum(x, y):
    s = np.float32(0.0)
    for i in range(x.shape[0]):
        s += np.float32(1.0) / (np.sqrt(x[i] * x[i] + y[i] * y[i]) + np.float32(1.0))
    return s

x = np.ones(64, np.float32)
norm_sum(x, x)
print(solver.vector_width.VECTOR_BITS, norm_sum.inspect_asm(norm_sum.signatures[0]).count("zmm"))
"""


@pytest.mark.parametrize("env, avx512, bits", [
    ({}, True, 512),
    ({}, False, 256),
    ({ENV_KEY: "auto"}, True, 512),
    ({ENV_KEY: "256"}, True, 256),
    ({ENV_KEY: "512"}, True, 512),
    ({ENV_KEY: "512"}, False, 256),                  # no AVX-512: nothing wider than the CPU has
    ({"NUMBA_CPU_NAME": "generic"}, True, 256),       # the user's own Numba target is kept
    ({"NUMBA_CPU_FEATURES": "+avx2"}, True, 256),
])
def test_the_width_follows_the_environment_and_the_cpu(env, avx512, bits):
    assert choose_bits(env, avx512) == bits


def test_a_bad_width_names_the_key_the_value_and_the_choices():
    with pytest.raises(ValueError) as err:
        choose_bits({ENV_KEY: "1024"}, True)
    message = str(err.value)
    assert ENV_KEY in message and "'1024'" in message and "auto, 256, 512" in message


def test_the_padding_matches_the_width():
    assert single.LANES * 32 == vector_width.VECTOR_BITS
    assert single.padded_end(3, 4) == 3 + single.LANES


def _zmm_count(bits: str) -> tuple[int, int]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CPU")}
    env[ENV_KEY] = bits
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True)
    chosen, zmm = out.stdout.split()
    return int(chosen), int(zmm)


@pytest.mark.skipif(not vector_width.host_has_avx512(), reason="this CPU has no AVX-512")
def test_numba_compiles_512_bit_code_only_when_chosen():
    chosen, zmm = _zmm_count("auto")
    assert chosen == 512 and zmm > 0
    assert _zmm_count("256") == (256, 0)
