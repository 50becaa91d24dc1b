"""Input validation and conversion of images to the gray levels CSM works on.

Every detector in the suite (CSM and the baselines) accepts the same inputs, so the
rules live here, in the one package that imports nothing else of the project.
"""

from __future__ import annotations

import numpy as np

__all__ = ["BT601_WEIGHTS", "as_gray", "as_rgb", "check_image"]

#: ITU-R BT.601 luma weights, as used by MATLAB's ``rgb2gray``.
BT601_WEIGHTS = (0.299, 0.587, 0.114)

_MAX_UINT16 = 65535.0


def check_image(image, *, name: str = "image") -> np.ndarray:
    """Validate an image array and return it as an ndarray (no copy, no conversion but
    from a non-native byte order, e.g. big-endian uint16, to the machine's).

    Accepted: a 2-D array (grayscale), or a 3-D array with 1, 3 or 4 channels last
    (grayscale, RGB, RGBA), of dtype bool, uint8, uint16 or floating point in [0, 1]
    (no NaN or inf).

    Raises
    ------
    ValueError
        If the array is empty, has the wrong number of dimensions or channels, an
        unsupported dtype, or float values that are non-finite or outside [0, 1]. The
        message names ``name`` and the value received.
    """
    arr = np.asarray(image)
    if not arr.dtype.isnative:  # ">u2" is not np.uint16 to the dtype rules below
        arr = arr.astype(arr.dtype.newbyteorder("="))
    if arr.dtype == object:
        raise ValueError(f"Invalid {name}: expected a numeric array, got dtype object.")
    if arr.ndim not in (2, 3):
        raise ValueError(
            f"Invalid {name}: expected a 2-D grayscale or (H, W, 3) RGB array. "
            f"Got: {arr.ndim}-D array of shape {arr.shape}"
        )
    if arr.ndim == 3 and arr.shape[2] not in (1, 3, 4):
        raise ValueError(
            f"Invalid {name}: a 3-D image must have 1, 3 (RGB) or 4 (RGBA) channels last. "
            f"Got: shape {arr.shape}"
        )
    if arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(f"Invalid {name}: the image is empty. Got: shape {arr.shape}")
    if not (
        arr.dtype == np.bool_
        or arr.dtype == np.uint8
        or arr.dtype == np.uint16
        or np.issubdtype(arr.dtype, np.floating)
    ):
        raise ValueError(
            f"Invalid {name} dtype. Should be bool, uint8, uint16 or float (in [0, 1]). "
            f"Got: {arr.dtype}"
        )
    if np.issubdtype(arr.dtype, np.floating):
        if not np.isfinite(arr).all():
            raise ValueError(f"Invalid {name}: it contains NaN or inf values.")
        # Float images are gray levels in [0, 1]; anything else is a different scale
        # (e.g. 0-255 stored as float) whose distances would be off by a factor, or
        # would overflow the float32 strength maps.
        low, high = float(arr.min()), float(arr.max())
        if low < 0 or high > 1:
            raise ValueError(
                f"Invalid {name}: a float image should hold values in [0, 1] (divide 0-255 "
                f"data by 255, or pass uint8). Got: values in [{low:g}, {high:g}]"
            )
    return arr


def _to_255(arr: np.ndarray) -> np.ndarray:
    """Gray levels in [0, 255] as float64 (uint8 as is, uint16 and float scaled)."""
    if arr.dtype == np.uint8:
        return arr.astype(np.float64)
    if arr.dtype == np.uint16:
        return arr.astype(np.float64) * (255.0 / _MAX_UINT16)
    if arr.dtype == np.bool_:
        return arr.astype(np.float64) * 255.0
    return arr.astype(np.float64) * 255.0


def as_gray(image, *, name: str = "image") -> np.ndarray:
    """Convert an image to a 2-D array of gray levels in [0, 255].

    Parameters
    ----------
    image : array_like
        2-D grayscale, or (H, W, 3) RGB, or (H, W, 4) RGBA (alpha is dropped), or
        (H, W, 1). ``uint8`` is used as is, ``uint16`` is scaled by 255/65535,
        floating point is assumed to lie in [0, 1] and is scaled by 255, ``bool`` maps
        to {0, 255}.
    name : str, optional
        Parameter name used in error messages.

    Returns
    -------
    gray : ndarray of uint8 or float64, shape (H, W)
        A uint8 grayscale input is returned unchanged (uint8, so that exact integer
        arithmetic can be used downstream); every other input is returned as float64.

    Notes
    -----
    RGB is converted with the ITU-R BT.601 weights (0.299, 0.587, 0.114), the weights
    of MATLAB's ``rgb2gray``, in float64 and without rounding to integers.

    Examples
    --------
    >>> import numpy as np
    >>> as_gray(np.array([[0.0, 1.0]]))
    array([[  0., 255.]])
    """
    arr = check_image(image, name=name)
    if arr.ndim == 3:
        if arr.shape[2] == 1:
            arr = arr[:, :, 0]
        else:
            rgb = _to_255(arr[:, :, :3])
            return rgb @ np.asarray(BT601_WEIGHTS, dtype=np.float64)
    if arr.dtype == np.uint8:
        return arr
    return _to_255(arr)


def as_rgb(image, *, name: str = "image") -> np.ndarray:
    """Convert an image to an (H, W, 3) float32 RGB array with values in [0, 255].

    Grayscale inputs are replicated to three channels; RGBA drops alpha. The dtype
    rules are those of :func:`as_gray`.
    """
    arr = check_image(image, name=name)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.shape[2] == 1:
        arr = np.repeat(arr, 3, axis=2)
    return _to_255(arr[:, :, :3]).astype(np.float32)
