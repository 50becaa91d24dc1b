"""Line drawing: per-tile line decisions spread over their tiles into a contour map.

A decision is one bool per tile and pair of adjacent rows (columns); these functions
repeat each along the rows (columns) its tile spans, OR the configurations together
(merging a tile size into a smaller one that divides it first, so that only a few
sizes are spread over the full map), and drop the pairs that straddle two tiles when
seams are off. :meth:`csm.PairDifferences.lines_to_edges` draws with them.
"""

from __future__ import annotations

import numpy as np

from .sums import segment_lengths, transpose

__all__ = [
    "add_lines",
    "draw_horizontal",
    "draw_vertical",
    "drop_straddling",
    "merge_dividing",
    "spread",
    "spread_columns",
]


def spread(tiles: np.ndarray, size: int, length: int) -> np.ndarray:
    """Repeat each tile's row over the ``size`` rows it spans (last tile partial)."""
    if size == 1:
        return tiles
    if length % size == 0:
        return np.repeat(tiles, size, axis=0)
    return np.repeat(tiles, segment_lengths(length, size), axis=0)


def add_lines(lines: dict, size: int, tiles: np.ndarray) -> None:
    """OR the (tiles, pairs) bool array ``tiles`` into ``lines[size]``.

    Never in place: ``tiles`` may be the caller's array.
    """
    lines[size] = np.bitwise_or(lines[size], tiles) if size in lines else tiles


def merge_dividing(lines: dict) -> dict:
    """``lines`` with each tile size ORed into the largest smaller size that divides it.

    Each small tile lies inside one large tile, so the merged lines spread to the same
    map at the cost of a small array; only the sizes left over (usually one) are spread
    over the full map. A partial last tile is covered too: the tiles repeated past the
    end are cut off.
    """
    lines = dict(lines)
    sizes = sorted(lines, reverse=True)
    for k, size in enumerate(sizes):
        finer = [s for s in sizes[k + 1 :] if size % s == 0]
        if finer:
            fine = max(finer)
            count = lines[fine].shape[0]
            # A ratio above count means one coarse tile covering the image: repeating it
            # count times is enough (a block of 2**30 rows would otherwise take GBs).
            coarse = np.repeat(lines.pop(size), min(size // fine, count), axis=0)
            lines[fine] = np.bitwise_or(lines[fine], coarse[:count])
    return lines


def draw_vertical(lines: dict, out: np.ndarray) -> None:
    """Write the vertical lines of each tile size into the (H, W) map ``out``: every
    tile's value repeated down the rows it spans; the last column starts no pair."""
    height = out.shape[0]
    out[:, -1] = False
    pairs = out[:, :-1]
    first = True
    for size, tiles in merge_dividing(lines).items():
        if first and height % size == 0 and out.flags.c_contiguous:
            # Broadcast straight into out (a reshape of a contiguous array is a view).
            out.reshape(height // size, size, -1)[:, :, :-1] = tiles[:, None, :]
        elif first:
            pairs[...] = spread(tiles, size, height)
        else:
            np.bitwise_or(pairs, spread(tiles, size, height), out=pairs)
        first = False
    if first:
        pairs[...] = False


def draw_horizontal(lines: dict, out: np.ndarray) -> None:
    """OR the horizontal lines, stored transposed (tiles, H - 1), into ``out``.

    They are transposed while still one value per tile and only then spread along the
    columns, so no full-size transpose is needed.
    """
    width = out.shape[1]
    for size, tiles in merge_dividing(lines).items():
        np.bitwise_or(out[:-1], spread_columns(tiles, size, width), out=out[:-1])


#: Byte-replicating integers: ``v * word`` for v in {0, 1} has every byte equal to v, so
#: a (rows, k) uint8 array times the word of ``size``, read as uint8, is each column
#: repeated ``size`` times, in one pass whatever the byte order.
_REPEAT_WORDS = {2: np.uint16(0x0101), 4: np.uint32(0x01010101), 8: np.uint64(0x0101010101010101)}


def spread_columns(tiles: np.ndarray, size: int, width: int) -> np.ndarray:
    """(rows, width) bool from transposed tile lines ``tiles`` (tiles, rows): each tile's
    value repeated over the ``size`` columns it spans."""
    if size == 1:
        return transpose(tiles.view(np.uint8)).view(bool)
    if size in _REPEAT_WORDS:
        small = transpose(tiles.view(np.uint8))  # (rows, tiles): one value per tile
        word = _REPEAT_WORDS[size]
        wide = np.multiply(small, word, dtype=word.dtype).view(np.uint8)
        return wide[:, :width].view(bool)
    return transpose(spread(tiles, size, width).view(np.uint8)).view(bool)


def drop_straddling(tiles: np.ndarray, size: int) -> None:
    """Zero the pairs that straddle two tiles: pair (i, i + 1) with i + 1 a tile start."""
    tiles[:, size - 1 :: size] = 0
