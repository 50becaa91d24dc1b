"""The compiled CSM kernel (numba): ``combined_edges`` and ``combined_strength`` of uint8 frames.

Two passes, both walking the rows of a frame once for every configuration at a time,
in contiguous loops over exact integers (a difference of two uint8 is at most 255, its
square at most 65025) that LLVM vectorises (AVX2: 16 uint16 lanes), with no Python in
the loops (:class:`RowPlan` says which takes what):

- :func:`csm._rowpass.row_pass` draws most contour maps without a transpose: the
  vertical lines of the configurations (:func:`csm._rowpass.vertical_lines`), and
  their horizontal lines when every tile width is a power of two (any, up to the
  frame's: levels of pairwise sums) or another width up to 15, two at most (sliding
  windows).
- Otherwise every horizontal line is a vertical line of the transposed frame
  (OpenCV's ``cv2.transpose``; a numba transpose is ten times slower), drawn by
  :func:`csm._rowpass.vertical_lines` there into a transposed map that is transposed
  back, and the frame's own vertical lines are ORed over it: one row loop per band
  height (two heights share one), whatever the tile width.

Both take sums in uint16 when a direction's cutoffs are below 65535: raw thresholds
below 256, the usual case, or rms ones below ``255 / sqrt(tile length)``. The other
directions of configurations go through ``_edge_lines`` (int32 or int64 sums): a row's
squared differences of adjacent columns go into one accumulator row per
configuration, and when a configuration's band of ``m`` rows ends its tile sums are
compared with an integer cutoff into one row of decisions; a last pass writes every
output row, the OR of its bands' decisions. Strengths (``_strength_lines``) always
take this pass, the horizontal ones through the transposed frame.

Decisions are the reference's (:mod:`csm.submatrix`) bit for bit: a tile sum ``S`` draws
a line when ``S > cutoff``, the cutoff being the largest integer whose distance does not
exceed the float32 threshold, found once per threshold (and tile length, in rms mode).
The distance is a monotone function of ``S``, so the cutoff decides exactly as the
reference's float32 comparison. When every cutoff of a pass is below 65535 the sums are
kept in uint16 saturated at 65535 (which decides ``S > cutoff`` exactly), twice the
lanes of int32; otherwise in int32, or int64 for tiles of more than 33025 rows.
Strengths are computed from exact int32/int64 sums with numpy's float rounding.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ._jit import COMPILED, JIT, add_saturated, band_starts, padded, straddle_masks
from ._rowpass import row_pass, vertical_lines

__all__ = ["COMPILED", "combined_edges", "combined_strength"]

_UINT16_MAX = 65535
_INT32_MAX = 2**31 - 1
_MAX_SQUARE = 255**2
_FLOAT32_MAX = float(np.finfo(np.float32).max)
#: Tile widths up to this that are not powers of two are summed along the rows
#: (:func:`csm._rowpass._other_widths`, about 2 log2(n) row loops each, per
#: configuration), at most :data:`_OTHER_MOST` of them; past either the transposed
#: frame was faster when these were chosen. Since its band heights share loops, which
#: is faster depends on them: at 640x480, 2 x 6 + 6 x 2 takes 75 us here against 88
#: through the transposed frame, 2 x 3 + 3 x 2 56 against 82, but ``n x 16 + 16 x n``
#: 93 against 83 for 5 columns, 104 against 85 for 7, 120 against 79 for 11.
_OTHER_WIDEST = 15
_OTHER_MOST = 2


@njit(**JIT)
def _squares_of(row, squares):
    """``squares[j] = (row[j + 1] - row[j]) ** 2``, exact; the padding of ``squares``
    (past the last pair) stays 0."""
    for j in range(row.shape[0] - 1):
        d = np.int32(row[j + 1]) - np.int32(row[j])
        squares[j] = d * d


@njit(**JIT)
def _add(acc_row, squares):
    """Add a row's squares to one accumulator row (uint16 saturates: ``add_saturated``)."""
    for j in range(acc_row.shape[0]):
        acc_row[j] = add_saturated(acc_row[j], squares[j])


@njit(**JIT)
def _band_ends(i, m, height):
    """Whether row ``i`` ends a band of ``m`` rows, and whether that band is partial."""
    full = (i + 1) % m == 0
    return full or i == height - 1, not full


@njit(**JIT)
def _edge_lines(frame, bands, others, cutoffs, seams, acc, out, merge):
    """Draw the vertical lines of every configuration into ``out`` (uint8, frame's shape):
    1 on a line, 0 elsewhere, ORed into what ``out`` holds if ``merge``.

    ``bands[c]`` rows by ``others[c]`` columns per tile; ``cutoffs[c, 0]`` for full bands,
    ``cutoffs[c, 1]`` for the partial last band, in the dtype of ``acc`` (configs,
    padded W), the tile sums. The last row of a band adds, decides and clears in one
    pass, keeping the band's decisions as one row of ``hits``; a last pass writes each
    output row once, the OR of the rows of its bands, two configurations a pass.
    """
    height, width = frame.shape
    padded = acc.shape[1]
    count = bands.shape[0]
    masks = straddle_masks(others, seams, width - 1, padded)
    squares = np.zeros(padded, dtype=acc.dtype)
    starts = band_starts(bands, height)
    hits = np.empty((starts[count], padded), dtype=np.uint8)
    acc[:] = 0
    for i in range(height):
        _squares_of(frame[i], squares)
        for c in range(count):
            ends, partial = _band_ends(i, bands[c], height)
            a = acc[c]
            if not ends:
                _add(a, squares)
                continue
            cutoff = cutoffs[c, 1] if partial else cutoffs[c, 0]
            mask = masks[c]
            h = hits[starts[c] + i // bands[c]]
            for j in range(padded):
                h[j] = (add_saturated(a[j], squares[j]) > cutoff) & mask[j]
                a[j] = 0
    for r in range(height):
        line = out[r]  # the padding of hits is 0 past the last pair: the last column
        for c in range(0, count, 2):
            first = hits[starts[c] + r // bands[c]]
            d = min(c + 1, count - 1)  # an odd count ORs its last configuration twice
            second = hits[starts[d] + r // bands[d]]
            if c == 0 and not merge:
                for j in range(width):
                    line[j] = first[j] | second[j]
            else:
                for j in range(width):
                    line[j] |= first[j] | second[j]


@njit(**JIT)
def _strength_lines(frame, bands, others, thresholds, rms, seams, acc):
    """The vertical lines' largest ``distance / threshold`` over configurations, a
    float32 map (H, padded W), computed as :func:`csm.combined_strength` does."""
    height, width = frame.shape
    padded = acc.shape[1]
    masks = straddle_masks(others, seams, width - 1, padded)
    squares = np.zeros(padded, dtype=acc.dtype)
    ratios = np.empty(padded, dtype=np.float32)
    out = np.zeros((height, padded), dtype=np.float32)
    acc[:] = 0
    for i in range(height):
        _squares_of(frame[i], squares)
        for c in range(bands.shape[0]):
            _add(acc[c], squares)
            ends, _ = _band_ends(i, bands[c], height)
            if not ends:
                continue
            start = i - i % bands[c]
            # rms: the distance over sqrt(L), L the band's rows, in float64 as numpy does
            scale = math.sqrt(i - start + 1) if rms else 1.0
            threshold = np.float64(thresholds[c])
            a = acc[c]
            mask = masks[c]
            for j in range(padded):
                distance = np.float64(np.float32(math.sqrt(a[j]) / scale))
                # float32(x / t) of float32 x and t is float32 division (double rounding
                # of one division is exact); 0 / 0 is masked; x / 0 saturates.
                ratio = min(np.float32(distance / threshold), _FLOAT32_MAX)
                ratios[j] = ratio if a[j] > 0 and mask[j] else np.float32(0)
            for r in range(start, i + 1):
                line = out[r]
                for j in range(padded):
                    line[j] = max(line[j], ratios[j])
            a[:] = 0
    return out


@functools.lru_cache(maxsize=1024)
def _rms_cutoff(threshold: np.float32, length: int) -> int:
    """The largest integer sum S of ``length`` squares whose rms distance,
    ``float32(sqrt(S) / sqrt(length))`` in float64 as the reference computes it, is
    <= ``threshold`` (``length * 65025`` when none exceeds it)."""

    def distance(s: int) -> np.float32:
        return np.float32(math.sqrt(s) / math.sqrt(length))

    low, high = 0, length * _MAX_SQUARE
    if distance(high) <= threshold:
        return high
    while high - low > 1:  # distance(low) <= threshold < distance(high)
        mid = (low + high) // 2
        low, high = (mid, high) if distance(mid) <= threshold else (low, mid)
    return low


def _exact_dtype(longest_band: int):
    """An accumulator that holds every tile sum of ``longest_band`` squares exactly."""
    return np.int32 if longest_band * _MAX_SQUARE <= _INT32_MAX else np.int64


def _cutoff(threshold, band: int, length: int, mode: str, squared_cutoff) -> int:
    """The integer cutoff of a tile sum of ``band`` squares (``length`` rows or
    columns in all, so the last tile may be partial: its own cutoff in rms mode)."""
    if mode == "raw":
        return min(squared_cutoff(threshold), 2**62)
    return _rms_cutoff(threshold, int(min(band, length)))


def _pass_cutoffs(configs, axis, length, mode, squared_cutoff, float32_threshold):
    """(configs, 2) Python ints: each configuration's cutoffs along ``axis`` (0: bands of
    m rows, vertical lines; 1: bands of n columns, horizontal lines), full band then
    the partial last band of ``length``."""
    cutoffs = []
    for cfg in configs:
        threshold = float32_threshold(cfg.threshold)
        band = (cfg.m, cfg.n)[axis]
        cutoffs.append(
            [
                _cutoff(threshold, b, length, mode, squared_cutoff)
                for b in (band, length % band or band)
            ]
        )
    return cutoffs


@functools.lru_cache(maxsize=256)  # the same configurations come back frame after frame
def _plan(configs: tuple, axis: int, length: int, mode: str, squared_cutoff, float32_threshold):
    """The arrays of one transposed pass: bands (tile size along the pass), others
    (across it), the cutoffs of full and partial bands (configs, 2) and the accumulator
    dtype.

    ``axis`` 0 is the pass of vertical lines (bands of m rows of the frame), 1 that of
    horizontal lines (bands of n rows of the transposed frame); ``length`` is the number
    of rows of the pass. uint16 sums saturated at 65535 decide ``S > cutoff`` exactly
    when every cutoff is below 65535.
    """
    bands = np.array([(c.m, c.n)[axis] for c in configs], dtype=np.int64)
    others = np.array([(c.n, c.m)[axis] for c in configs], dtype=np.int64)
    cutoffs = np.array(
        _pass_cutoffs(configs, axis, length, mode, squared_cutoff, float32_threshold),
        dtype=np.int64,
    )
    longest = int(min(bands.max(), length))
    dtype = np.uint16 if cutoffs.max() < _UINT16_MAX else _exact_dtype(longest)
    # A cutoff past every sum decides as the dtype's maximum: same types compared.
    cutoffs = np.minimum(cutoffs, np.iinfo(dtype).max).astype(dtype)
    for array in (bands, others, cutoffs):
        array.setflags(write=False)
    return bands, others, cutoffs, dtype


def _transpose(array: np.ndarray) -> np.ndarray:
    """A contiguous transpose (OpenCV's, several times faster than numpy's copy)."""
    import cv2

    if min(array.shape) < 2:  # OpenCV drops the shape of a 1-row array
        return np.ascontiguousarray(array.T)
    return cv2.transpose(array)


def _draw_edges(frame, configs, axis, out, merge, mode, seams, squared_cutoff, float32_threshold):
    """Draw (``merge``: OR) the vertical lines of ``frame`` (axis 1: the transposed
    frame, whose vertical lines are the horizontal ones) into ``out`` with
    :func:`_edge_lines`, whose sums may be wider than 16 bits."""
    height, width = frame.shape
    bands, others, cutoffs, dtype = _plan(
        configs, axis, height, mode, squared_cutoff, float32_threshold
    )
    acc = np.empty((len(configs), padded(width)), dtype=dtype)
    _edge_lines(frame, bands, others, cutoffs, seams, acc, out, merge)


class RowPlan(NamedTuple):
    """How :func:`combined_edges` draws each configuration's lines.

    ``vertical`` holds the arrays of :func:`csm._rowpass.vertical_lines` for the
    vertical lines of the configurations whose band sums fit in 16 bits (the others,
    ``wide_vertical``, take :func:`_edge_lines`). ``powers`` and ``others`` are those of
    :func:`csm._rowpass.row_pass` for horizontal lines: tile widths that are powers of
    two, and other widths up to :data:`_OTHER_WIDEST`. If ``transposed``, every
    horizontal line is drawn instead as a vertical line of the transposed frame
    (``powers`` and ``others`` are then empty).
    """

    vertical: tuple
    powers: tuple
    others: tuple
    wide_vertical: tuple
    transposed: bool


def _frozen(*arrays) -> tuple:
    for array in arrays:
        array.setflags(write=False)
    return arrays


@functools.lru_cache(maxsize=256)
def _column_plan(
    configs: tuple, axis: int, length: int, mode: str, squared_cutoff, float32_threshold
) -> tuple:
    """``(arrays, wide)``: the arrays of :func:`csm._rowpass.vertical_lines` for the
    configurations whose sums along ``axis`` fit in 16 bits (cutoffs below 65535), and
    the tuple of the others.

    ``axis`` 0: vertical lines, bands of m of the frame's ``length`` rows; 1: horizontal
    lines, bands of n rows of the transposed frame. Bands are grouped by height,
    ascending; a group's band sums are built from those of the largest smaller height
    dividing it, when there is one.
    """
    fast, wide, cuts_fast = [], [], []
    cutoffs = _pass_cutoffs(configs, axis, length, mode, squared_cutoff, float32_threshold)
    for cfg, cuts in zip(configs, cutoffs, strict=True):
        if max(cuts) < _UINT16_MAX:
            fast.append((cfg.m, cfg.n) if axis == 0 else (cfg.n, cfg.m))  # band, across
            cuts_fast.append(cuts)
        else:
            wide.append(cfg)
    heights = sorted({band for band, _ in fast})
    sources = [
        max((k for k, h in enumerate(heights[:g]) if m % h == 0), default=-1)
        for g, m in enumerate(heights)
    ]
    arrays = _frozen(
        np.array(heights, dtype=np.int64),
        np.array(sources, dtype=np.int64),
        np.array([heights.index(band) for band, _ in fast], dtype=np.int64),
        np.array(cuts_fast, dtype=np.uint16).reshape(len(fast), 2),
        np.array([across for _, across in fast], dtype=np.int64),
    )
    return arrays, tuple(wide)


@functools.lru_cache(maxsize=256)
def _row_plan(
    configs: tuple, height: int, width: int, mode: str, squared_cutoff, float32_threshold
) -> RowPlan:
    """Route each configuration's lines (:class:`RowPlan`), with the row pass's arrays.

    A cutoff of 65535 or more (raw thresholds of 256 and up) needs sums wider than 16
    bits. Horizontal lines go through the transposed frame when one configuration's
    cannot take the row pass: wide sums, tiles wider than the frame, widths above
    :data:`_OTHER_WIDEST` that are not powers of two, or more than :data:`_OTHER_MOST`
    such widths. The transposed frame's vertical lines are then cheaper for every
    other width too: a band height there costs one row loop (none more if a smaller
    height divides it), the row pass's tile sums one row loop and more.
    """
    rules = (mode, squared_cutoff, float32_threshold)
    vertical, wide_vertical = _column_plan(configs, 0, height, *rules)
    powers, others, pcuts, ocuts = [], [], [], []
    transposed = False
    for cfg, cuts in zip(configs, _pass_cutoffs(configs, 1, width, *rules), strict=True):
        if max(cuts) >= _UINT16_MAX or cfg.n > width:
            transposed = True
        elif cfg.n & (cfg.n - 1) == 0:
            powers.append(cfg)
            pcuts.append(cuts)
        elif cfg.n <= _OTHER_WIDEST:
            others.append(cfg)
            ocuts.append(cuts)
        else:
            transposed = True
    if transposed or len(others) > _OTHER_MOST:
        transposed, powers, others, pcuts, ocuts = True, [], [], [], []
    return RowPlan(
        vertical,
        _frozen(
            np.array([c.n.bit_length() - 1 for c in powers], dtype=np.int64),
            np.array([c.m for c in powers], dtype=np.int64),
            np.array(pcuts, dtype=np.uint16).reshape(len(powers), 2),
        ),
        _frozen(
            np.array([c.n for c in others], dtype=np.int64),
            np.array([c.m for c in others], dtype=np.int64),
            np.array(ocuts, dtype=np.uint16).reshape(len(others), 2),
        ),
        wide_vertical,
        transposed,
    )


def combined_edges(gray, configs, *, threshold_mode, seams, squared_cutoff, float32_threshold):
    """CSM's contour map of a 2-D uint8 frame, as :meth:`csm.PairDifferences.edges`.

    ``configs`` is a tuple of :class:`csm.Config`; ``squared_cutoff`` and
    ``float32_threshold`` are the reference's own, passed in so that both paths decide
    with one rule. The row pass (:func:`csm._rowpass.row_pass`) draws what it can
    (:class:`RowPlan`); the transposed frame the rest, ORed together.
    """
    gray = np.ascontiguousarray(gray)  # the row pass reads pairs of pixels as one word
    rules = (threshold_mode, seams, squared_cutoff, float32_threshold)
    plan = _row_plan(configs, *gray.shape, threshold_mode, squared_cutoff, float32_threshold)
    if plan.transposed:
        # The horizontal lines are the vertical lines of the transpose, drawn there and
        # transposed back; the frame's own vertical lines are ORed over them.
        horizontal = np.empty(gray.shape[::-1], dtype=np.uint8)
        _lines(_transpose(gray), configs, 1, horizontal, False, *rules)
        out = _transpose(horizontal)
        _lines(gray, configs, 0, out, True, *rules)
        return out.view(bool)
    out = np.empty(gray.shape, dtype=np.uint8)
    row_pass(gray, *plan.vertical, *plan.powers, *plan.others, seams, out)
    if plan.wide_vertical:
        _draw_edges(gray, plan.wide_vertical, 0, out, True, *rules)
    return out.view(bool)


def _lines(frame, configs, axis, out, merge, mode, seams, squared_cutoff, float32_threshold):
    """Write (``merge``: OR) the vertical lines of ``frame`` into ``out``, those of the
    configurations' ``axis`` (1: ``frame`` is the transposed frame): 16-bit sums by
    :func:`csm._rowpass.vertical_lines`, wider ones by :func:`_edge_lines`."""
    height, width = frame.shape
    if width == 1:  # no pair of columns, no line
        if not merge:
            out[:] = 0
        return
    arrays, wide = _column_plan(configs, axis, height, mode, squared_cutoff, float32_threshold)
    if arrays[2].size:
        vertical_lines(frame, out, *arrays, seams, merge)
    if wide:
        rules = (mode, seams, squared_cutoff, float32_threshold)
        _draw_edges(frame, wide, axis, out, merge or arrays[2].size > 0, *rules)


def _strength_map(frame, configs, axis, rms, seams, thresholds):
    height, width = frame.shape
    if width == 1:
        return np.zeros((height, 1), dtype=np.float32)
    bands = np.array([(c.m, c.n)[axis] for c in configs], dtype=np.int64)
    others = np.array([(c.n, c.m)[axis] for c in configs], dtype=np.int64)
    dtype = _exact_dtype(int(min(bands.max(), height)))
    acc = np.empty((len(configs), padded(width)), dtype=dtype)
    return _strength_lines(frame, bands, others, thresholds, rms, seams, acc)[:, :width]


def combined_strength(gray, configs, *, threshold_mode, seams, float32_threshold):
    """CSM's normalised strength of a 2-D uint8 frame, as :func:`csm.combined_strength`."""
    thresholds = np.array([float32_threshold(c.threshold) for c in configs], dtype=np.float32)
    rules = (threshold_mode == "rms", seams, thresholds)
    vertical = _strength_map(gray, configs, 0, *rules)
    horizontal = _strength_map(_transpose(gray), configs, 1, *rules)
    out = _transpose(horizontal)
    return np.maximum(out, vertical, out=out)
