"""Run any ONNX edge model (HED, PiDiNet, TEED, DexiNed, your own) with onnxruntime.

An :class:`OnnxEdgeModel` turns an image into the model's input tensor, runs one
shared onnxruntime session and returns the edge map at the image's size. The
``onnx`` detector wraps it for the registry: ``baselines.get("onnx",
model="path/to/model.toml")``.

- :mod:`~baselines.onnx_model.session`: the optional dependencies (:func:`require`)
  and the onnxruntime sessions (:func:`get_session`, :func:`open_session`, the graph
  optimisation level);
- :mod:`~baselines.onnx_model.model`: :class:`OnnxEdgeModel` and the TOML model
  description (its keys, defaults and the model contract are documented there);
- :mod:`~baselines.onnx_model.detector`: :class:`SoftMapDetector`, the base of the
  detectors of a model's soft map, and :class:`OnnxDetector`.
"""

from .detector import OnnxDetector, SoftMapDetector
from .model import OnnxEdgeModel, read_description
from .session import (
    INSTALL_HINT,
    MAX_THREADS,
    OPTIMIZATION_LEVELS,
    OPTIMIZATION_VARIABLE,
    MissingDependencyError,
    get_session,
    open_session,
    require,
    session_optimization,
)

__all__ = [
    "INSTALL_HINT",
    "MAX_THREADS",
    "OPTIMIZATION_LEVELS",
    "OPTIMIZATION_VARIABLE",
    "MissingDependencyError",
    "OnnxDetector",
    "OnnxEdgeModel",
    "SoftMapDetector",
    "get_session",
    "open_session",
    "read_description",
    "require",
    "session_optimization",
]
