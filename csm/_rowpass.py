"""CSM's lines in one pass over the rows of a uint8 frame, without a transpose.

Vertical lines (a column pair's squared differences summed down a band of ``m`` rows)
are sums across rows, which a pass over the rows accumulates in contiguous vector
loops. Horizontal lines (a row pair's squared differences summed across a tile of ``n``
columns) are sums along a row, which vectorise when ``n`` is a power of two: each
level of tile widths 2, 4, 8, ... is the pairwise sum of the level below, the whole
row a step, so every size a configuration uses costs half the one below it. Their
decisions are spread back over the tile's columns as words of repeated bytes.
Other tile widths up to 15 (two of them at most) are summed by sliding windows of
doubling widths (:func:`_other_widths`). Wider or more
make :mod:`csm._kernel` draw every horizontal line as a vertical line of the
transposed frame, with :func:`vertical_lines`, which is faster for them.

Every loop is written for LLVM's vectoriser, and three things keep one scalar: a
test inside it, an array handed to a helper (a reference count in and out per call:
the loops are written out in place), and an index at an offset LLVM cannot bound
(numba's test for a negative index: such offsets go through :func:`_u`).

The sums are uint16, saturated at 65535 (``add_saturated``); the caller uses this
pass only when every cutoff is below 65535, where a saturated sum decides
``S > cutoff`` exactly, as :mod:`csm._kernel` explains.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ._jit import JIT, LANES, add_saturated, band_starts, straddle_masks
from ._jit import padded as padded_length

__all__ = ["row_pass", "vertical_lines"]

_NEVER = np.uint16(65535)  # no uint16 sum exceeds it: a level no configuration uses
_LOW = np.uint16(0xFF)
_EIGHT = np.uint16(8)
_HALF = np.uint32(0xFFFF)
_SIXTEEN = np.uint32(16)
_LIMIT = np.uint32(65535)
_KEEP = np.uint16(0xFFFF)  # ``sum & _KEEP`` keeps a band sum, ``& _DROP`` starts a new one
_DROP = np.uint16(0)
#: Byte-replicating words: ``v * word`` for v in {0, 1} has every byte equal to v.
_WORD2 = np.uint16(0x0101)
_WORD4 = np.uint32(0x01010101)
_WORD8 = np.uint64(0x0101010101010101)


@njit(**{**JIT, "inline": "always"})
def _u(index):
    """An index known to be >= 0, as unsigned: numba then skips the test for a
    negative index, which, at an offset LLVM cannot bound, keeps the loop scalar (60
    times slower)."""
    return np.uint64(index)


@njit(**{**JIT, "inline": "always"})
def _halves(pair):
    """The two uint16 halves of a uint32 added, saturated at 65535: two adjacent
    entries of a level read as one word (their sum does not depend on the byte order).
    The typed constants keep numba from widening to int64."""
    return np.uint16(min((pair & _HALF) + (pair >> _SIXTEEN), _LIMIT))


@njit(**{**JIT, "inline": "always"})
def _square(a, b):
    """``(a - b) ** 2`` of two uint8, exact in uint16 (at most 65025)."""
    d = np.uint16(a) - np.uint16(b)
    return np.uint16(d * d)


@njit(**JIT)
def _horizontal_lines(frame, frame16, out, out2, base, hlevel, hbands, hcuts, seams, buffers):
    """Write every row's horizontal lines into ``out``; see row_pass.

    For each row pair: the sums of level ``base`` (0: one per column; 1, for an even
    width and no configuration one column wide: one per pair of columns), then each coarser level up to the coarsest a
    configuration uses there, decided in the loop that sums it with the smallest
    cutoff of its configurations (their lines are ORed) and spread into ``hits`` at the
    base level's granularity, and last the base level written with them, one word of
    two bytes per pair of columns. ``tiles[level]`` holds each level's number
    of tiles and of whole tiles, so that no division runs per row.
    """
    sums, sums32, hits, hits2, hits4, hits8, cuts, tiles = buffers
    height, width = frame.shape
    levels = sums.shape[0]
    count = hlevel.shape[0]
    hrow = np.zeros(count, dtype=np.int64)  # i % hbands[c], kept without division
    clear = min(hits8.shape[0], tiles[base, 0] // 8 + 1)
    for i in range(height):
        coarsest = -1
        if i < height - 1:
            for level in range(levels):
                cuts[level, 0] = _NEVER
                cuts[level, 1] = _NEVER
            for c in range(count):
                if seams or hrow[c] != hbands[c] - 1:  # else the pair straddles two tiles
                    level = hlevel[c]
                    cuts[level, 0] = min(cuts[level, 0], hcuts[c, 0])
                    cuts[level, 1] = min(cuts[level, 1], hcuts[c, 1])
                    coarsest = max(coarsest, level)
        for c in range(count):
            hrow[c] = 0 if hrow[c] == hbands[c] - 1 else hrow[c] + 1
        if coarsest < 0:
            for j in range(width):
                out[i, j] = 0
            continue
        if base == 0:
            for j in range(width):
                sums[0, j] = _square(frame[i + 1, j], frame[i, j])
        else:
            # Two pixels read as one uint16: a contiguous loop. The sum of both bytes'
            # squares does not depend on the byte order.
            for k in range(width // 2):
                u = frame16[i, k]
                v = frame16[i + 1, k]
                first = _square(np.uint8(v & _LOW), np.uint8(u & _LOW))
                second = _square(np.uint8(v >> _EIGHT), np.uint8(u >> _EIGHT))
                sums[1, k] = add_saturated(first, second)
        for k in range(clear):  # the words the base level's entries span
            hits8[k] = 0
        # Each coarser level: the pairs of the level below (read as uint32) added, and
        # decided in the same loop, ORed into ``hits`` as one word of ``factor`` bytes.
        for level in range(base + 1, coarsest + 1):
            full = tiles[level, 1]
            cutoff = cuts[level, 0]
            factor = 1 << (level - base)
            if cutoff == _NEVER:  # no configuration at this level: only the sums
                for k in range(full):
                    x = sums32[level - 1, k]
                    sums[level, k] = _halves(x)
            elif factor == 2:
                for k in range(full):
                    x = sums32[level - 1, k]
                    total = _halves(x)
                    sums[level, k] = total
                    hits2[k] |= np.uint16(total > cutoff) * _WORD2
            elif factor == 4:
                for k in range(full):
                    x = sums32[level - 1, k]
                    total = _halves(x)
                    sums[level, k] = total
                    hits4[k] |= np.uint32(total > cutoff) * _WORD4
            elif factor == 8:
                for k in range(full):
                    x = sums32[level - 1, k]
                    total = _halves(x)
                    sums[level, k] = total
                    hits8[k] |= np.uint64(total > cutoff) * _WORD8
            else:  # sums first (a loop that vectorises), then each word of 8 bytes
                for k in range(full):
                    x = sums32[level - 1, k]
                    sums[level, k] = _halves(x)
                shift = level - base - 3
                for t in range(full << shift):
                    hits8[t] |= np.uint64(sums[level, t >> shift] > cutoff) * _WORD8
            if tiles[level, 0] > full:  # the partial last tile, with its own cutoff
                x = sums32[level - 1, full]
                total = _halves(x)
                sums[level, full] = total
                hit = np.uint8(total > cuts[level, 1])
                for t in range(full * factor, (full + 1) * factor):
                    hits[t] |= hit
        # The base level's decisions (_NEVER: no configuration there) with the coarser
        # ones, written a pair of columns at a time when base is 1.
        cutoff = cuts[base, 0]
        if base == 1:
            for k in range(width // 2):
                out2[i, k] = np.uint16(np.uint8(sums[1, k] > cutoff) | hits[k]) * _WORD2
        else:
            for j in range(width):
                out[i, j] = np.uint8(sums[0, j] > cutoff) | hits[j]


@njit(**JIT)
def _other_widths(frame, out, gwidths, gbands, gcuts, seams):
    """OR the horizontal lines of tile widths that are not powers of two into ``out``.

    For each row pair, ``windows[b, j]`` holds the sum of the ``2 ** b`` squared
    differences from column j on (each window the sum of two of the one below), so
    the sum over a tile of ``n`` columns starting at any column is a few windows
    added, all contiguous loops. Its decision is kept at the tiles' first columns
    (``firsts[c]``) and spread right over the tile by ORs of shifted copies, doubling
    the same way. The partial last tile has its own cutoff.
    """
    height, width = frame.shape
    count = gwidths.shape[0]
    widest = 1
    for c in range(count):
        widest = max(widest, gwidths[c])
    top = 0
    while (2 << top) <= widest:
        top += 1
    # Zeros past the right end (windows) and the left end (spreads) stay zero.
    windows = np.zeros((top + 1, width + widest), dtype=np.uint16)
    total = np.zeros(width, dtype=np.uint16)
    marks = np.zeros((top + 1, widest + width), dtype=np.uint8)
    spread = np.zeros(widest + width, dtype=np.uint8)
    firsts = np.zeros((count, width), dtype=np.uint8)
    for c in range(count):
        for j in range(0, width, gwidths[c]):
            firsts[c, j] = 1
    hrow = np.zeros(count, dtype=np.int64)  # i % gbands[c], kept without division
    active = np.zeros(count, dtype=np.bool_)
    for i in range(height - 1):
        needed = -1
        for c in range(count):
            active[c] = seams or hrow[c] != gbands[c] - 1  # else the pair straddles tiles
            if active[c]:
                needed = top
            hrow[c] = 0 if hrow[c] == gbands[c] - 1 else hrow[c] + 1
        if needed < 0:
            continue
        for j in range(width):
            windows[0, j] = _square(frame[i + 1, j], frame[i, j])
        for b in range(1, needed + 1):
            half = 1 << (b - 1)
            for j in range(width):
                windows[b, j] = add_saturated(windows[b - 1, j], windows[b - 1, _u(j + half)])
        for c in range(count):
            if not active[c]:
                continue
            n = gwidths[c]
            high = 0
            while (2 << high) <= n:
                high += 1
            cutoff = gcuts[c, 0]
            # The tile sum from each column: window ``high``, then the lower bits of n.
            offset = 1 << high
            first = True
            for b in range(high - 1, -1, -1):
                if not (n >> b) & 1:
                    continue
                last = (n & ((1 << b) - 1)) == 0
                if first and last:
                    for j in range(width):
                        s = add_saturated(windows[high, j], windows[b, _u(j + offset)])
                        marks[0, _u(widest + j)] = np.uint8(s > cutoff) & firsts[c, j]
                elif first:
                    for j in range(width):
                        total[j] = add_saturated(windows[high, j], windows[b, _u(j + offset)])
                elif last:
                    for j in range(width):
                        s = add_saturated(total[j], windows[b, _u(j + offset)])
                        marks[0, _u(widest + j)] = np.uint8(s > cutoff) & firsts[c, j]
                else:
                    for j in range(width):
                        total[j] = add_saturated(total[j], windows[b, _u(j + offset)])
                offset += 1 << b
                first = False
            start = (width - 1) // n * n
            if start + n > width:  # the partial last tile
                s = np.uint16(0)
                for j in range(start, width):
                    s = add_saturated(s, windows[0, j])
                marks[0, _u(widest + start)] = s > gcuts[c, 1]
            # Spread each tile's mark right over its n columns: ORs of shifted copies.
            for b in range(1, high + 1):
                half = 1 << (b - 1)
                for j in range(width):
                    marks[b, _u(widest + j)] = (
                        marks[b - 1, _u(widest + j)] | marks[b - 1, _u(widest + j - half)]
                    )
            offset = 1 << high
            first = True
            for b in range(high - 1, -1, -1):
                if not (n >> b) & 1:
                    continue
                last = (n & ((1 << b) - 1)) == 0
                if first and last:
                    for j in range(width):
                        out[i, j] |= marks[high, _u(widest + j)] | marks[b, _u(widest + j - offset)]
                elif first:
                    for j in range(width):
                        spread[_u(widest + j)] = (
                            marks[high, _u(widest + j)] | marks[b, _u(widest + j - offset)]
                        )
                elif last:
                    for j in range(width):
                        out[i, j] |= spread[_u(widest + j)] | marks[b, _u(widest + j - offset)]
                else:
                    for j in range(width):
                        spread[_u(widest + j)] |= marks[b, _u(widest + j - offset)]
                offset += 1 << b
                first = False


@njit(**JIT)
def vertical_lines(frame, out, vbands, vsources, vgroups, vcuts, others, seams, merge):
    """Write (``merge``: OR) every configuration's vertical lines into ``out``; the
    arrays as :func:`row_pass` takes them. ``csm._kernel`` also draws the horizontal
    lines of configurations with these, as the vertical lines of the transposed frame.

    Each row's squared column differences go into the band sums of the groups built
    from rows; a band's end decides its configurations' lines into one row of
    ``vhits`` (one per height), and adds its sums to the groups built from it. A last
    pass ORs every row's bands into ``out``, four heights a loop (merging the bands of
    nested heights first, 16 into 8 into 2, was slower).
    """
    height, width = frame.shape
    padded = padded_length(width)
    count = vgroups.shape[0]
    groups = vbands.shape[0]
    masks = straddle_masks(others, seams, width - 1, padded)
    # One row of decisions per band of each height: the configurations of one height
    # OR into it (memory and the last loop grow with the heights, not the configs).
    starts = band_starts(vbands, height)
    vhits = np.empty((starts[groups], padded), dtype=np.uint8)
    acc = np.zeros((groups, padded), dtype=np.uint16)
    vrow = np.zeros(groups, dtype=np.int64)  # i % vbands[g], kept without division
    vband = np.zeros(groups, dtype=np.int64)  # i // vbands[g]
    roots = np.zeros(max(groups, 1), dtype=np.int64)  # the groups summed from the rows
    count_roots = 0
    for g in range(groups):
        if vsources[g] < 0:
            roots[count_roots] = g
            count_roots += 1
    for i in range(height):
        # Each row's squares into the roots' band sums, two roots a loop (one square
        # for both). The first row of a band drops the sums before it: ``& _DROP`` in
        # that row's loop (the mask costs more than the test it saves in other rows).
        for k in range(0, count_roots - 1, 2):
            g0, g1 = roots[k], roots[k + 1]
            if vrow[g0] and vrow[g1]:
                for j in range(width - 1):
                    square = _square(frame[i, j + 1], frame[i, j])
                    acc[g0, j] = add_saturated(acc[g0, j], square)
                    acc[g1, j] = add_saturated(acc[g1, j], square)
            else:
                keep0 = _KEEP if vrow[g0] else _DROP
                keep1 = _KEEP if vrow[g1] else _DROP
                for j in range(width - 1):
                    square = _square(frame[i, j + 1], frame[i, j])
                    acc[g0, j] = add_saturated(np.uint16(acc[g0, j] & keep0), square)
                    acc[g1, j] = add_saturated(np.uint16(acc[g1, j] & keep1), square)
        g0 = roots[max(count_roots - 1, 0)]  # the odd root out, if any
        if count_roots % 2 and vrow[g0]:
            for j in range(width - 1):
                acc[g0, j] = add_saturated(acc[g0, j], _square(frame[i, j + 1], frame[i, j]))
        elif count_roots % 2:
            for j in range(width - 1):
                acc[g0, j] = _square(frame[i, j + 1], frame[i, j])
        for g in range(groups):
            if vrow[g] != vbands[g] - 1 and i != height - 1:
                continue
            partial = vrow[g] != vbands[g] - 1
            row = starts[g] + vband[g]
            fresh = True
            for c in range(count):
                if vgroups[c] != g:
                    continue
                cutoff = vcuts[c, 1] if partial else vcuts[c, 0]
                if fresh:
                    for j in range(padded):
                        vhits[row, j] = (acc[g, j] > cutoff) & masks[c, j]
                else:
                    for j in range(padded):
                        vhits[row, j] |= (acc[g, j] > cutoff) & masks[c, j]
                fresh = False
            for g2 in range(g + 1, groups):
                if vsources[g2] == g and vrow[g2] == vrow[g]:  # g2's band starts here too
                    for j in range(padded):
                        acc[g2, j] = acc[g, j]
                elif vsources[g2] == g:
                    for j in range(padded):
                        acc[g2, j] = add_saturated(acc[g2, j], acc[g, j])
        for g in range(groups):
            if vrow[g] == vbands[g] - 1:
                vrow[g] = 0
                vband[g] += 1
            else:
                vrow[g] += 1
    for g in range(groups):  # now r % and r // vbands[g] for the rows drawn
        vrow[g] = 0
        vband[g] = 0
    for r in range(height):
        for g in range(0, groups, 4):  # a short count ORs its last height again
            r0 = starts[g] + vband[g]
            r1 = starts[min(g + 1, groups - 1)] + vband[min(g + 1, groups - 1)]
            r2 = starts[min(g + 2, groups - 1)] + vband[min(g + 2, groups - 1)]
            r3 = starts[min(g + 3, groups - 1)] + vband[min(g + 3, groups - 1)]
            if g == 0 and not merge:
                for j in range(width):
                    out[r, j] = (vhits[r0, j] | vhits[r1, j]) | (vhits[r2, j] | vhits[r3, j])
            else:
                for j in range(width):
                    out[r, j] |= (vhits[r0, j] | vhits[r1, j]) | (vhits[r2, j] | vhits[r3, j])
        for g in range(groups):
            if vrow[g] == vbands[g] - 1:
                vrow[g] = 0
                vband[g] += 1
            else:
                vrow[g] += 1


@njit(**JIT)
def row_pass(
    frame,
    vbands,
    vsources,
    vgroups,
    vcuts,
    vwidths,
    hlevel,
    hbands,
    hcuts,
    gwidths,
    gbands,
    gcuts,
    seams,
    out,
):
    """Draw CSM's lines into ``out`` (uint8, the frame's shape, 1 on a line).

    Vertical lines: ``vbands`` (G,) the distinct band heights,
    ascending, ``vsources[g]`` the group whose band sums build group g's (a divisor of
    its height) or -1 (from the frame's rows), ``vgroups[c]`` configuration c's group,
    ``vcuts[c]`` its cutoffs (full band, partial last band), ``vwidths[c]`` its tile
    width (seams). Horizontal lines of the configurations of power-of-two tile widths:
    ``hlevel[c]`` = log2(n), ``hbands[c]`` its tile height (seams), ``hcuts[c]`` its
    cutoffs (full tile, partial last tile). Horizontal lines of other tile widths:
    ``gwidths``, ``gbands``, ``gcuts`` the same (:func:`_other_widths`).
    """
    height, width = frame.shape
    levels = 1
    base = 1 if width % 2 == 0 else 0
    for c in range(hlevel.shape[0]):
        levels = max(levels, hlevel[c] + 1)
        if hlevel[c] == 0:
            base = 0
    # Every level's row holds whole tiles of the widest size, so spreads stay inside.
    # Entries past a level's tiles are never written: they stay 0, which the partial
    # last tiles' pair sums rely on (so these buffers are not reused across calls).
    unit = max(LANES, 1 << (levels - 1))
    wide = -(-width // unit) * unit
    sums = np.zeros((levels, wide), dtype=np.uint16)
    hits = np.zeros(wide, dtype=np.uint8)
    tiles = np.empty((levels, 2), dtype=np.int64)
    for level in range(levels):
        tiles[level, 0] = -(-width // (1 << level))
        tiles[level, 1] = width // (1 << level)
    # Wider views, made once: a view made in the loop costs more than the loop.
    buffers = (
        sums,
        sums.view(np.uint32),
        hits,
        hits.view(np.uint16),
        hits.view(np.uint32),
        hits.view(np.uint64),
        np.empty((levels, 2), dtype=np.uint16),
        tiles,
    )
    if width % 2 == 0:
        frame16, out2 = frame.view(np.uint16), out.view(np.uint16)
    else:  # base 0: nothing is read or written as pairs of columns
        frame16 = out2 = np.zeros((height, 0), dtype=np.uint16)
    _horizontal_lines(frame, frame16, out, out2, base, hlevel, hbands, hcuts, seams, buffers)
    if gwidths.shape[0] > 0:
        _other_widths(frame, out, gwidths, gbands, gcuts, seams)
    if width > 1:
        vertical_lines(frame, out, vbands, vsources, vgroups, vcuts, vwidths, seams, True)
