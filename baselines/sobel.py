"""The Sobel baseline: 3x3 Sobel gradient magnitude with four threshold policies."""

from __future__ import annotations

import math

import cv2
import numpy as np
from skimage.filters import threshold_otsu

from csm.image import as_gray

from .base import Detector
from .matlab import sobel_thinning
from .params import Param

__all__ = ["SobelDetector", "sobel_gradients"]

_POLICIES = ("matlab", "fraction", "otsu")
_DEFAULT_FRACTION = 0.25


def sobel_gradients(image) -> tuple[np.ndarray, np.ndarray]:
    """The 3x3 Sobel derivatives ``(gx, gy)`` of an image, in gray levels, float32.

    ``gx = [-1 0 1] (x) [1 2 1]^T`` (positive where intensity rises to the right) and
    ``gy`` its transpose, by ``cv2.Sobel`` on float32 with replicated borders (MATLAB's
    ``imfilter(..., 'replicate')``). No 1/8 normalisation: a 0 -> 255 vertical step
    gives ``|gx| = 1020`` on both sides of the step.
    """
    gray = np.asarray(as_gray(image), dtype=np.float32)
    gx = cv2.Sobel(gray, cv2.CV_32F, 1, 0, ksize=3, borderType=cv2.BORDER_REPLICATE)
    gy = cv2.Sobel(gray, cv2.CV_32F, 0, 1, ksize=3, borderType=cv2.BORDER_REPLICATE)
    return gx, gy


def _square(threshold: float) -> float:
    """``threshold ** 2``, inf where that overflows (no magnitude exceeds it either way)."""
    return threshold * threshold if threshold < 1e150 else math.inf


class SobelDetector(Detector):
    """Sobel edge detector with MATLAB-compatible automatic threshold and thinning.

    Parameters
    ----------
    threshold : {"matlab", "fraction", "otsu"} or float, optional
        How the threshold on the gradient magnitude is chosen. A number >= 0 is used as
        is (gray levels, the scale of :meth:`strength`). ``"fraction"``: ``fraction``
        times the image's maximum magnitude. ``"otsu"``: Otsu's threshold
        (``skimage.filters.threshold_otsu``) of the magnitude. ``"matlab"`` (default):
        ``sqrt(4 * mean(magnitude**2))``, the automatic threshold of MATLAB's
        ``edge(I, 'sobel')``.
    fraction : float, optional
        In [0, 1], only for ``threshold="fraction"`` (default 0.25, an arbitrary choice).
    thinning : bool, optional
        Keep only local maxima across the dominant gradient direction, by MATLAB's rule
        (its default, True); False is MATLAB's ``'nothinning'``: every pixel above the
        threshold. Applies to every threshold policy.

    Notes
    -----
    :meth:`strength` is the gradient magnitude ``sqrt(gx**2 + gy**2)`` of the
    unnormalised 3x3 Sobel (see :func:`sobel_gradients`), in gray levels of the
    :func:`csm.image.as_gray` image: 0 for a flat image, at most ``1020 * sqrt(2)``.
    A pixel is an edge when its magnitude is strictly greater than the threshold
    (:meth:`threshold_for`), and, with ``thinning``, it passes the local-maximum test.
    Like MATLAB, every comparison is made on the squared magnitude against the squared
    threshold (the "cutoff"), which is exact for uint8 input.

    MATLAB parity, re-implemented from the documented behaviour of ``edge.m`` (the
    algorithm MathWorks documents for the Sobel method), not from MATLAB code:

    - MATLAB converts the image to single in [0, 1] and correlates it with
      ``fspecial('sobel') / 8`` and its transpose (replicated borders), giving
      ``bx, by``, then ``b = bx**2 + by**2``. Those are ours divided by ``8 * 255``
      (squared for ``b``); the automatic rule below is invariant to that scale, so we
      work in gray levels (exactly, for uint8 input: the Sobel sums are integers).
    - Automatic cutoff: ``cutoff = 4 * mean(b)`` on the squared magnitude (MATLAB's
      ``scale = 4``), i.e. a magnitude threshold of ``sqrt(4 * mean(b))``.
    - Thinning: where ``|bx| >= |by|``, keep pixels with
      ``b(r, c-1) <= b(r, c) > b(r, c+1)``; where ``|by| >= |bx|``,
      ``b(r-1, c) <= b(r, c) > b(r+1, c)``; and ``b > cutoff``; the one-pixel border is
      never an edge. The asymmetric ``<=`` / ``>`` makes a two-pixel-wide ridge
      (a step between columns k-1 and k) come out one pixel wide, on column k.
    - What is not reproduced: single-precision rounding (we compute in float32
      derivatives and a float64 ``b``), which can only flip pixels whose ``b`` ties a
      neighbour or the cutoff within rounding.

    The report compares this automatic policy with the others against the Sobel row of
    the paper's Table 1, which MATLAB's defaults presumably produced.

    Examples
    --------
    >>> import numpy as np
    >>> import baselines
    >>> image = np.zeros((8, 12), dtype=np.uint8)
    >>> image[:, 6:] = 255
    >>> edges = baselines.get("sobel").detect(image)
    >>> np.flatnonzero(edges.any(axis=0)).tolist()
    [6]
    """

    name = "sobel"
    description = "Sobel gradient magnitude; fixed, fraction, Otsu or MATLAB threshold"
    defaults_chosen = (
        "MATLAB edge(I, 'sobel')'s documented defaults: threshold 2 x sqrt(mean of the "
        "squared gradient), thinning; nothing tuned"
    )
    PARAMS = (
        Param("threshold", "number", minimum=0, choices=_POLICIES),
        Param("fraction", "number", minimum=0, maximum=1),
        Param("thinning", "bool"),
    )

    def __init__(self, *, threshold="matlab", fraction=_DEFAULT_FRACTION, thinning=True):
        super().__init__(
            **self._values({"threshold": threshold, "fraction": fraction, "thinning": thinning})
        )

    @classmethod
    def _resolve(cls, values):
        if values["threshold"] != "fraction" and values["fraction"] != _DEFAULT_FRACTION:
            raise ValueError(
                f"Invalid fraction. It applies only to threshold='fraction'; "
                f"threshold is {values['threshold']!r}. Got: {values['fraction']!r}"
            )
        return values

    def _cutoff(self, squared: np.ndarray) -> float:
        # Every policy is applied to the squared magnitude, as MATLAB compares b itself.
        policy = self.params["threshold"]
        if policy == "matlab":
            return float(4.0 * squared.mean())
        if policy == "fraction":
            return float(self.params["fraction"] ** 2 * squared.max())
        if policy == "otsu":
            # A flat magnitude has no Otsu split; skimage returns its value, which
            # no pixel exceeds, so the result is "no edges".
            return float(threshold_otsu(np.sqrt(squared))) ** 2
        return _square(float(policy))

    def _maps(self, image):
        gx, gy = sobel_gradients(image)
        squared = gx.astype(np.float64) ** 2 + gy.astype(np.float64) ** 2
        return gx, gy, squared

    def threshold_for(self, image) -> float:
        """The threshold on :meth:`strength` that :meth:`detect` applies to ``image``."""
        return float(np.sqrt(self._cutoff(self._maps(image)[2])))

    def strength(self, image) -> np.ndarray:
        """Gradient magnitude in gray levels, float32 (H, W)."""
        return np.sqrt(self._maps(image)[2]).astype(np.float32)

    def detect(self, image) -> np.ndarray:
        """Edge map: magnitude above the threshold, thinned by MATLAB's rule if asked."""
        gx, gy, squared = self._maps(image)
        return self._edges(gx, gy, squared, self._cutoff(squared))

    def _edges(self, gx, gy, squared, cutoff) -> np.ndarray:
        if not self.params["thinning"]:
            return squared > cutoff
        return sobel_thinning(squared, gx, gy, cutoff)

    @classmethod
    def _tune_grid(cls, params):
        """The detector's threshold, then fixed thresholds spaced geometrically in [8, 1024]
        gray levels (:func:`baselines.base.spread_settings`)."""
        own = {"threshold": params["threshold"]}
        if own["threshold"] == "fraction":
            own["fraction"] = params["fraction"]
        # A fixed threshold takes the default fraction (the constructor's rule).
        reset = {"fraction": _DEFAULT_FRACTION} if "fraction" in own else {}

        def grid(count):
            return [
                {"threshold": float(t), **reset}
                for t in np.round(np.geomspace(8.0, 1024.0, count), 3)
            ]

        return own, grid

    def _sweep(self, image, settings) -> list[np.ndarray]:
        """Edge maps under each setting, from one gradient computation."""
        gx, gy, squared = self._maps(image)
        maps = []
        for setting in settings:
            twin = self.with_params(setting)
            maps.append(twin._edges(gx, gy, squared, twin._cutoff(squared)))
        return maps
