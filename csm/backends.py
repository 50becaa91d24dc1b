"""Which implementation computes a CSM call: the compiled kernel or the numpy reference.

:func:`kernel_for` applies the rule of :data:`BACKENDS` to one call and imports the
compiled kernel (:mod:`csm._kernel`, numba) on first use only.
"""

from __future__ import annotations

import functools

import numpy as np

from .image import as_gray

__all__ = ["BACKENDS", "kernel_for"]

#: Implementations of :func:`combined_edges` and :func:`combined_strength`: ``"numba"``
#: the compiled kernel (:mod:`csm._kernel`, uint8 frames), ``"numpy"`` the reference,
#: ``"auto"`` the kernel wherever it applies and numpy elsewhere. Their outputs are equal.
BACKENDS = ("auto", "numba", "numpy")


def kernel_for(image, backend, differences):
    """The compiled kernel and the gray frame if the kernel computes this call.

    Parameters
    ----------
    image : array_like
        The image of the call (already checked by the caller).
    backend : {"auto", "numba", "numpy"}
        As in :func:`csm.combined_edges`.
    differences : PairDifferences or None
        The call's precomputed differences: given, they take numpy's path.

    Returns
    -------
    (module, ndarray) or (None, None)
        :mod:`csm._kernel` and the uint8 gray frame, or ``(None, None)`` for numpy's path.

    Raises
    ------
    ValueError
        On an unknown ``backend``, or ``backend="numba"`` for a call the kernel cannot
        compute (not a uint8 gray frame, ``differences`` given, numba's compiler off).

    Notes
    -----
    The kernel takes uint8 gray frames (2-D, or one channel) without precomputed
    ``differences``; ``backend="numba"`` refuses anything else. RGB frames become float
    gray levels (:func:`csm.image.as_gray`), so they take numpy's path.
    """
    if backend not in BACKENDS:
        raise ValueError(f"Invalid backend. Should be one of {BACKENDS}. Got: {backend!r}")
    if backend == "numpy":
        return None, None
    arr = np.asarray(image)
    fits = (
        differences is None
        and arr.dtype == np.uint8
        and (arr.ndim == 2 or (arr.ndim == 3 and arr.shape[2] == 1))
    )
    if backend == "numba" and not fits:
        raise ValueError(
            "Invalid backend 'numba': it computes uint8 gray frames without precomputed "
            f"differences. Got: dtype {arr.dtype}, shape {arr.shape}, "
            f"differences={'given' if differences is not None else None}"
        )
    if not fits:
        return None, None
    kernel = _load_kernel()
    if not kernel.COMPILED:  # NUMBA_DISABLE_JIT=1: numba's debugging switch
        if backend == "numba":
            raise ValueError(
                "Invalid backend 'numba': numba's compiler is off (NUMBA_DISABLE_JIT=1). "
                "Got: backend='numba'"
            )
        return None, None
    return kernel, as_gray(arr)


@functools.cache
def _load_kernel():
    """:mod:`csm._kernel`, imported on first use (numba takes a while to import)."""
    from . import _kernel

    return _kernel
