"""The optimiser's fitness: one image, thousands of CSM configurations scored fast.

Everything that does not depend on the candidate is computed once per image: the
image's norm, the reference packed to bits, the true contour's dilation and index. A
uint8 image's contour map is the compiled kernel's (:func:`csm.combined_edges`,
``backend="numba"``), all of a candidate's configurations in the same sweeps.
Elsewhere (float images, numba's compiler switched off) each block size's line
distances (one value per tile and pair, :meth:`csm.PairDifferences.tile_distances`,
from exact prefix sums) are computed once and cached, so a candidate costs, per
configuration, a comparison of those small arrays with its threshold and a spread of
the result over the tiles. Both give the same map bit for bit, hence the same fitness.
Then a masked sum and a few popcounts on bit-packed maps, or a maximum matching. No
BLAS call is involved, so the kernels don't slow down when other processes compete for
the cores.

The scores follow the definitions (and the empty-set conventions) of
``benchmarks.metrics``, which this package may not import; ``tests/test_csm/test_optimize.py``
checks them against it.
"""

from __future__ import annotations

import math
import numbers
import uuid
from collections import OrderedDict

import numpy as np

from .backends import kernel_for
from .configs import float32_threshold
from .differences import PairDifferences
from .image import as_gray
from .submatrix import combined_edges

__all__ = [
    "ImageObjective",
    "MaskedSum",
    "ToleranceMatcher",
    "canny_reference",
    "tolerance_f1",
    "tolerance_matches",
]

#: Pixel offsets within Euclidean distance 1 of a pixel: itself and its 4 neighbours.
_WITHIN_ONE = ((0, 0), (-1, 0), (1, 0), (0, -1), (0, 1))


def canny_reference(image) -> np.ndarray:
    """Canny edges of ``image`` with MATLAB's automatic thresholds (the paper's reference).

    MATLAB's ``edge(I, "canny")`` smooths with a Gaussian of sigma sqrt(2), then bins
    the gradient magnitude, scaled by its maximum, into 64 bins and puts the high
    threshold at the upper edge of the bin where 70 % of the pixels are reached
    ("70 % of pixels are not edges"), the low one at 0.4 x high. The same rule is
    applied here to OpenCV's Canny (L2 gradient, 3x3 Sobel) on the smoothed image.

    Returns
    -------
    ndarray of bool, shape (H, W)
        All False for a flat image.
    """
    import cv2

    gray = as_gray(image)
    gray8 = gray if gray.dtype == np.uint8 else np.clip(np.rint(gray), 0, 255).astype(np.uint8)
    smooth = cv2.GaussianBlur(gray8, (0, 0), sigmaX=np.sqrt(2.0), borderType=cv2.BORDER_REPLICATE)
    gx = cv2.Sobel(smooth, cv2.CV_64F, 1, 0, ksize=3)
    gy = cv2.Sobel(smooth, cv2.CV_64F, 0, 1, ksize=3)
    magnitude = np.hypot(gx, gy)
    peak = float(magnitude.max())
    if peak <= 0:
        return np.zeros(gray.shape, dtype=bool)
    counts, _ = np.histogram(magnitude / peak, bins=64, range=(0.0, 1.0))
    bin_index = int(np.argmax(np.cumsum(counts) > 0.7 * magnitude.size))
    high = (bin_index + 1) / 64 * peak
    return cv2.Canny(smooth, 0.4 * high, high, L2gradient=True) > 0


def _ratios(matched: int, n_pred: int, n_gt: int) -> tuple[float, float, float]:
    """Precision, recall and F1; both sets empty is perfect agreement, one empty is 0."""
    both_empty = n_pred == 0 and n_gt == 0
    precision = matched / n_pred if n_pred else float(both_empty)
    recall = matched / n_gt if n_gt else float(both_empty)
    total = precision + recall
    return precision, recall, (2.0 * precision * recall / total if total > 0 else 0.0)


class ToleranceMatcher:
    """Maximum one-to-one matchings of edge maps to one true contour, 1 px tolerance.

    Exact: a predicted pixel with no true pixel within distance 1 (itself or a
    4-neighbour; diagonals are sqrt(2) away) can't be matched, so only the predicted
    pixels on the true contour dilated by a cross enter the bipartite graph, which
    SciPy's Hopcroft-Karp solves exactly. The dilation and the index of the true pixels
    are computed once per contour; the graph is built in CSR form directly, one row per
    candidate (its partners in the order of ``_WITHIN_ONE``): a maximum matching's size
    does not depend on the order of the edges.
    """

    def __init__(self, gt: np.ndarray):
        import cv2

        gt = np.asarray(gt, dtype=bool)
        height, width = gt.shape
        self.n_gt = int(np.count_nonzero(gt))
        # Indices of the true pixels in a frame of -1, flat: a pixel's neighbours are
        # fixed steps away and never wrap to another row.
        index = np.full((height + 2, width + 2), -1, dtype=np.int32)
        gy, gx = np.nonzero(gt)
        index[gy + 1, gx + 1] = np.arange(gy.size)
        self._index = index.ravel()
        self._steps = np.array([(dy + 1) * (width + 2) + dx + 1 for dy, dx in _WITHIN_ONE])
        self._width = width
        cross = cv2.getStructuringElement(cv2.MORPH_CROSS, (3, 3))
        self._near = cv2.dilate(gt.view(np.uint8), cross, borderType=cv2.BORDER_CONSTANT) > 0
        self._candidates = np.empty_like(gt)

    def matches(self, pred: np.ndarray) -> int:
        """Size of a maximum matching of ``pred`` (same shape) to the true pixels."""
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import maximum_bipartite_matching

        flat = np.flatnonzero(np.logical_and(pred, self._near, out=self._candidates))
        if flat.size == 0:
            return 0
        py, px = np.divmod(flat, self._width)
        partners = self._index[(py * (self._width + 2) + px)[:, None] + self._steps]
        linked = partners >= 0
        indptr = np.zeros(flat.size + 1, dtype=np.int32)
        np.cumsum(np.count_nonzero(linked, axis=1), out=indptr[1:])
        cols = partners[linked]
        graph = csr_matrix(
            (np.ones(cols.size, dtype=np.int8), cols, indptr), shape=(flat.size, self.n_gt)
        )
        match = maximum_bipartite_matching(graph, perm_type="column")
        return int(np.count_nonzero(match >= 0))

    def f1(self, pred: np.ndarray) -> float:
        return _ratios(self.matches(pred), int(np.count_nonzero(pred)), self.n_gt)[2]


def tolerance_matches(pred: np.ndarray, gt: np.ndarray) -> int:
    """Size of a maximum one-to-one matching of pred and gt pixels at distance <= 1."""
    return ToleranceMatcher(gt).matches(np.asarray(pred, dtype=bool))


def tolerance_f1(pred: np.ndarray, gt: np.ndarray) -> float:
    """F1 with a 1 px tolerance and one-to-one matching (exact)."""
    return ToleranceMatcher(gt).f1(np.asarray(pred, dtype=bool))


class ImageObjective:
    """Fitness of CSM configurations on one image.

    Parameters
    ----------
    image : array_like
        The image (any input of :func:`csm.image.as_gray`).
    kind : {"paper", "truth"} or callable
        ``"paper"``: 0.7 x cosine(contours, image) + 0.3 x pixel F1 against
        ``target``; ``"truth"``: tolerance F1 against ``target``; a callable
        ``kind(edges) -> float`` gets the bool contour map.
    target : ndarray of bool or None
        Reference (``"paper"``) or ground truth (``"truth"``) contour map.
    threshold_mode, seams
        As in :func:`csm.combined_edges`.
    cache_bytes : int
        Memory budget of the numpy path's tile-distance cache (least recently used
        block sizes are dropped).
    backend : {"auto", "numba", "numpy"}
        As in :func:`csm.combined_edges`: ``"auto"`` computes the contour maps of a
        uint8 image with the compiled kernel and those of other images from cached
        tile distances (numpy); the fitness is the same bit for bit.
    """

    def __init__(
        self, image, *, kind, target, threshold_mode, seams, cache_bytes=1 << 30, backend="auto"
    ):
        self._token = uuid.uuid4().hex
        self._init(image, kind, target, threshold_mode, seams, cache_bytes, backend)

    def _init(self, image, kind, target, threshold_mode, seams, cache_bytes, backend):
        self._image = image
        self._cache_bytes = int(cache_bytes)
        gray = as_gray(image)
        self.shape = gray.shape
        self.kind = kind
        self.target = target
        self.threshold_mode = threshold_mode
        self.seams = seams
        self.backend = backend
        # The kernel where combined_edges would run it (uint8, numba compiling); it needs
        # neither the differences nor their cache.
        self._gray = gray if kernel_for(gray, backend, None)[0] is not None else None
        if self._gray is None:
            # Prefix sums make each new block size a gather rather than a pass over the
            # image: the population visits hundreds of block sizes.
            self._diffs = PairDifferences(image, prefix_sums=True)
            self._cache: OrderedDict[tuple[int, int], tuple] = OrderedDict()
            self._cached_bytes = 0
            self._edges = np.empty(self.shape, dtype=bool)
        self._image_sum = MaskedSum(gray)
        self._norm = self._image_sum.norm
        if kind == "truth":
            self._matcher = ToleranceMatcher(target)
        elif kind == "paper":
            self._n_target = int(np.count_nonzero(target))
            self._packed_target = np.packbits(target)

    def _block(self, m: int, n: int) -> tuple:
        """A block size's tile line distances, computed once (least recently used cache)."""
        key = (m, n)
        cached = self._cache.get(key)
        if cached is not None:
            self._cache.move_to_end(key)
            return cached
        data = self._diffs.tile_distances(key, threshold_mode=self.threshold_mode, seams=self.seams)
        self._cache[key] = data
        self._cached_bytes += sum(a.nbytes for a in data)
        while self._cached_bytes > self._cache_bytes and len(self._cache) > 1:
            _, dropped = self._cache.popitem(last=False)
            self._cached_bytes -= sum(a.nbytes for a in dropped)
        return data

    def edges(self, configs) -> np.ndarray:
        """CSM contour map of ``configs`` ((m, n, threshold) triples).

        Equal to ``combined_edges(image, configs, threshold_mode=..., seams=...)``; on
        the numpy path a buffer reused by the next call.
        """
        if self._gray is not None:
            return combined_edges(
                self._gray,
                configs,
                threshold_mode=self.threshold_mode,
                seams=self.seams,
                backend="numba",
            )
        lines = []
        for m, n, threshold in configs:
            horizontal, vertical = self._block(m, n)
            threshold = float32_threshold(threshold)
            lines.append((m, n, horizontal > threshold, vertical > threshold))
        return self._diffs.lines_to_edges(lines, out=self._edges)

    def __call__(self, configs) -> float:
        edges = self.edges(configs)
        if callable(self.kind):
            return _checked_fitness(self.kind(edges.copy()))
        if self.kind == "truth":
            return self._matcher.f1(edges)
        packed = np.packbits(edges)
        count = _popcount(packed)
        # For a 0/1 matrix E: cos(E, f) = sum(f[E]) / (sqrt(|E|) ||f||); two zero
        # matrices agree (1.0), one zero matrix is orthogonal to anything (0.0).
        if count and self._norm:
            cosine = self._image_sum(edges) / (np.sqrt(count) * self._norm)
        else:
            cosine = float(count == 0 and self._norm == 0)
        matched = _popcount(np.bitwise_and(packed, self._packed_target))
        return 0.7 * cosine + 0.3 * _ratios(matched, count, self._n_target)[2]

    def __getstate__(self):
        # Only the inputs travel to a worker; it rebuilds the rest once (see __setstate__).
        return (
            self._token,
            (self._image, self.kind, self.target, self.threshold_mode, self.seams),
            self._cache_bytes,
            self.backend,
        )

    def __setstate__(self, state):
        # A worker process sees the same objective once per task; keep one live copy per
        # token so its tile-distance cache survives from one generation to the next.
        token, inputs, cache_bytes, backend = state
        live = _LIVE.get(token)
        if live is not None:
            self.__dict__ = live.__dict__
            return
        self._token = token
        self._init(*inputs, cache_bytes, backend)
        _LIVE[token] = self
        while len(_LIVE) > _MAX_LIVE:
            _LIVE.pop(next(iter(_LIVE)))


def _checked_fitness(value) -> float:
    """A user fitness's value as a float: NaN or a non-number would break the ranking."""
    real = isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))
    if not real or math.isnan(value):
        raise ValueError(
            f"Invalid fitness. The callable should return a real number (not NaN). Got: {value!r}"
        )
    return float(value)


#: Objectives unpickled in this (worker) process, by token, oldest first.
_LIVE: dict[str, ImageObjective] = {}
_MAX_LIVE = 64


if hasattr(np, "bitwise_count"):

    def _popcount(packed: np.ndarray) -> int:
        return int(np.bitwise_count(packed).sum(dtype=np.int64))

else:  # numpy < 2.0
    _BITS = np.array([bin(i).count("1") for i in range(256)], dtype=np.uint8)

    def _popcount(packed: np.ndarray) -> int:
        return int(_BITS[packed].sum(dtype=np.int64))


class MaskedSum:
    """Sum of a gray image over a bool mask, exact and without BLAS.

    An 8-bit image is summed by OpenCV: the pixels inside the mask copied onto zeros
    (``cv2.bitwise_and`` with the mask) and added up (``cv2.sumElems`` adds
    8-bit pixels in int32 blocks of at most 2**23, 255 x 2**23 < 2**31, into a double,
    exact below 2**53 > 255 x 8192**2): exact integer arithmetic, four times faster than
    popcounts of bit planes and several times faster than a float dot product when BLAS
    threads compete for the cores.

    Parameters
    ----------
    gray : ndarray, shape (H, W)
        Gray levels (:func:`csm.image.as_gray`): uint8, or float64 summed by numpy.

    Attributes
    ----------
    norm : float
        The image's Euclidean norm, ``sqrt(sum(gray ** 2))``.

    Examples
    --------
    >>> import numpy as np
    >>> MaskedSum(np.array([[1, 2], [3, 4]], np.uint8))(np.array([[True, False], [True, True]]))
    8.0
    """

    def __init__(self, gray: np.ndarray):
        flat = gray.astype(np.float64).ravel()
        self.norm = float(np.sqrt(np.sum(flat * flat)))
        if gray.dtype == np.uint8:
            self._gray = np.ascontiguousarray(gray)
            self._masked = np.empty_like(self._gray)
        else:
            self._gray = None
            self._flat = flat

    def __call__(self, mask: np.ndarray) -> float:
        if self._gray is not None:
            import cv2

            self._masked.fill(0)  # a masked operation leaves dst as it was outside the mask
            cv2.bitwise_and(self._gray, self._gray, dst=self._masked, mask=mask.view(np.uint8))
            return cv2.sumElems(self._masked)[0]
        return float(np.sum(self._flat, where=mask.ravel()))
