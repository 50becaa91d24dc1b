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

import numbers
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from .image import as_gray

__all__ = [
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


def check_block(block) -> tuple[int, int]:
    try:
        m, n = block
    except (TypeError, ValueError):
        raise ValueError(
            f"Invalid block. Should be a pair (m, n) of integers >= 1. Got: {block!r}"
        ) from None
    for name, value in (("m", m), ("n", n)):
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
            raise ValueError(
                f"Invalid block {name}. Should be an integer >= 1. Got: {value!r} in block={block!r}"
            )
        if value < 1:
            raise ValueError(
                f"Invalid block {name}. Should be an integer >= 1. Got: {value!r} in block={block!r}"
            )
    return int(m), int(n)


def check_threshold(threshold, *, name: str = "threshold") -> float:
    if (
        isinstance(threshold, (bool, np.bool_))
        or not isinstance(threshold, numbers.Real)
        or np.isnan(threshold)
        or threshold < 0
    ):
        raise ValueError(f"Invalid {name}. Should be a real number >= 0. Got: {threshold!r}")
    return float(threshold)


_FLOAT32_MAX = float(np.finfo(np.float32).max)


def float32_threshold(threshold: float) -> np.float32:
    """``threshold`` as float32 for comparing with float32 strengths, saturated (no overflow).

    A threshold above the largest float32 becomes that value: no finite strength exceeds
    either, so ``strength > float32_threshold(t)`` equals ``strength > t``.
    """
    return np.float32(min(float(threshold), _FLOAT32_MAX))


def _check_mode(threshold_mode) -> str:
    if threshold_mode not in THRESHOLD_MODES:
        raise ValueError(
            f"Invalid threshold_mode. Should be one of {THRESHOLD_MODES}. Got: {threshold_mode!r}"
        )
    return threshold_mode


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
        return cls(m, n, threshold)

    def to_dict(self) -> dict:
        return {"m": self.m, "n": self.n, "threshold": self.threshold}


def _segment_lengths(length: int, size: int) -> np.ndarray:
    """Lengths of consecutive segments of ``size`` covering ``length`` (last partial)."""
    starts = np.arange(0, length, size)
    return np.minimum(starts + size, length) - starts


def _segment_sums(sq: np.ndarray, size: int) -> np.ndarray:
    """Sums of ``sq`` over consecutive segments of ``size`` rows (axis 0).

    Summing over the middle axis of a (segments, size, columns) view runs as a
    contiguous vectorised add in numpy; the last segment may be partial.
    """
    length = sq.shape[0]
    full = (length // size) * size
    parts = []
    if full:
        parts.append(sq[:full].reshape(length // size, size, -1).sum(axis=1))
    if full < length:
        parts.append(sq[full:].sum(axis=0, keepdims=True))
    return parts[0] if len(parts) == 1 else np.concatenate(parts)


def _transpose(array: np.ndarray) -> np.ndarray:
    """A contiguous transpose (OpenCV's is several times faster than numpy's copy)."""
    import cv2

    if array.shape[0] == 0 or array.shape[1] == 0:
        return np.ascontiguousarray(array.T)
    return cv2.transpose(array)


class PairDifferences:
    """Squared differences of adjacent rows and columns of one gray image.

    They do not depend on the block size, so computing them once lets any number of
    block sizes and thresholds (CSM's configurations, a threshold sweep, the genetic
    algorithm's population) reuse them.

    Parameters
    ----------
    image : array_like
        Any image accepted by :func:`csm.image.as_gray`.

    Attributes
    ----------
    shape : tuple of int
        (H, W) of the image.
    rows : ndarray, shape (H - 1, W)
        ``(f[i + 1, j] - f[i, j]) ** 2`` (a transposed view of the stored array).
    cols : ndarray, shape (H, W - 1)
        ``(f[i, j + 1] - f[i, j]) ** 2``.

    Notes
    -----
    Both arrays are stored so that the pixels a tile sums are consecutive rows: the
    column differences as (H, W - 1), the row differences transposed, (W, H - 1).
    Block sums are then reshapes summed over their middle axis, and lines are spread
    over a tile by repeating rows, both contiguous passes in C.

    For uint8 input the squares are exact integers held in float32 (differences are
    at most 255, so a sum of up to 258 squares stays below 2**24, where float32 is
    exact); longer tiles and other inputs are summed in float64.
    """

    def __init__(self, image):
        gray = as_gray(image)
        self.shape = gray.shape
        self._exact_uint8 = gray.dtype == np.uint8
        height, width = gray.shape
        if height < 2 or width < 2:  # OpenCV drops the shape of empty arrays
            self._rowsT = np.zeros((width, height - 1), np.float32)
            self._cols = np.zeros((height, width - 1), np.float32)
            if height > 1:
                self._rowsT = np.ascontiguousarray(
                    np.square(np.diff(gray.astype(np.float64), axis=0)).T
                )
            if width > 1:
                self._cols = np.square(np.diff(gray.astype(np.float64), axis=1))
            self._exact_uint8 = False
        elif self._exact_uint8:
            import cv2  # OpenCV's absdiff/multiply on uint8 are single passes in C

            grayT = cv2.transpose(gray)
            dr = cv2.absdiff(grayT[:, 1:], grayT[:, :-1])  # (W, H - 1)
            dc = cv2.absdiff(gray[:, 1:], gray[:, :-1])  # (H, W - 1)
            self._rowsT = cv2.multiply(dr, dr, dtype=cv2.CV_32F)
            self._cols = cv2.multiply(dc, dc, dtype=cv2.CV_32F)
        else:
            work = gray.astype(np.float64)
            self._rowsT = np.ascontiguousarray(np.square(np.diff(work, axis=0)).T)
            self._cols = np.square(np.diff(work, axis=1))

    @property
    def rows(self) -> np.ndarray:
        return self._rowsT.T

    @property
    def cols(self) -> np.ndarray:
        return self._cols

    def _tile_lines(self, sq, pair_size, seg_size, mode, seams):
        """Distances of the pair lines in ``sq`` (segment axis first), one per tile.

        ``sq`` is (L, P): P pairs along the axis the tile has ``pair_size`` pixels,
        summed over segments of ``seg_size`` along axis 0. Returns (segments, P) float32.
        """
        if sq.shape[1] == 0:
            return np.zeros((-(-sq.shape[0] // seg_size), 0), np.float32)
        if self._exact_uint8 and seg_size > 258:
            sq = sq.astype(np.float64)
        sums = _segment_sums(sq, seg_size)
        if mode == "rms":
            dist = np.sqrt(sums.astype(np.float64))
            dist /= np.sqrt(_segment_lengths(sq.shape[0], seg_size))[:, None]
            dist = dist.astype(np.float32)
        elif sums.dtype == np.float32:
            dist = np.sqrt(sums)  # exact integer sums: float32 sqrt is correctly rounded
        else:
            dist = np.sqrt(sums).astype(np.float32)
        if not seams:
            # Pair (i, i + 1) straddles two tiles when i + 1 is the first index of a tile.
            dist[:, pair_size - 1 :: pair_size] = 0.0
        return dist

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
        horizontal = self._tile_lines(self._rowsT, m, n, mode, seams)
        vertical = self._tile_lines(self._cols, n, m, mode, seams)
        return horizontal, vertical

    def _spread(self, tiles, size, length):
        """Repeat each tile's values over the ``size`` rows it spans (last partial)."""
        if length % size == 0:
            return np.repeat(tiles, size, axis=0)
        return np.repeat(tiles, _segment_lengths(length, size), axis=0)

    def strength(self, block, *, threshold_mode: str = "raw", seams: bool = False) -> np.ndarray:
        """The strength map of one block size; see :func:`submatrix_strength`."""
        m, n = check_block(block)
        horizontal, vertical = self.tile_distances(
            block, threshold_mode=threshold_mode, seams=seams
        )
        height, width = self.shape
        out = np.zeros((height, width), dtype=np.float32)
        out[:, :-1] = self._spread(vertical, m, height)
        outT = np.zeros((width, height), dtype=np.float32)
        outT[:, :-1] = self._spread(horizontal, n, width)
        return np.maximum(out, _transpose(outT), out=out)

    def edges(self, configs, *, threshold_mode: str = "raw", seams: bool = False) -> np.ndarray:
        """The union of ``strength(block) > threshold`` over ``configs``.

        Thresholds are compared per tile, before lines are spread over their tiles, so
        each configuration costs a few passes over small arrays.
        """
        height, width = self.shape
        out = np.zeros((height, width), dtype=bool)
        outT = np.zeros((width, height), dtype=bool)
        for cfg in configs:
            horizontal, vertical = self.tile_distances(
                cfg.block, threshold_mode=threshold_mode, seams=seams
            )
            threshold = float32_threshold(cfg.threshold)
            out[:, :-1] |= self._spread(vertical > threshold, cfg.m, height)
            outT[:, :-1] |= self._spread(horizontal > threshold, cfg.n, width)
        out |= _transpose(outT.view(np.uint8)).view(bool)
        return out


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


def combined_strength(
    image, configs, *, threshold_mode="raw", seams=False, differences: PairDifferences | None = None
) -> np.ndarray:
    """Normalised strength of CSM: the largest ``strength / threshold`` over configs.

    ``combined_strength(img, cfgs) > 1`` equals ``combined_edges(img, cfgs)``. Ratios
    too large for float32 (a threshold of 0 or nearly 0) saturate at the largest float32,
    so the map is always finite.

    Returns
    -------
    ndarray of float32, shape (H, W)
    """
    configs = _coerce_configs(configs)
    diffs = differences if differences is not None else PairDifferences(image)
    out = np.zeros(diffs.shape, dtype=np.float32)
    with np.errstate(divide="ignore", invalid="ignore"):
        for cfg in configs:
            s = diffs.strength(cfg.block, threshold_mode=threshold_mode, seams=seams)
            ratio = np.where(s > 0, s / float32_threshold(cfg.threshold), np.float32(0))
            np.maximum(out, np.minimum(ratio, np.float32(_FLOAT32_MAX)), out=out)
    return out


def combined_edges(
    image, configs, *, threshold_mode="raw", seams=False, differences: PairDifferences | None = None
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
        Precomputed differences of ``image``, to reuse them across calls.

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
    configs = _coerce_configs(configs)
    diffs = differences if differences is not None else PairDifferences(image)
    return diffs.edges(configs, threshold_mode=threshold_mode, seams=seams)
