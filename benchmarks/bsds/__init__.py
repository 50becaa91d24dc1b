"""The BSDS500 boundary benchmark (Martin, Fowlkes & Malik; Arbelaez et al. 2011).

- :mod:`.loader`: the data set's files (``load_bsds``, ``list_bsds``).
- :mod:`.correspond`: one-to-one pixel matching within the tolerance.
- :mod:`.evaluate`: per-image counts over thresholds; ODS, OIS, AP, R50.
- :mod:`.runner`: a method or a folder of maps over a split, in parallel, cached.
- :mod:`.plots`: the PR-curve figure.
- :mod:`.compare`: one table and PR figure from several runs' folders.
"""

from benchmarks.bsds.correspond import correspond_pixels, match_radius
from benchmarks.bsds.evaluate import (
    ImageCounts,
    Summary,
    average_precision,
    best_f_interpolated,
    evaluate_image,
    normalise_strength,
    recall_at_50,
    summarize,
    thresholds,
)
from benchmarks.bsds.loader import list_bsds, load_bsds, read_boundaries, read_image
from benchmarks.bsds.runner import BsdsRun, evaluate_split, read_prediction

__all__ = [
    "BsdsRun",
    "ImageCounts",
    "Summary",
    "average_precision",
    "best_f_interpolated",
    "correspond_pixels",
    "evaluate_image",
    "evaluate_split",
    "list_bsds",
    "load_bsds",
    "match_radius",
    "normalise_strength",
    "read_boundaries",
    "read_image",
    "read_prediction",
    "recall_at_50",
    "summarize",
    "thresholds",
]
