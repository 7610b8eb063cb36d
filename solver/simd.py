"""Numeric primitives that keep Numba's inner pair loops vectorisable (SIMD).

LLVM vectorises a loop over neighbours only if every reduction in it is one it recognises.  Numba's
``max`` on floats compiles to a NaN-aware compare-and-select chain that it does not recognise, so
one ``max`` in a pair loop (the time-step term) kept the whole loop scalar.  ``fmax`` emits LLVM's
``llvm.maxnum.f64`` instead, which the vectoriser reduces across lanes.  (The loops also compile
with ``error_model="numpy"``: Python's ZeroDivisionError check on every division is a branch that
blocks vectorisation too.)
"""
from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


@intrinsic
def fmax(typingctx, a, b):
    """max(a, b) of two float64 as llvm.maxnum (IEEE maxNum: a NaN operand yields the other)."""
    sig = types.float64(types.float64, types.float64)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.DoubleType(), [ir.DoubleType(), ir.DoubleType()])
        fn = cgutils.get_or_insert_function(builder.module, fnty, "llvm.maxnum.f64")
        return builder.call(fn, args)

    return sig, codegen
