"""The combined submatrix method (CSM) of contour detection and its optimiser.

Poliarus & Poliakov (2026), *Smart Wearable Technology*. This package knows nothing of
how it is evaluated: it imports no other package of csm-bench.
"""

from .image import as_gray, as_rgb, check_image
from .optimize import OptimizeResult, convergence_records, load_configs, optimize
from .submatrix import (
    BACKENDS,
    THRESHOLD_MODES,
    Config,
    PairDifferences,
    combined_edges,
    combined_strength,
    submatrix_edges,
    submatrix_strength,
)

__all__ = [
    "BACKENDS",
    "THRESHOLD_MODES",
    "Config",
    "OptimizeResult",
    "PairDifferences",
    "as_gray",
    "as_rgb",
    "check_image",
    "combined_edges",
    "combined_strength",
    "convergence_records",
    "load_configs",
    "optimize",
    "submatrix_edges",
    "submatrix_strength",
]
