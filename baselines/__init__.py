"""Contour detectors behind one interface: Sobel, Canny, ONNX edge models and CSM.

>>> import baselines
>>> detector = baselines.get("sobel")
"""

from .registry import Detector, available, describe, get, register

__all__ = ["Detector", "available", "describe", "get", "register"]
