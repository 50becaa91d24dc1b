"""Contour detectors behind one interface: Sobel, Canny, ONNX edge models and CSM.

>>> import baselines
>>> detector = baselines.get("sobel")
"""

from .registry import (
    Detector,
    available,
    describe,
    detector_class,
    get,
    register,
    spread_settings,
)

__all__ = [
    "Detector",
    "available",
    "describe",
    "detector_class",
    "get",
    "register",
    "spread_settings",
]
