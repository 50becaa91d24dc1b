"""Contour detectors behind one interface: Sobel, Canny, ONNX edge models and CSM.

:mod:`baselines.base` is the interface, :mod:`baselines.params` the declared parameters
and :mod:`baselines.registry` the table of detectors by name; one module per detector.

>>> import baselines
>>> detector = baselines.get("sobel")
"""

from .base import Detector, spread_settings
from .params import Param
from .registry import available, describe, detector_class, get, register

__all__ = [
    "Detector",
    "Param",
    "available",
    "describe",
    "detector_class",
    "get",
    "register",
    "spread_settings",
]
