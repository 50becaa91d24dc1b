"""The numpy reference of CSM: :class:`PairDifferences`, one image's squared differences.

They are computed once per image and summed over the tiles of any block size
(:mod:`csm.sums`); each configuration's tile distances are compared with its threshold
and the decisions drawn (:mod:`csm.lines`). :func:`csm.combined_edges` runs this path
wherever the compiled kernel does not apply, and the kernel is tested against it.
"""

from __future__ import annotations

import weakref

import numpy as np

from .configs import check_block, check_mode, check_seams, coerce_configs, float32_threshold
from .image import as_gray, check_image
from .lines import add_lines, draw_horizontal, draw_vertical, drop_straddling, spread
from .sums import (
    EXACT_FLOAT32_TILE,
    UINT16_MAX,
    prefix_sum_table,
    saturated_segment_sums,
    segment_lengths,
    segment_sums,
    squared_cutoff,
    squared_differences,
    transpose,
)

__all__ = ["PairDifferences", "check_differences", "one_shot_edges"]


class PairDifferences:
    """Squared differences of adjacent rows and columns of one gray image.

    They do not depend on the block size, so computing them once lets any number of
    block sizes and thresholds (CSM's configurations, a threshold sweep, the genetic
    algorithm's population) reuse them.

    Parameters
    ----------
    image : array_like
        Any image accepted by :func:`csm.image.as_gray`.
    prefix_sums : bool, optional
        Also keep prefix sums along the tile axes (uint8 images only), so that a block
        size's tile sums cost a gather of ``H x W / size`` values instead of a pass
        over the image: worth it when many block sizes are evaluated on one image
        (the optimiser), not for one frame and a few configurations.

    Attributes
    ----------
    shape : tuple of int
        (H, W) of the image.
    rows : ndarray, shape (H - 1, W)
        ``(f[i + 1, j] - f[i, j]) ** 2`` (a transposed view of the stored array):
        uint16 for uint8 images (exact, at most 255**2), float64 otherwise.
    cols : ndarray, shape (H, W - 1)
        ``(f[i, j + 1] - f[i, j]) ** 2``, same dtype.

    Notes
    -----
    Both arrays are stored so that the pixels a tile sums are consecutive rows: the
    column differences as (H, W - 1), the row differences transposed, (W, H - 1).
    Block sums then add consecutive rows (a reshape summed over its middle axis, or
    saturated ``cv2.add`` of row-strided views), contiguous passes in C. Vertical lines
    are spread down their tiles by repeating rows; horizontal lines are transposed
    while one value per tile and spread along the columns (see :meth:`lines_to_edges`).

    For uint8 input the squares are exact uint16 integers (differences are at most
    255). Tile sums are float32, exact while a tile holds at most 258 squares (below
    2**24, where float32 holds every integer); longer tiles and other inputs are summed
    in float64. Exact sums let :meth:`edges` compare squared sums with a squared
    threshold, and build a block's sums from those of a block that divides it, with
    decisions identical to ``strength > threshold``. For thresholds below 256 it sums
    in uint16 with saturation, which decides the same and moves half the bytes.
    """

    def __init__(self, image, *, prefix_sums: bool = False):
        if not isinstance(prefix_sums, (bool, np.bool_)):
            raise ValueError(f"Invalid prefix_sums. Should be True or False. Got: {prefix_sums!r}")
        self._setup(as_gray(image))
        self._remember_source(image)
        for axis in (0, 1):
            self._squared(axis)
        self._gray = None  # both directions are kept: the image is not needed again
        if prefix_sums and self._exact_uint8:
            self._prefix = tuple(prefix_sum_table(self._squared(axis)) for axis in (0, 1))

    @classmethod
    def _one_shot(cls, image) -> PairDifferences:
        """Differences for a single :meth:`edges` call, computed one direction at a time.

        Each direction's squares are computed when first needed and freed as soon as
        its tile sums exist, so the second direction reuses memory that is still in
        cache: a smaller working set, which is a good part of a one-off call's speed.
        The image is read until the call returns, so it must not change meanwhile.
        """
        self = cls.__new__(cls)
        self._setup(as_gray(image))
        self._remember_source(image)
        self._transient = True
        return self

    def _remember_source(self, image) -> None:
        # A weak reference: the differences must not keep a large frame alive.
        try:
            self._source = weakref.ref(image)
        except TypeError:  # a list or another object without weak references
            self._source = None
        arr = np.asarray(image)
        self._source_shape, self._source_dtype = arr.shape, arr.dtype

    def _check_source(self, image) -> None:
        """Raise ValueError unless ``image`` can be what these differences come from.

        The very array they were computed from passes at once. Another array passes if
        it has the source's shape and dtype: its pixels are not compared, which would
        cost a pass over the image on every call, so a different frame of the same
        size is not detected (nor an array changed in place since).
        """
        if self._source is not None and self._source() is image:
            return
        arr = np.asarray(image)
        check_image(arr)
        if arr.shape != self._source_shape or arr.dtype != self._source_dtype:
            raise ValueError(
                f"Invalid differences. Should be the PairDifferences of image (shape "
                f"{arr.shape}, dtype {arr.dtype}). Got: differences of an image of shape "
                f"{self._source_shape}, dtype {self._source_dtype}"
            )

    def _setup(self, gray: np.ndarray) -> None:
        self._gray = gray
        self.shape = gray.shape
        # OpenCV drops the shape of empty arrays: images of 1 row or column take numpy.
        self._exact_uint8 = gray.dtype == np.uint8 and min(gray.shape) >= 2
        self._store = [None, None]  # squared differences by axis, see _squared
        self._transient = False
        self._prefix = None

    def _squared(self, axis: int) -> np.ndarray:
        """The stored squared differences: rows transposed (W, H - 1) for ``axis=0``,
        columns (H, W - 1) for ``axis=1``."""
        if self._store[axis] is None:
            self._store[axis] = squared_differences(self._gray, axis, self._exact_uint8)
        return self._store[axis]

    @property
    def rows(self) -> np.ndarray:
        return self._squared(0).T

    @property
    def cols(self) -> np.ndarray:
        return self._squared(1)

    def _sums(
        self, axis: int, size: int, reuse: dict | None = None, *, saturated: bool = False
    ) -> np.ndarray:
        """Tile sums of the row (``axis=0``) or column (``axis=1``) differences.

        ``reuse`` maps (axis, size) to sums already computed in this call: they are
        returned as they are, and an exact size's sums are built from those of the
        largest cached size dividing it. ``saturated`` (uint8 images only) gives uint16
        sums saturated at 65535.
        """
        key = (axis, size)
        if reuse is not None and key in reuse:
            return reuse[key]
        if self._prefix is not None:
            cs = self._prefix[axis]
            length = self.shape[1 - axis]
            starts = np.arange(0, length, size)
            sums = cs[np.minimum(starts + size, length)] - cs[starts]
        elif not (self._exact_uint8 and (saturated or size <= EXACT_FLOAT32_TILE)):
            sums = segment_sums(self._squared(axis).astype(np.float64, copy=False), size)
        else:
            add = saturated_segment_sums if saturated else segment_sums
            divisors = [k for (a, k) in reuse or () if a == axis and size % k == 0]
            if divisors:
                base = max(divisors)
                sums = add(reuse[(axis, base)], size // base)
            else:
                sums = add(self._squared(axis), size)
        if reuse is not None:
            reuse[key] = sums
        return sums

    @staticmethod
    def _distances(sums, size, length, mode):
        """Float32 distances from tile sums (``sqrt``, divided by sqrt(L) in rms mode)."""
        if mode == "rms":
            dist = np.sqrt(sums.astype(np.float64))
            dist /= np.sqrt(segment_lengths(length, size))[:, None]
            return dist.astype(np.float32)
        if sums.dtype == np.float32:
            return np.sqrt(sums)  # exact integer sums: float32 sqrt is correctly rounded
        # float64 sqrt rounded to float32 is the correctly rounded float32 sqrt
        return np.sqrt(sums, dtype=np.float64).astype(np.float32)

    def tile_distances(self, block, *, threshold_mode: str = "raw", seams: bool = False):
        """The distance of every line, one value per tile and pair.

        Returns
        -------
        horizontal : ndarray of float32, shape (ceil(W / n), H - 1)
            ``horizontal[k, i]``: row pair (i, i + 1) in tile column k.
        vertical : ndarray of float32, shape (ceil(H / m), W - 1)
            ``vertical[k, j]``: column pair (j, j + 1) in tile row k.
        """
        m, n = check_block(block)
        mode = check_mode(threshold_mode)
        seams = check_seams(seams)
        height, width = self.shape
        horizontal = self._distances(self._sums(0, n), n, width, mode)
        vertical = self._distances(self._sums(1, m), m, height, mode)
        if not seams:
            drop_straddling(horizontal, m)
            drop_straddling(vertical, n)
        return horizontal, vertical

    def _tile_hits(self, config, mode, seams, reuse):
        """``tile_distances(config.block) > config.threshold``, both directions."""
        threshold = float32_threshold(config.threshold)
        height, width = self.shape
        hits = []
        for axis, size, length in ((0, config.n, width), (1, config.m, height)):
            sums = self._sums(axis, size, reuse)
            if mode == "raw" and sums.dtype == np.float32:  # exact sums below 2**24
                hit = sums > np.float32(min(squared_cutoff(threshold), 2**24))
            elif mode == "raw" and sums.dtype == np.int64:  # exact prefix-sum differences
                hit = sums > min(squared_cutoff(threshold), 2**62)
            else:
                hit = self._distances(sums, size, length, mode) > threshold
            hits.append(hit)
        horizontal, vertical = hits
        if not seams:
            drop_straddling(horizontal, config.m)
            drop_straddling(vertical, config.n)
        return horizontal, vertical

    def strength(self, block, *, threshold_mode: str = "raw", seams: bool = False) -> np.ndarray:
        """The strength map of one block size; see :func:`submatrix_strength`."""
        m, n = check_block(block)
        horizontal, vertical = self.tile_distances(
            block, threshold_mode=threshold_mode, seams=seams
        )
        height, width = self.shape
        out = np.zeros((height, width), dtype=np.float32)
        out[:, :-1] = spread(vertical, m, height)
        outT = np.zeros((width, height), dtype=np.float32)
        outT[:, :-1] = spread(horizontal, n, width)
        return np.maximum(out, transpose(outT), out=out)

    def lines_to_edges(self, lines, *, out=None) -> np.ndarray:
        """Spread per-tile line decisions over their tiles and OR them together.

        Parameters
        ----------
        lines : iterable of (m, n, horizontal, vertical)
            Block size and boolean tile arrays shaped as :meth:`tile_distances`'s.
        out : ndarray of bool, optional
            An (H, W) bool buffer to write the result into (fastest when C-contiguous).

        Returns
        -------
        ndarray of bool, shape (H, W)
        """
        vertical: dict[int, np.ndarray] = {}
        horizontal: dict[int, np.ndarray] = {}
        for m, n, h, v in lines:
            add_lines(vertical, m, v)
            add_lines(horizontal, n, h)
        out = np.empty(self.shape, dtype=bool) if out is None else out
        draw_vertical(vertical, out)
        draw_horizontal(horizontal, out)
        return out

    def edges(self, configs, *, threshold_mode: str = "raw", seams: bool = False) -> np.ndarray:
        """The union of ``strength(block) > threshold`` over ``configs``.

        Thresholds are compared per tile, before lines are spread over their tiles, so
        each configuration costs a pass over the differences and a few over small
        arrays.
        """
        mode = check_mode(threshold_mode)
        seams = check_seams(seams)
        configs = coerce_configs(configs)
        cutoffs = None
        if mode == "raw" and self._exact_uint8 and self._prefix is None:
            cutoffs = [squared_cutoff(float32_threshold(c.threshold)) for c in configs]
        if cutoffs is None or max(cutoffs) >= UINT16_MAX:
            return self.lines_to_edges(self._hit_lines(configs, mode, seams))
        # Thresholds below 256: integer squared sums saturated at 65535 decide exactly.
        # One direction at a time, its sums dropped once its lines are drawn, so that
        # the working set stays small (most of the cost is moving memory).
        out = np.empty(self.shape, dtype=bool)
        for axis, draw in ((1, draw_vertical), (0, draw_horizontal)):
            sums = self._axis_sums(axis, configs, saturated=True)
            lines: dict[int, np.ndarray] = {}
            for cfg, cutoff in zip(configs, cutoffs, strict=True):
                size, other = (cfg.m, cfg.n) if axis == 1 else (cfg.n, cfg.m)
                hits = sums[(axis, size)] > cutoff
                if not seams:
                    drop_straddling(hits, other)
                add_lines(lines, size, hits)
            del sums
            draw(lines, out)
        return out

    def _axis_sums(self, axis: int, configs, *, saturated: bool = False) -> dict:
        """The tile sums of every block size of ``configs`` along ``axis``, keyed by
        (axis, size), smallest tiles first so that larger tiles they divide reuse them."""
        sums: dict = {}
        for size in sorted({(c.n, c.m)[axis] for c in configs}):
            self._sums(axis, size, sums, saturated=saturated)
        if self._transient:  # a one-shot object: this direction is done
            self._store[axis] = None
        return sums

    def _hit_lines(self, configs, mode, seams) -> list:
        reuse = {**self._axis_sums(0, configs), **self._axis_sums(1, configs)}
        return [(c.m, c.n, *self._tile_hits(c, mode, seams, reuse)) for c in configs]


def check_differences(differences, image) -> None:
    """Check the ``differences`` argument of :func:`csm.combined_edges`.

    Parameters
    ----------
    differences : PairDifferences or None
        Precomputed differences, which must be those of ``image``: the very array, or
        one of its shape and dtype (pixels are not compared).
    image : array_like
        The image of the call.

    Raises
    ------
    ValueError
        If ``differences`` is neither None nor a :class:`PairDifferences`, or comes
        from an image of another shape or dtype.
    """
    if differences is None:
        return
    if not isinstance(differences, PairDifferences):
        raise ValueError(
            "Invalid differences. Should be a csm.PairDifferences of image, or None. "
            f"Got: {type(differences).__name__}"
        )
    differences._check_source(image)


def one_shot_edges(image, configs, *, threshold_mode="raw", seams=False) -> np.ndarray:
    """:meth:`PairDifferences.edges` of ``image``, computed one direction at a time.

    The same map as ``PairDifferences(image).edges(configs, ...)`` with a smaller
    working set: each direction's squares are freed once its tile sums exist. ``image``
    is read until the call returns, so it must not change meanwhile.

    Returns
    -------
    ndarray of bool, shape (H, W)
    """
    return PairDifferences._one_shot(image).edges(
        configs, threshold_mode=threshold_mode, seams=seams
    )
