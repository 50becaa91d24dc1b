"""Importing this module registers every detector shipped with csm-bench."""

from . import csm_detector  # noqa: F401
from . import canny, sobel  # noqa: F401
from . import hed, onnx_model  # noqa: F401
