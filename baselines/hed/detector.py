"""The HED detectors: ``hed`` (fp32) and ``hed-int8``, thinned soft maps of the models
that :mod:`baselines.hed.build` caches.
"""

from __future__ import annotations

from ..model_cache import check_recorded_hash
from ..onnx_model.detector import SoftMapDetector
from ..onnx_model.model import OnnxEdgeModel
from ..onnx_model.session import MAX_THREADS
from ..params import Param
from .build import hed_model_path, rebuild_hint
from .graph import HED_MEAN_BGR

__all__ = ["DEFAULT_THRESHOLD", "HedDetector", "HedInt8Detector"]

#: Default ``detect`` threshold on the fused probability (see HedDetector).
DEFAULT_THRESHOLD = 0.5


class HedDetector(SoftMapDetector):
    """HED (Xie & Tu 2015), BSDS500 weights, onnxruntime, thinned.

    ``strength`` is the fused edge probability (float32 in [0, 1]); ``detect`` applies
    :func:`baselines.thinning.thin_edges` to it. Grayscale inputs are replicated to
    three channels. The ONNX model is built into the cache on first use.

    Parameters
    ----------
    threshold : float, optional
        Probability above which thinned crest pixels are contours. 0.5 by default: the
        model's own decision boundary. For information, on 12 synthetic scenes
        (rectangles and disks, noise sigma 0, 15, 30) against their true contours, 0.5
        was also the best of 0.3, 0.5 and 0.7 (mean tolerance F1 at 1 px 0.878, 0.920,
        0.895); that check did not set it.
    threads : int, optional
        onnxruntime intra-op threads (1 = deterministic, single core).
    """

    defaults_chosen = (
        "the published BSDS500 weights, thinned at probability 0.5, the model's own "
        "decision boundary (a check on the true contours of 12 synthetic scenes also "
        "found 0.5 best of 0.3/0.5/0.7)"
    )

    name = "hed"
    description = "HED (Xie & Tu 2015), BSDS500 weights, onnxruntime, thinned"
    PARAMS = (
        Param("threshold", "number", minimum=0, maximum=1),
        Param("threads", "integer", minimum=1, maximum=MAX_THREADS),
    )
    strength_range = (0.0, 1.0)
    _quantized = False

    def __init__(self, *, threshold: float = DEFAULT_THRESHOLD, threads: int = 1):
        super().__init__(**self._values({"threshold": threshold, "threads": threads}))
        path = hed_model_path(quantized=self._quantized)
        self._sha256 = check_recorded_hash(path, fix=rebuild_hint(self._quantized))
        self.model = OnnxEdgeModel(
            path, channel_order="BGR", mean=HED_MEAN_BGR, threads=self.params["threads"]
        )


class HedInt8Detector(HedDetector):
    """HED quantised to int8 (static, 7-bit weights, onnxruntime), thinned.

    Measured on an AMD EPYC (class x86-avx2: AVX2, no VNNI), one thread: about 2x faster
    than ``hed`` at 640x480; mean |int8 - fp32| of the probability 0.0023 on the
    calibration images; tolerance F1 0.815 against 0.822 on the quick profile's HED
    cases; BSDS500 val ODS 0.711 against 0.711 (first 20 images, with NMS). Its integer
    sums are exact on every instruction set (see
    :func:`baselines.hed.int8.quantize`), so CPUs with and without
    VNNI compute the same maps; the speed-up depends on the CPU. The model is built and
    checked against fp32 on first use. Same parameters as ``hed``.
    """

    name = "hed-int8"
    description = "HED quantised to int8 (static, 7-bit weights), thinned"
    _quantized = True
