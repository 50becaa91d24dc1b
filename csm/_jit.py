"""What both compiled CSM passes share: numba's settings and a few primitives.

:mod:`csm._kernel` (the transposed pass, the strengths and the dispatch) and
:mod:`csm._rowpass` (the pass over the rows without a transpose) are built from these.

numba's disk cache checks only each function's own file: machine code compiled from
the other two modules keeps what it inlined from here. After editing this file, delete
``csm/__pycache__/*.nbi`` and ``*.nbc`` (a fresh clone has none).
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import config, njit, types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["COMPILED", "JIT", "LANES", "add_saturated", "band_starts", "padded", "straddle_masks"]

#: False under ``NUMBA_DISABLE_JIT=1``: the functions below are then plain Python, in
#: which ``add_saturated`` (an LLVM intrinsic) cannot run, so callers take numpy's path.
COMPILED = not config.DISABLE_JIT

# cache=True: compiled once per machine into __pycache__ (or NUMBA_CACHE_DIR). No fastmath:
# the float32 strengths must round as numpy's. error_model="numpy": x / 0 is inf, no raise.
JIT = {"cache": True, "nogil": True, "error_model": "numpy", "boundscheck": False}

#: Every buffer row is padded to a multiple of this many elements: LLVM's vector loops
#: take 128 bytes a step (4 AVX2 registers), so loops over padded rows run no scalar
#: remainder. The frame itself is not padded: only its squares loop has a remainder.
LANES = 128


@njit(**JIT)
def padded(length):
    return -(-length // LANES) * LANES


@njit(**JIT)
def straddle_masks(others, seams, pairs, length):
    """``masks[c, j]`` is 1 where column pair (j, j + 1) may draw a line: 0 past the last
    pair (the padding up to ``length``) and, with seams off, where it straddles two
    tiles of ``others[c]``."""
    masks = np.zeros((others.shape[0], length), dtype=np.uint8)
    for c in range(others.shape[0]):
        masks[c, :pairs] = 1
        if not seams:
            n = others[c]
            for j in range(n - 1, pairs, n):
                masks[c, j] = 0
    return masks


@intrinsic
def add_saturated(typingctx, a, b):
    """``a + b`` of two integers of one type; uint16 saturates at 65535.

    LLVM's ``uadd.sat``, which the vectoriser turns into ``vpaddusw`` (16 lanes); the
    same written in Python (a wrap test, or ``min``) compiles to 32-bit lanes or worse.
    Wider sums (int32, int64: exact, ``_kernel._exact_dtype``) add plainly; narrower or
    other types are refused, as they would wrap.
    """
    if not (a == b and a in (types.uint16, types.int32, types.int64)):
        return None

    def codegen(context, builder, signature, args):
        if a == types.uint16:
            int16 = ir.IntType(16)
            fnty = ir.FunctionType(int16, [int16, int16])
            return builder.call(
                cgutils.get_or_insert_function(builder.module, fnty, "llvm.uadd.sat.i16"), args
            )
        return builder.add(*args)

    return a(a, b), codegen


@njit(**JIT)
def band_starts(bands, height):
    """First row, in a stack of every configuration's tile rows, of each configuration's
    ``ceil(height / m)`` tile rows; the last entry is the stack's height."""
    starts = np.zeros(bands.shape[0] + 1, dtype=np.int64)
    for c in range(bands.shape[0]):
        starts[c + 1] = starts[c] + (height + bands[c] - 1) // bands[c]
    return starts
