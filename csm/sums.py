"""Tile sums of squared pixel differences: the numpy reference's arithmetic.

The squared differences of adjacent rows or columns (exact uint16 for uint8 images),
their sums over consecutive segments of a tile side (exact float32, saturated uint16,
or float64), exact int64 prefix sums, and :func:`squared_cutoff`, the integer cutoff
on a tile sum ``S`` that decides ``float32(sqrt(S)) > threshold`` without a square
root. :class:`csm.PairDifferences` is built from these; the compiled kernel
(:mod:`csm._kernel`) takes :func:`squared_cutoff` to decide as they do, bit for bit.
"""

from __future__ import annotations

import functools
import math

import numpy as np

__all__ = [
    "EXACT_FLOAT32_TILE",
    "UINT16_MAX",
    "prefix_sum_table",
    "saturated_segment_sums",
    "segment_lengths",
    "segment_sums",
    "squared_cutoff",
    "squared_differences",
    "squares",
    "transpose",
]


def segment_lengths(length: int, size: int) -> np.ndarray:
    """Lengths of consecutive segments of ``size`` covering ``length`` (last partial)."""
    starts = np.arange(0, length, size)
    return np.minimum(starts + size, length) - starts


def segment_sums(sq: np.ndarray, size: int) -> np.ndarray:
    """Sums of ``sq`` over consecutive segments of ``size`` rows (axis 0).

    Summing over the middle axis of a (segments, size, columns) view runs as a
    contiguous vectorised add in numpy; the last segment may be partial. uint16
    squares are summed in float32 (exact below 2**24, see ``EXACT_FLOAT32_TILE``).
    """
    dtype = np.float32 if sq.dtype == np.uint16 else None
    length = sq.shape[0]
    full = (length // size) * size
    parts = []
    if full:
        parts.append(sq[:full].reshape(length // size, size, -1).sum(axis=1, dtype=dtype))
    if full < length:
        parts.append(sq[full:].sum(axis=0, keepdims=True, dtype=dtype))
    return parts[0] if len(parts) == 1 else np.concatenate(parts)


#: Saturating uint16 sums decide ``sum > cutoff`` exactly for every cutoff below this.
UINT16_MAX = 65535


def saturated_segment_sums(sq: np.ndarray, size: int) -> np.ndarray:
    """uint16 sums of uint16 ``sq`` over segments of ``size`` rows, saturated at 65535.

    All terms are >= 0, so a saturated sum is ``min(sum, 65535)``, and comparing it with
    an integer cutoff below 65535 gives the decision of the exact sum. 16-bit data is half
    the memory traffic of float32, which is what CSM's cost is made of. Even sizes halve
    the rows (sums of pairs) and recurse; an odd size adds its rows in a chain.
    """
    import cv2  # cv2.add saturates uint16 (numpy wraps)

    if size == 1:
        return sq
    if size % 2 == 0:
        return saturated_segment_sums(_saturated_pair_sums(sq), size // 2)
    length = sq.shape[0]
    count = length // size
    full = count * size
    out = np.empty((-(-length // size), sq.shape[1]), dtype=np.uint16)
    if count:
        head = out[:count]
        cv2.add(sq[0:full:size], sq[1:full:size], dst=head)
        for offset in range(2, size):
            cv2.add(head, sq[offset:full:size], dst=head)
    if full < length:
        out[count] = np.minimum(sq[full:].sum(axis=0, dtype=np.uint32), UINT16_MAX)
    return out


def _saturated_pair_sums(sq: np.ndarray) -> np.ndarray:
    """Saturated uint16 sums of rows (0, 1), (2, 3), ...; an odd last row stands alone."""
    import cv2

    half = sq.shape[0] // 2
    if half == 0:
        return sq
    sums = cv2.add(sq[0 : 2 * half : 2], sq[1 : 2 * half : 2])
    return np.concatenate((sums, sq[-1:])) if sq.shape[0] % 2 else sums


def squares(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact ``(a - b) ** 2`` of two uint8 arrays as uint16 (at most 255**2 = 65025).

    The int16 product wraps modulo 2**16 for |a - b| > 181, and the wrapped bits read as
    uint16 are the true square: two passes in C, both 16-bit.
    """
    import cv2

    d = cv2.subtract(a, b, dtype=cv2.CV_16S)
    np.multiply(d, d, out=d)
    return d.view(np.uint16)


def squared_differences(gray: np.ndarray, axis: int, exact_uint8: bool) -> np.ndarray:
    """Squared differences of adjacent rows (``axis=0``, stored transposed: (W, H - 1))
    or columns (``axis=1``: (H, W - 1)); exact uint16 for uint8 images, else float64."""
    if exact_uint8:
        source = transpose(gray) if axis == 0 else gray
        return squares(source[:, 1:], source[:, :-1])
    work = gray.astype(np.float64)
    if axis == 0:
        return np.ascontiguousarray(np.square(np.diff(work, axis=0)).T)
    return np.square(np.diff(work, axis=1))


def transpose(array: np.ndarray) -> np.ndarray:
    """A contiguous transpose (OpenCV's is several times faster than numpy's copy)."""
    import cv2

    if array.shape[0] == 0 or array.shape[1] == 0:
        return np.ascontiguousarray(array.T)
    return cv2.transpose(array)


#: Tiles of at most this many pixels sum uint8 squared differences exactly in float32:
#: 258 * 255**2 < 2**24, below which float32 holds every integer.
EXACT_FLOAT32_TILE = 258


@functools.lru_cache(maxsize=1024)  # the same thresholds come back frame after frame
def squared_cutoff(threshold: np.float32) -> int:
    """The largest integer s whose float32 square root is <= ``threshold``.

    For integer tile sums S, ``float32(sqrt(S)) > threshold`` is exactly
    ``S > cutoff``: the float32 square root is correctly rounded and monotone, so
    comparing the sums themselves skips the square roots without changing a decision.
    """
    t = float(threshold)
    # Beyond any sum of squares of 8-bit steps (255**2 x 2**31 < 2**47). Above 2**53 the
    # float64 candidates below would skip integers: a threshold of 1.6e8 (t * t = 2.4e16)
    # found none and returned -1, a line everywhere.
    if t * t > 2.0**52:
        return 2**63
    # Square roots below the midpoint to the next float32 round down to <= threshold.
    # The float64 square root of an integer below 2**53, rounded to float32, is the
    # correctly rounded float32 one (53 >= 2 * 24 + 2 bits: no double-rounding error).
    upper = (t + float(np.nextafter(threshold, np.float32(np.inf)))) / 2
    guess = math.floor(upper * upper)
    ok = [s for s in range(max(0, guess - 2), guess + 3) if np.float32(math.sqrt(s)) <= threshold]
    return max(ok) if ok else -1


def prefix_sum_table(sq: np.ndarray) -> np.ndarray:
    """Exact int64 prefix sums along axis 0 with a leading zero row."""
    cs = np.zeros((sq.shape[0] + 1, sq.shape[1]), dtype=np.int64)
    np.cumsum(sq, axis=0, dtype=np.int64, out=cs[1:])
    return cs
