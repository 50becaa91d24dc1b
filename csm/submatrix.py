"""The submatrix method (SM) and the combined submatrix method (CSM).

Poliarus & Poliakov (2026), section 4: the frame is split into m x n submatrices
(tiles); inside each tile the Euclidean distance between every pair of adjacent rows
and, separately, every pair of adjacent columns is computed, and where it exceeds a
threshold a horizontal (rows) or vertical (columns) line is drawn across the tile.
CSM superimposes the lines of several (block, threshold) configurations.

Everything is vectorised: the squared differences of adjacent rows and columns do not
depend on the block size, so they are computed once per image
(:class:`PairDifferences`) and every block size only sums them over its tiles.
"""

from __future__ import annotations

import functools
import math
import numbers
import weakref
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from .image import as_gray, check_image

__all__ = [
    "BACKENDS",
    "THRESHOLD_MODES",
    "Config",
    "check_block",
    "check_threshold",
    "float32_threshold",
    "PairDifferences",
    "combined_edges",
    "combined_strength",
    "submatrix_edges",
    "submatrix_strength",
]

THRESHOLD_MODES = ("raw", "rms")

#: Implementations of :func:`combined_edges` and :func:`combined_strength`: ``"numba"``
#: the compiled kernel (:mod:`csm._kernel`, uint8 frames), ``"numpy"`` the reference,
#: ``"auto"`` the kernel wherever it applies and numpy elsewhere. Their outputs are equal.
BACKENDS = ("auto", "numba", "numpy")


#: Largest tile side. A tile at least as long as the image covers all of it, so larger
#: sizes mean nothing more; the bound (OpenCV's largest image side) keeps tile arithmetic
#: far from int64 overflow, where numpy fails with its own wording.
MAX_BLOCK = 2**31 - 1


def check_block(block) -> tuple[int, int]:
    try:
        m, n = block
    except (TypeError, ValueError):
        raise ValueError(
            f"Invalid block. Should be a pair (m, n) of integers in [1, {MAX_BLOCK}]. "
            f"Got: {block!r}"
        ) from None
    for name, value in (("m", m), ("n", n)):
        integer = isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))
        if not integer or not 1 <= value <= MAX_BLOCK:
            raise ValueError(
                f"Invalid block {name}. Should be an integer in [1, {MAX_BLOCK}]. "
                f"Got: {value!r} in block={block!r}"
            )
    return int(m), int(n)


def check_threshold(threshold, *, name: str = "threshold") -> float:
    # A comparison, not np.isnan: it takes any real (a Fraction, an int beyond float).
    real = isinstance(threshold, numbers.Real) and not isinstance(threshold, (bool, np.bool_))
    if not real or not threshold >= 0:  # NaN fails it too
        raise ValueError(f"Invalid {name}. Should be a real number >= 0. Got: {threshold!r}")
    try:
        return float(threshold)
    except OverflowError:  # an int beyond any float: above every distance, as inf is
        return math.inf


_FLOAT32_MAX = float(np.finfo(np.float32).max)


def float32_threshold(threshold: float) -> np.float32:
    """``threshold`` as float32 for comparing with float32 strengths, saturated (no overflow).

    A threshold above the largest float32 becomes that value: no finite strength exceeds
    either, so ``strength > float32_threshold(t)`` equals ``strength > t``.
    """
    return np.float32(min(float(threshold), _FLOAT32_MAX))


def _check_mode(threshold_mode) -> str:
    if not isinstance(threshold_mode, str) or threshold_mode not in THRESHOLD_MODES:
        raise ValueError(
            f"Invalid threshold_mode. Should be one of {THRESHOLD_MODES}. Got: {threshold_mode!r}"
        )
    return threshold_mode


def _check_seams(seams) -> bool:
    if not isinstance(seams, (bool, np.bool_)):
        raise ValueError(f"Invalid seams. Should be True or False. Got: {seams!r}")
    return bool(seams)


@dataclass(frozen=True)
class Config:
    """One submatrix configuration of CSM: an m x n block and its threshold.

    Parameters
    ----------
    m, n : int
        Tile height (rows) and width (columns), both >= 1.
    threshold : float
        Distance threshold, >= 0, compared with the tile's Euclidean distance
        (``threshold_mode="raw"``) or with its root mean square (``"rms"``).
    """

    m: int
    n: int
    threshold: float

    def __post_init__(self):
        m, n = check_block((self.m, self.n))
        object.__setattr__(self, "m", m)
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "threshold", check_threshold(self.threshold))

    @property
    def block(self) -> tuple[int, int]:
        return (self.m, self.n)

    @classmethod
    def coerce(cls, config) -> Config:
        """A :class:`Config` from a Config, a mapping or an ``(m, n, threshold)`` triple."""
        if isinstance(config, cls):
            return config
        if isinstance(config, dict):
            unknown = set(config) - {"m", "n", "threshold"}
            if unknown:
                raise ValueError(
                    f"Invalid config: unknown keys {sorted(unknown)}; expected m, n, threshold. "
                    f"Got: {config!r}"
                )
            try:
                return cls(config["m"], config["n"], config["threshold"])
            except KeyError as exc:
                raise ValueError(f"Invalid config: missing key {exc}. Got: {config!r}") from None
        try:
            m, n, threshold = config
        except (TypeError, ValueError):
            raise ValueError(
                f"Invalid config. Should be a csm.Config or an (m, n, threshold) triple. "
                f"Got: {config!r}"
            ) from None
        try:
            return _config_of(m, n, threshold)
        except TypeError:  # an unhashable value: checked (and refused) uncached
            return cls(m, n, threshold)

    def to_dict(self) -> dict:
        return {"m": self.m, "n": self.n, "threshold": self.threshold}


@functools.lru_cache(maxsize=256, typed=True)  # the same triples come back frame after frame
def _config_of(m, n, threshold) -> Config:
    """A checked :class:`Config`, cached by value and type (so ``True`` is not ``1``)."""
    return Config(m, n, threshold)


def _segment_lengths(length: int, size: int) -> np.ndarray:
    """Lengths of consecutive segments of ``size`` covering ``length`` (last partial)."""
    starts = np.arange(0, length, size)
    return np.minimum(starts + size, length) - starts


def _segment_sums(sq: np.ndarray, size: int) -> np.ndarray:
    """Sums of ``sq`` over consecutive segments of ``size`` rows (axis 0).

    Summing over the middle axis of a (segments, size, columns) view runs as a
    contiguous vectorised add in numpy; the last segment may be partial. uint16
    squares are summed in float32 (exact below 2**24, see ``_EXACT_FLOAT32_TILE``).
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
_UINT16_MAX = 65535


def _saturated_segment_sums(sq: np.ndarray, size: int) -> np.ndarray:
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
        return _saturated_segment_sums(_saturated_pair_sums(sq), size // 2)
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
        out[count] = np.minimum(sq[full:].sum(axis=0, dtype=np.uint32), _UINT16_MAX)
    return out


def _saturated_pair_sums(sq: np.ndarray) -> np.ndarray:
    """Saturated uint16 sums of rows (0, 1), (2, 3), ...; an odd last row stands alone."""
    import cv2

    half = sq.shape[0] // 2
    if half == 0:
        return sq
    sums = cv2.add(sq[0 : 2 * half : 2], sq[1 : 2 * half : 2])
    return np.concatenate((sums, sq[-1:])) if sq.shape[0] % 2 else sums


def _squares(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact ``(a - b) ** 2`` of two uint8 arrays as uint16 (at most 255**2 = 65025).

    The int16 product wraps modulo 2**16 for |a - b| > 181, and the wrapped bits read as
    uint16 are the true square: two passes in C, both 16-bit.
    """
    import cv2

    d = cv2.subtract(a, b, dtype=cv2.CV_16S)
    np.multiply(d, d, out=d)
    return d.view(np.uint16)


def _squared_differences(gray: np.ndarray, axis: int, exact_uint8: bool) -> np.ndarray:
    """Squared differences of adjacent rows (``axis=0``, stored transposed: (W, H - 1))
    or columns (``axis=1``: (H, W - 1)); exact uint16 for uint8 images, else float64."""
    if exact_uint8:
        source = _transpose(gray) if axis == 0 else gray
        return _squares(source[:, 1:], source[:, :-1])
    work = gray.astype(np.float64)
    if axis == 0:
        return np.ascontiguousarray(np.square(np.diff(work, axis=0)).T)
    return np.square(np.diff(work, axis=1))


def _transpose(array: np.ndarray) -> np.ndarray:
    """A contiguous transpose (OpenCV's is several times faster than numpy's copy)."""
    import cv2

    if array.shape[0] == 0 or array.shape[1] == 0:
        return np.ascontiguousarray(array.T)
    return cv2.transpose(array)


#: Tiles of at most this many pixels sum uint8 squared differences exactly in float32:
#: 258 * 255**2 < 2**24, below which float32 holds every integer.
_EXACT_FLOAT32_TILE = 258


@functools.lru_cache(maxsize=1024)  # the same thresholds come back frame after frame
def _squared_cutoff(threshold: np.float32) -> int:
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
            self._prefix = tuple(_prefix_sums(self._squared(axis)) for axis in (0, 1))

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
            self._store[axis] = _squared_differences(self._gray, axis, self._exact_uint8)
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
        elif not (self._exact_uint8 and (saturated or size <= _EXACT_FLOAT32_TILE)):
            sums = _segment_sums(self._squared(axis).astype(np.float64, copy=False), size)
        else:
            segment_sums = _saturated_segment_sums if saturated else _segment_sums
            divisors = [k for (a, k) in reuse or () if a == axis and size % k == 0]
            if divisors:
                base = max(divisors)
                sums = segment_sums(reuse[(axis, base)], size // base)
            else:
                sums = segment_sums(self._squared(axis), size)
        if reuse is not None:
            reuse[key] = sums
        return sums

    @staticmethod
    def _distances(sums, size, length, mode):
        """Float32 distances from tile sums (``sqrt``, divided by sqrt(L) in rms mode)."""
        if mode == "rms":
            dist = np.sqrt(sums.astype(np.float64))
            dist /= np.sqrt(_segment_lengths(length, size))[:, None]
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
        mode = _check_mode(threshold_mode)
        seams = _check_seams(seams)
        height, width = self.shape
        horizontal = self._distances(self._sums(0, n), n, width, mode)
        vertical = self._distances(self._sums(1, m), m, height, mode)
        if not seams:
            _drop_straddling(horizontal, m)
            _drop_straddling(vertical, n)
        return horizontal, vertical

    def _tile_hits(self, config, mode, seams, reuse):
        """``tile_distances(config.block) > config.threshold``, both directions."""
        threshold = float32_threshold(config.threshold)
        height, width = self.shape
        hits = []
        for axis, size, length in ((0, config.n, width), (1, config.m, height)):
            sums = self._sums(axis, size, reuse)
            if mode == "raw" and sums.dtype == np.float32:  # exact sums below 2**24
                hit = sums > np.float32(min(_squared_cutoff(threshold), 2**24))
            elif mode == "raw" and sums.dtype == np.int64:  # exact prefix-sum differences
                hit = sums > min(_squared_cutoff(threshold), 2**62)
            else:
                hit = self._distances(sums, size, length, mode) > threshold
            hits.append(hit)
        horizontal, vertical = hits
        if not seams:
            _drop_straddling(horizontal, config.m)
            _drop_straddling(vertical, config.n)
        return horizontal, vertical

    def strength(self, block, *, threshold_mode: str = "raw", seams: bool = False) -> np.ndarray:
        """The strength map of one block size; see :func:`submatrix_strength`."""
        m, n = check_block(block)
        horizontal, vertical = self.tile_distances(
            block, threshold_mode=threshold_mode, seams=seams
        )
        height, width = self.shape
        out = np.zeros((height, width), dtype=np.float32)
        out[:, :-1] = _spread(vertical, m, height)
        outT = np.zeros((width, height), dtype=np.float32)
        outT[:, :-1] = _spread(horizontal, n, width)
        return np.maximum(out, _transpose(outT), out=out)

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
            _add_lines(vertical, m, v)
            _add_lines(horizontal, n, h)
        out = np.empty(self.shape, dtype=bool) if out is None else out
        _draw_vertical(vertical, out)
        _draw_horizontal(horizontal, out)
        return out

    def edges(self, configs, *, threshold_mode: str = "raw", seams: bool = False) -> np.ndarray:
        """The union of ``strength(block) > threshold`` over ``configs``.

        Thresholds are compared per tile, before lines are spread over their tiles, so
        each configuration costs a pass over the differences and a few over small
        arrays.
        """
        mode = _check_mode(threshold_mode)
        seams = _check_seams(seams)
        configs = _coerce_configs(configs)
        cutoffs = None
        if mode == "raw" and self._exact_uint8 and self._prefix is None:
            cutoffs = [_squared_cutoff(float32_threshold(c.threshold)) for c in configs]
        if cutoffs is None or max(cutoffs) >= _UINT16_MAX:
            return self.lines_to_edges(self._hit_lines(configs, mode, seams))
        # Thresholds below 256: integer squared sums saturated at 65535 decide exactly.
        # One direction at a time, its sums dropped once its lines are drawn, so that
        # the working set stays small (most of the cost is moving memory).
        out = np.empty(self.shape, dtype=bool)
        for axis, draw in ((1, _draw_vertical), (0, _draw_horizontal)):
            sums = self._axis_sums(axis, configs, saturated=True)
            lines: dict[int, np.ndarray] = {}
            for cfg, cutoff in zip(configs, cutoffs, strict=True):
                size, other = (cfg.m, cfg.n) if axis == 1 else (cfg.n, cfg.m)
                hits = sums[(axis, size)] > cutoff
                if not seams:
                    _drop_straddling(hits, other)
                _add_lines(lines, size, hits)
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


def _spread(tiles: np.ndarray, size: int, length: int) -> np.ndarray:
    """Repeat each tile's row over the ``size`` rows it spans (last tile partial)."""
    if size == 1:
        return tiles
    if length % size == 0:
        return np.repeat(tiles, size, axis=0)
    return np.repeat(tiles, _segment_lengths(length, size), axis=0)


def _add_lines(lines: dict, size: int, tiles: np.ndarray) -> None:
    """OR the (tiles, pairs) bool array ``tiles`` into ``lines[size]``.

    Never in place: ``tiles`` may be the caller's array.
    """
    lines[size] = np.bitwise_or(lines[size], tiles) if size in lines else tiles


def _merge_dividing(lines: dict) -> dict:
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


def _draw_vertical(lines: dict, out: np.ndarray) -> None:
    """Write the vertical lines of each tile size into the (H, W) map ``out``: every
    tile's value repeated down the rows it spans; the last column starts no pair."""
    height = out.shape[0]
    out[:, -1] = False
    pairs = out[:, :-1]
    first = True
    for size, tiles in _merge_dividing(lines).items():
        if first and height % size == 0 and out.flags.c_contiguous:
            # Broadcast straight into out (a reshape of a contiguous array is a view).
            out.reshape(height // size, size, -1)[:, :, :-1] = tiles[:, None, :]
        elif first:
            pairs[...] = _spread(tiles, size, height)
        else:
            np.bitwise_or(pairs, _spread(tiles, size, height), out=pairs)
        first = False
    if first:
        pairs[...] = False


def _draw_horizontal(lines: dict, out: np.ndarray) -> None:
    """OR the horizontal lines, stored transposed (tiles, H - 1), into ``out``.

    They are transposed while still one value per tile and only then spread along the
    columns, so no full-size transpose is needed.
    """
    width = out.shape[1]
    for size, tiles in _merge_dividing(lines).items():
        np.bitwise_or(out[:-1], _spread_columns(tiles, size, width), out=out[:-1])


#: Byte-replicating integers: ``v * word`` for v in {0, 1} has every byte equal to v, so
#: a (rows, k) uint8 array times the word of ``size``, read as uint8, is each column
#: repeated ``size`` times, in one pass whatever the byte order.
_REPEAT_WORDS = {2: np.uint16(0x0101), 4: np.uint32(0x01010101), 8: np.uint64(0x0101010101010101)}


def _spread_columns(tiles: np.ndarray, size: int, width: int) -> np.ndarray:
    """(rows, width) bool from transposed tile lines ``tiles`` (tiles, rows): each tile's
    value repeated over the ``size`` columns it spans."""
    if size == 1:
        return _transpose(tiles.view(np.uint8)).view(bool)
    if size in _REPEAT_WORDS:
        small = _transpose(tiles.view(np.uint8))  # (rows, tiles): one value per tile
        word = _REPEAT_WORDS[size]
        wide = np.multiply(small, word, dtype=word.dtype).view(np.uint8)
        return wide[:, :width].view(bool)
    return _transpose(_spread(tiles, size, width).view(np.uint8)).view(bool)


def _prefix_sums(sq: np.ndarray) -> np.ndarray:
    """Exact int64 prefix sums along axis 0 with a leading zero row."""
    cs = np.zeros((sq.shape[0] + 1, sq.shape[1]), dtype=np.int64)
    np.cumsum(sq, axis=0, dtype=np.int64, out=cs[1:])
    return cs


def _drop_straddling(tiles: np.ndarray, size: int) -> None:
    """Zero the pairs that straddle two tiles: pair (i, i + 1) with i + 1 a tile start."""
    tiles[:, size - 1 :: size] = 0


def submatrix_strength(image, *, block, threshold_mode="raw", seams=False) -> np.ndarray:
    """Line strength of the submatrix method for one block size.

    Parameters
    ----------
    image : array_like
        2-D grayscale or (H, W, 3) RGB image (RGBA drops alpha). ``uint8`` is used as
        is, ``uint16`` is scaled to [0, 255], floats are assumed in [0, 1] and scaled
        to [0, 255]; RGB is converted with the BT.601 weights.
    block : tuple of int
        ``(m, n)``: tiles of m rows by n columns, starting at (0, 0); the last tiles of
        a row or column are partial when the image size is not a multiple.
    threshold_mode : {"raw", "rms"}, optional
        ``"raw"`` gives the Euclidean distance itself (the paper); ``"rms"`` divides it
        by sqrt(L), L the number of pixels in each compared vector.
    seams : bool, optional
        If False (the paper), only pairs of rows (columns) inside a tile are compared.
        If True, pairs that straddle two tiles are compared too, and their line is
        drawn in the upper (left) tile's span.

    Returns
    -------
    strength : ndarray of float32, shape (H, W)
        At each pixel, the largest distance of a line drawn through it, 0 where no
        pair covers it. ``submatrix_edges(image, block=b, threshold=t)`` equals
        ``submatrix_strength(image, block=b) > t`` exactly.

    Notes
    -----
    For a tile with rows [r0, r1) and columns [c0, c1), row pair (i, i + 1),
    r0 <= i < r1 - 1, has distance d = sqrt(sum_{c0 <= j < c1} (f[i+1, j] - f[i, j])^2)
    and draws on pixels (i, c0..c1-1). Column pair (j, j + 1) draws on column j over
    the tile's rows.

    References
    ----------
    .. [1] Poliarus, O. and Poliakov, Y. (2026). A method for determining obstacle contours using
       wearable video cameras for orienting blind and visually impaired people in urban
       environment. Smart Wearable Technology.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((4, 4), dtype=np.uint8)
    >>> img[2:] = 10
    >>> submatrix_strength(img, block=(4, 4))[:, 0]
    array([ 0., 20.,  0.,  0.], dtype=float32)
    """
    return PairDifferences(image).strength(block, threshold_mode=threshold_mode, seams=seams)


def submatrix_edges(image, *, block, threshold, threshold_mode="raw", seams=False) -> np.ndarray:
    """Contour map of the submatrix method: lines whose distance exceeds ``threshold``.

    Parameters are those of :func:`submatrix_strength`, plus ``threshold`` (>= 0).

    Returns
    -------
    edges : ndarray of bool, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((4, 4), dtype=np.uint8)
    >>> img[2:] = 10
    >>> submatrix_edges(img, block=(4, 4), threshold=15).astype(int)
    array([[0, 0, 0, 0],
           [1, 1, 1, 1],
           [0, 0, 0, 0],
           [0, 0, 0, 0]])
    """
    threshold = check_threshold(threshold)
    strength = submatrix_strength(image, block=block, threshold_mode=threshold_mode, seams=seams)
    return strength > float32_threshold(threshold)


def _kernel_call(image, backend, differences):
    """``(kernel, gray)``: the compiled kernel module and the gray frame if the kernel
    computes this call, else ``(None, None)`` (numpy's path).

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


def _coerce_configs(configs) -> list[Config]:
    if isinstance(configs, (Config, dict)) or (
        isinstance(configs, Sequence)
        and len(configs) == 3
        and all(isinstance(v, numbers.Number) for v in configs)
    ):
        configs = [configs]
    if not isinstance(configs, Iterable):
        raise ValueError(f"Invalid configs. Should be a list of csm.Config. Got: {configs!r}")
    out = [Config.coerce(c) for c in configs]
    if not out:
        raise ValueError("Invalid configs. Should hold at least one configuration. Got: []")
    return out


def _check_options(image, threshold_mode, seams, differences) -> None:
    """The checks of :func:`combined_edges` and :func:`combined_strength`, whichever
    backend computes the call."""
    _check_mode(threshold_mode)
    _check_seams(seams)
    if differences is None:
        return
    if not isinstance(differences, PairDifferences):
        raise ValueError(
            "Invalid differences. Should be a csm.PairDifferences of image, or None. "
            f"Got: {type(differences).__name__}"
        )
    differences._check_source(image)


def _dispatch(image, configs, threshold_mode, seams, differences, backend):
    """The checked configs, and the compiled kernel with its gray frame (or None, None)."""
    configs = _coerce_configs(configs)
    _check_options(image, threshold_mode, seams, differences)
    kernel, gray = _kernel_call(image, backend, differences)
    return configs, kernel, gray


def combined_strength(
    image,
    configs,
    *,
    threshold_mode="raw",
    seams=False,
    differences: PairDifferences | None = None,
    backend="auto",
) -> np.ndarray:
    """Normalised strength of CSM: the largest ``strength / threshold`` over configs.

    ``combined_strength(img, cfgs) > 1`` equals ``combined_edges(img, cfgs)``. Ratios
    too large for float32 (a threshold of 0 or nearly 0) saturate at the largest float32,
    so the map is always finite. Parameters are those of :func:`combined_edges`.

    Returns
    -------
    ndarray of float32, shape (H, W)
    """
    configs, kernel, gray = _dispatch(image, configs, threshold_mode, seams, differences, backend)
    if kernel is not None:
        return kernel.combined_strength(
            gray,
            tuple(configs),
            threshold_mode=_check_mode(threshold_mode),
            seams=bool(seams),
            float32_threshold=float32_threshold,
        )
    diffs = differences if differences is not None else PairDifferences(image)
    out = np.zeros(diffs.shape, dtype=np.float32)
    # A ratio overflowing to inf (a subnormal threshold) saturates at the largest float32.
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for cfg in configs:
            s = diffs.strength(cfg.block, threshold_mode=threshold_mode, seams=seams)
            ratio = np.where(s > 0, s / float32_threshold(cfg.threshold), np.float32(0))
            np.maximum(out, np.minimum(ratio, np.float32(_FLOAT32_MAX)), out=out)
    return out


def combined_edges(
    image,
    configs,
    *,
    threshold_mode="raw",
    seams=False,
    differences: PairDifferences | None = None,
    backend="auto",
) -> np.ndarray:
    """Contour map of the combined submatrix method (CSM).

    Parameters
    ----------
    image : array_like
        Any image accepted by :func:`submatrix_strength`.
    configs : iterable of Config or (m, n, threshold)
        The configurations whose lines are superimposed (logical OR). The paper's
        default pairs an m x n block with an n x m block.
    threshold_mode, seams
        As in :func:`submatrix_strength`, shared by every configuration.
    differences : PairDifferences, optional
        Precomputed differences of ``image``, to reuse them across calls (numpy's path).
        Differences of an image of another shape or dtype are refused; those of another
        array of the same shape and dtype are not detected (pixels are not compared).
    backend : {"auto", "numba", "numpy"}, optional
        ``"numba"``: the compiled kernel (:mod:`csm._kernel`), for uint8 gray frames
        without ``differences``; ``"numpy"``: the vectorised numpy reference;
        ``"auto"`` (default): the kernel wherever it applies, numpy elsewhere. Both give
        the same map, bit for bit.

    Returns
    -------
    edges : ndarray of bool, shape (H, W)

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((6, 6), dtype=np.uint8)
    >>> img[3:, 3:] = 200
    >>> combined_edges(img, [(6, 2, 100), (2, 6, 100)]).sum()
    np.int64(11)
    """
    configs, kernel, gray = _dispatch(image, configs, threshold_mode, seams, differences, backend)
    if kernel is not None:
        return kernel.combined_edges(
            gray,
            tuple(configs),
            threshold_mode=_check_mode(threshold_mode),
            seams=bool(seams),
            squared_cutoff=_squared_cutoff,
            float32_threshold=float32_threshold,
        )
    diffs = differences if differences is not None else PairDifferences._one_shot(image)
    return diffs.edges(configs, threshold_mode=threshold_mode, seams=seams)
