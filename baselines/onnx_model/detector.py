"""The detectors of soft edge maps from ONNX models: their base, and the ``onnx`` detector.

:class:`SoftMapDetector` thins a model's map above a threshold and shares the model's
session across threshold sweeps; :class:`OnnxDetector` runs any model described by a
TOML file (:mod:`baselines.onnx_model.model`): ``baselines.get("onnx",
model="path/to/model.toml")``.
"""

from __future__ import annotations

import copy

import numpy as np

from bench_common.checks import check_number

from ..base import Detector
from ..model_cache import sha256_file
from ..params import Param
from ..thinning import thin_edges, thin_edges_sweep
from .model import OnnxEdgeModel, read_description
from .session import MAX_THREADS

__all__ = ["OnnxDetector", "SoftMapDetector"]


class SoftMapDetector(Detector):
    """Base of the detectors whose maps come from one soft edge map of a model.

    ``strength`` is the model's map; ``detect`` keeps its thinned crests above
    ``threshold`` (:func:`baselines.thinning.thin_edges`). Subclasses set
    ``self.model`` (an :class:`OnnxEdgeModel`) and ``self._sha256`` (the model file's
    digest, part of every cache key of the runner).
    """

    deterministic_across_cpus = False  # MLAS picks float and int8 kernels by CPU
    model: OnnxEdgeModel
    _sha256 = ""

    def strength(self, image) -> np.ndarray:
        return self.model(image)

    def detect(self, image) -> np.ndarray:
        return thin_edges(self.strength(image), threshold=self.params["threshold"])

    @classmethod
    def _tune_grid(cls, params):
        """The detector's threshold, then thresholds evenly spaced in [0.05, 0.95]."""

        def grid(count):
            return [{"threshold": float(t)} for t in np.round(np.linspace(0.05, 0.95, count), 3)]

        return {"threshold": params["threshold"]}, grid

    def with_params(self, setting: dict) -> Detector:
        """A twin sharing this detector's model session, when only the threshold changes."""
        if set(self.check_setting(setting)) != {"threshold"}:
            return super().with_params(setting)
        threshold = check_number(setting["threshold"], name="threshold")
        low, high = self.strength_range or (-np.inf, np.inf)
        if not low <= threshold <= high:
            raise ValueError(f"Invalid threshold. Should be in [{low}, {high}]. Got: {threshold!r}")
        twin = copy.copy(self)
        twin.params = {**self.params, "threshold": threshold}
        return twin

    def _sweep(self, image, settings) -> list[np.ndarray]:
        # One forward pass and one non-maximum suppression for the whole sweep.
        twins = [self.with_params(setting) for setting in settings]
        if any(twin.model is not self.model for twin in twins):
            return [twin.detect(image) for twin in twins]
        return thin_edges_sweep(self.strength(image), [t.params["threshold"] for t in twins])

    def fingerprint(self) -> str:
        # Another optimisation level sums in another order: results must not share a key.
        level = self.model.optimization
        return self._sha256 if level == "all" else f"{self._sha256};ort-optimization={level}"


class OnnxDetector(SoftMapDetector):
    """Any ONNX edge model described by a TOML file, thinned.

    Parameters
    ----------
    model : path-like
        The TOML model description (see :mod:`baselines.onnx_model.model`).
    threshold : float, optional
        ``detect`` keeps thinned pixels whose strength is above this.
    threads : int, optional
        onnxruntime intra-op threads.
    """

    name = "onnx"
    description = "Any ONNX edge model described by a TOML file, thinned"
    defaults_chosen = "the model's TOML file (its threshold) as given; nothing tuned"
    PARAMS = (
        Param("model", "path", rule="the path of a TOML description"),
        Param("threshold", "number"),
        Param("threads", "integer", minimum=1, maximum=MAX_THREADS),
    )

    def __init__(self, *, model, threshold: float = 0.5, threads: int = 1):
        super().__init__(
            **self._values({"model": model, "threshold": threshold, "threads": threads})
        )
        self.model = OnnxEdgeModel.from_toml(self.params["model"], threads=self.params["threads"])
        self._sha256 = sha256_file(self.model.path)
        self._description_sha256 = sha256_file(self.params["model"])
        if self.model.activation == "sigmoid":
            self.strength_range = (0.0, 1.0)

    @classmethod
    def _resolve(cls, values):
        read_description(values["model"])  # the description's keys (no model is loaded)
        return values

    def fingerprint(self) -> str:
        # The description's preprocessing decides the maps as much as the weights do.
        return f"{super().fingerprint()};description={self._description_sha256}"
