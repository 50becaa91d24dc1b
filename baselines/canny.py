"""The Canny baseline: ``cv2.Canny`` with fixed or median-rule thresholds, or MATLAB's defaults."""

from __future__ import annotations

import math

import cv2
import numpy as np

from bench_common.checks import is_finite_real
from csm.image import as_gray

from .base import Detector, hammersley
from .matlab import canny_local_maxima, canny_thresholds, hysteresis, smooth_gradient
from .params import Param

__all__ = ["CannyDetector"]

_MODES = ("matlab", "median")
_DEFAULTS = {
    "sigma": 0.33,
    "blur_sigma": 0.0,
    "gaussian_sigma": math.sqrt(2.0),
    "percent_not_edges": 0.7,
    "threshold_ratio": 0.4,
}
# Which thresholds modes each option belongs to ("fixed" = a (low, high) pair).
_APPLIES_TO = {
    "sigma": ("median",),
    "blur_sigma": ("median", "fixed"),
    "gaussian_sigma": ("matlab",),
    "percent_not_edges": ("matlab",),
    "threshold_ratio": ("matlab",),
}


_MAX_SIGMA = 1000.0


def _check_thresholds(thresholds) -> tuple[float, float]:
    """A ``(low, high)`` pair of thresholds (the names of :data:`_MODES` are the spec's)."""
    if isinstance(thresholds, str):
        raise ValueError(
            f"Invalid thresholds. Should be 'matlab', 'median' or a (low, high) pair. "
            f"Got: {thresholds!r}"
        )
    try:
        pair = tuple(thresholds)
    except TypeError:
        pair = None
    if pair is None or len(pair) != 2 or not all(is_finite_real(t) for t in pair):
        raise ValueError(
            f"Invalid thresholds. Should be 'matlab', 'median' or a (low, high) pair of "
            f"numbers. Got: {thresholds!r}"
        )
    low, high = float(pair[0]), float(pair[1])
    if not 0 <= low <= high:
        raise ValueError(
            f"Invalid thresholds. Should satisfy 0 <= low <= high. Got: {thresholds!r}"
        )
    return (low, high)


class CannyDetector(Detector):
    """Canny edge detector with three threshold policies.

    Parameters
    ----------
    thresholds : {"matlab", "median"} or (float, float), optional
        ``"matlab"`` (default): parity with MATLAB's ``edge(I, 'canny')`` defaults (see
        Notes). ``"median"``: ``cv2.Canny`` with ``low = max(0, (1 - sigma) * m)`` and
        ``high = min(255, (1 + sigma) * m)``, ``m`` the median gray level of the image
        given to ``cv2.Canny`` (a common automatic rule). A pair ``(low, high)`` with
        ``0 <= low <= high``: ``cv2.Canny`` with those thresholds.
    sigma : float, optional
        Spread of the median rule, in [0, 1] (default 0.33). Only for ``"median"``.
    blur_sigma : float, optional
        Standard deviation in pixels of a Gaussian blur applied before ``cv2.Canny``
        (default 0: none), at most 1000. Only for ``"median"`` and fixed thresholds.
    gaussian_sigma : float, optional
        MATLAB's smoothing sigma, in (0, 1000] (default sqrt(2)). Only for ``"matlab"``.
    percent_not_edges : float, optional
        MATLAB's PercentOfPixelsNotEdges, in (0, 1) (default 0.7). Only for ``"matlab"``.
    threshold_ratio : float, optional
        MATLAB's ThresholdRatio, low / high, in (0, 1) (default 0.4). Only for ``"matlab"``.

    An option that does not apply to the chosen ``thresholds`` must keep its default
    (else ``ValueError``), so that no option is ever silently ignored.

    Notes
    -----
    **OpenCV modes** (``"median"``, fixed). The gray image (:func:`csm.image.as_gray`),
    blurred by ``cv2.GaussianBlur`` in float32 if ``blur_sigma > 0`` (OpenCV's kernel
    size for that sigma, replicated borders), is rounded to uint8 (``cv2.Canny`` takes
    8-bit images) and passed to ``cv2.Canny(image, low, high, L2gradient=True)``
    (3x3 Sobel, replicated borders, NMS, 8-connected hysteresis). :meth:`strength` is
    the L2 magnitude of the 3x3 Sobel of that same uint8 image, in gray levels, the
    quantity the thresholds apply to: an edge pixel has strength above ``low`` and its
    edge chain contains a pixel above ``high``. With ``L2gradient`` OpenCV compares the
    integer squared magnitude with the squared threshold, which is exactly
    ``magnitude > t`` (checked in the tests at ``t = max`` magnitude).

    **MATLAB mode**, re-implemented from the documented behaviour of ``edge.m`` (the
    algorithm description of MATLAB's Canny method and its documented defaults), not
    from MATLAB code:

    - The image in [0, 1] (gray levels / 255) is smoothed and differentiated with
      separable kernels of length ``8 * ceil(sigma)`` (16 for sqrt(2), taps at
      half-integer offsets): a Gaussian normalised to sum 1 across the derivative
      direction, and along it the central difference of that Gaussian with its
      positive and negative taps each normalised to sum to +1 / -1 (see
      :func:`baselines.matlab.derivative_of_gaussian_kernels`); each pass is
      ``imfilter(..., 'conv', 'replicate')``, whose centre rule for even kernels puts
      the gradient half a pixel down and right of the pixel it is stored at.
    - The magnitude ``hypot(gx, gy)`` is divided by its maximum (if > 0); that
      normalised magnitude is :meth:`strength`, in [0, 1].
    - ``high = k / 64``, ``k`` the first 1-based bin of ``imhist(magnitude, 64)``
      (centres ``linspace(0, 1, 64)``) whose cumulative count exceeds
      ``percent_not_edges`` of the pixels; ``low = threshold_ratio * high``.
    - Non-maximum suppression interpolates the magnitude linearly between the two
      neighbours that bracket the gradient direction, on both sides, and keeps pixels
      ``>=`` both (border pixels excluded); those above ``low`` are weak, those also
      above ``high`` strong; the result is the 8-connected components of the weak
      pixels that contain a strong one (``bwselect(..., 8)``). A consequence of the
      ``>=`` and of the half-pixel shift: on a 45-degree step the two pixels straddling
      it tie, and the edge comes out two pixels wide.

    Why not ``cv2.Canny(dx, dy, low, high)`` for this mode: OpenCV's NMS snaps the
    gradient direction to one of four axes without interpolation and breaks ties
    asymmetrically, and the int16 derivatives would quantise the magnitude, so it is
    not MATLAB's rule. The NMS is therefore ours (numpy) and the hysteresis is
    ``scipy.ndimage.label`` with 8-connectivity (``skimage.filters.
    apply_hysteresis_threshold`` labels 4-connected components, unlike MATLAB).
    Computation is float64, MATLAB's is single: results can differ only where a value
    ties a threshold or a neighbour within single-precision rounding.

    Hypothesis the report will test: MATLAB's automatic thresholds (30% of pixels
    above ``high`` before NMS, whatever the image) explain the paper's Canny precision
    of about 0.003 (Table 1): on scenes whose true contour is a small fraction of the
    pixels they mark texture and noise as edges.

    Examples
    --------
    >>> import numpy as np
    >>> import baselines
    >>> image = np.zeros((16, 16), dtype=np.uint8)
    >>> image[:, 8:] = 255
    >>> detector = baselines.get("canny", thresholds=(50, 100))
    >>> np.flatnonzero(detector.detect(image).any(axis=0)).tolist()
    [7]
    """

    name = "canny"
    description = "Canny edges: fixed, median-rule or MATLAB-default thresholds"
    defaults_chosen = (
        "MATLAB edge(I, 'canny')'s documented defaults: sigma sqrt(2), 70 % of the pixels "
        "not edges, low threshold 0.4 x high; nothing tuned"
    )
    # Smoothing beyond _MAX_SIGMA px flattens any image, while its kernel (8 sigma taps)
    # would take unbounded time and memory: such values are refused (_resolve).
    PARAMS = (
        Param("thresholds", "(low, high) pair", choices=_MODES, coerce=_check_thresholds),
        Param("sigma", "number", minimum=0, maximum=1),
        Param("blur_sigma", "number", minimum=0, maximum=math.inf, open_maximum=True),
        Param(
            "gaussian_sigma",
            "number",
            minimum=0,
            maximum=math.inf,
            open_minimum=True,
            open_maximum=True,
        ),
        Param(
            "percent_not_edges",
            "number",
            minimum=0,
            maximum=1,
            open_minimum=True,
            open_maximum=True,
        ),
        Param(
            "threshold_ratio", "number", minimum=0, maximum=1, open_minimum=True, open_maximum=True
        ),
    )

    def __init__(
        self,
        *,
        thresholds="matlab",
        sigma=_DEFAULTS["sigma"],
        blur_sigma=_DEFAULTS["blur_sigma"],
        gaussian_sigma=_DEFAULTS["gaussian_sigma"],
        percent_not_edges=_DEFAULTS["percent_not_edges"],
        threshold_ratio=_DEFAULTS["threshold_ratio"],
    ):
        super().__init__(
            **self._values(
                {
                    "thresholds": thresholds,
                    "sigma": sigma,
                    "blur_sigma": blur_sigma,
                    "gaussian_sigma": gaussian_sigma,
                    "percent_not_edges": percent_not_edges,
                    "threshold_ratio": threshold_ratio,
                }
            )
        )

    @classmethod
    def _resolve(cls, values):
        for name in ("blur_sigma", "gaussian_sigma"):
            if values[name] > _MAX_SIGMA:
                raise ValueError(
                    f"Invalid {name}. Should be at most {_MAX_SIGMA:g} pixels. "
                    f"Got: {values[name]!r}"
                )
        thresholds = values["thresholds"]
        mode = thresholds if isinstance(thresholds, str) else "fixed"
        for name, value in values.items():
            if name in _APPLIES_TO and mode not in _APPLIES_TO[name] and value != _DEFAULTS[name]:
                raise ValueError(
                    f"Invalid {name}. It applies only to thresholds="
                    f"{' or '.join(_APPLIES_TO[name])}; thresholds is {thresholds!r}. "
                    f"Got: {value!r}"
                )
        return values

    @classmethod
    def _tune_grid(cls, params):
        """Settings of the two hysteresis thresholds, the detector's own first.

        Over the Hammersley set (:func:`baselines.base.hammersley`) of two numbers:
        ``high`` and ``low = ratio * high``, the ratio in [0.2, 0.8]. In MATLAB mode
        ``high`` is set, as MATLAB sets it, by ``percent_not_edges`` (the quantile of
        the magnitude; ``1 - percent_not_edges`` geometric in [0.003, 0.5]), the ratio
        is ``threshold_ratio`` and the smoothing stays; with a fixed pair ``high`` is
        geometric in [10, 400] gray levels. The median rule's ``sigma`` takes values
        evenly spaced in [0.05, 1] (:func:`baselines.base.spread_settings`).
        """
        mode = params["thresholds"]
        if mode == "median":

            def grid(count):
                return [{"sigma": float(v)} for v in np.round(np.linspace(0.05, 1.0, count), 3)]

            return {"sigma": params["sigma"]}, grid

        def pairs(count):
            points = hammersley(count)
            ratios = np.round(0.2 + 0.6 * points[:, 1], 3)
            if mode == "matlab":
                kept = np.round(1.0 - 0.5 * (0.003 / 0.5) ** points[:, 0], 4)
                return [
                    {"percent_not_edges": float(p), "threshold_ratio": float(r)}
                    for p, r in zip(kept, ratios)
                ]
            highs = 10.0 * 40.0 ** points[:, 0]
            return [
                {"thresholds": (float(np.round(r * h, 2)), float(np.round(h, 2)))}
                for h, r in zip(highs, ratios)
            ]

        if mode == "matlab":
            own = {key: params[key] for key in ("percent_not_edges", "threshold_ratio")}
        else:
            own = {"thresholds": params["thresholds"]}
        return own, pairs

    def _sweep(self, image, settings) -> list[np.ndarray]:
        """Edge maps under each setting.

        In MATLAB mode the gradients and the non-maximum suppression do not depend on
        the thresholds, so they are computed once.
        """
        if not self._matlab:
            return super()._sweep(image, settings)
        gx, gy, magnitude, _, _ = self._matlab_maps(image)
        maxima = canny_local_maxima(gx, gy, magnitude)
        out = []
        for setting in settings:
            twin = self.with_params(setting)
            if twin.params["gaussian_sigma"] != self.params["gaussian_sigma"] or not twin._matlab:
                out.append(twin.detect(image))  # another smoothing: other gradients
                continue
            low, high = canny_thresholds(
                magnitude,
                percent_not_edges=twin.params["percent_not_edges"],
                threshold_ratio=twin.params["threshold_ratio"],
            )
            weak = maxima & (magnitude > low)
            out.append(hysteresis(weak, weak & (magnitude > high)))
        return out

    @property
    def _matlab(self) -> bool:
        return self.params["thresholds"] == "matlab"

    # -- OpenCV modes -------------------------------------------------------------------

    def _cv_input(self, image) -> np.ndarray:
        gray = as_gray(image)
        if self.params["blur_sigma"] > 0:
            gray = cv2.GaussianBlur(
                gray.astype(np.float32),
                (0, 0),
                self.params["blur_sigma"],
                borderType=cv2.BORDER_REPLICATE,
            )
        if gray.dtype != np.uint8:
            gray = np.clip(np.rint(gray), 0, 255).astype(np.uint8)
        return gray

    def _cv_thresholds(self, gray: np.ndarray) -> tuple[float, float]:
        if self.params["thresholds"] != "median":
            return self.params["thresholds"]
        median = float(np.median(gray))
        sigma = self.params["sigma"]
        return max(0.0, (1.0 - sigma) * median), min(255.0, (1.0 + sigma) * median)

    # -- MATLAB mode --------------------------------------------------------------------

    def _matlab_maps(self, image):
        gray = np.asarray(as_gray(image), dtype=np.float64) / 255.0
        gx, gy = smooth_gradient(gray, self.params["gaussian_sigma"])
        magnitude = np.hypot(gx, gy)
        peak = magnitude.max()
        if peak > 0:
            magnitude /= peak
        low, high = canny_thresholds(
            magnitude,
            percent_not_edges=self.params["percent_not_edges"],
            threshold_ratio=self.params["threshold_ratio"],
        )
        return gx, gy, magnitude, low, high

    # -- public -------------------------------------------------------------------------

    def thresholds_for(self, image) -> tuple[float, float]:
        """The ``(low, high)`` hysteresis thresholds used on ``image``, in strength units."""
        if self._matlab:
            return tuple(float(t) for t in self._matlab_maps(image)[3:])
        return self._cv_thresholds(self._cv_input(image))

    def strength(self, image) -> np.ndarray:
        """The gradient magnitude the thresholds apply to, float32 (H, W) (see Notes)."""
        if self._matlab:
            return self._matlab_maps(image)[2].astype(np.float32)
        gray = self._cv_input(image)
        dx = cv2.Sobel(gray, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE)
        dy = cv2.Sobel(gray, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE)
        return cv2.magnitude(dx, dy)

    def detect(self, image) -> np.ndarray:
        """One-pixel-wide Canny edge map, bool (H, W)."""
        if self._matlab:
            gx, gy, magnitude, low, high = self._matlab_maps(image)
            weak = canny_local_maxima(gx, gy, magnitude) & (magnitude > low)
            return hysteresis(weak, weak & (magnitude > high))
        gray = self._cv_input(image)
        low, high = self._cv_thresholds(gray)
        return cv2.Canny(gray, low, high, L2gradient=True) > 0
