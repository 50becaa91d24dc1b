"""Importing this module registers every detector shipped with csm-bench."""

from . import canny, csm_detector, hed, onnx_model, sobel  # noqa: F401
