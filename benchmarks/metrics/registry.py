"""The registry of metrics (names are the results table's columns) and ``score_all``."""

from __future__ import annotations

from dataclasses import dataclass

from bench_common.naming import unknown_name_error
from bench_common.results import UNIT_BOUNDS
from bench_common.results.rules import FOUND_FRACTION
from benchmarks.metrics._checks import check_edge_map, check_pair, check_same_shape
from benchmarks.metrics.boundary import boundary_scores, bsds_max_dist
from benchmarks.metrics.distance import distance_scores
from benchmarks.metrics.parts import obstacle_scores
from benchmarks.metrics.pixel import pixel_scores
from benchmarks.metrics.similarity import (
    angle_from_cosine,
    chance_cosine,
    cosine_similarity,
    jaccard,
)

__all__ = ["FAMILIES", "METRICS", "Metric", "get_metric", "score_all"]

FAMILIES = ("pixel", "boundary", "similarity", "distance", "obstacle")


@dataclass(frozen=True)
class Metric:
    """What a results column means.

    Attributes
    ----------
    name : str
        The column name in results tables.
    higher_is_better : bool
        The direction, for reports and the regression check.
    unit : str
        ``"fraction"`` (in [0, 1]), ``"cosine"`` (a difference of cosines, in [-1, 1]),
        ``"degrees"`` (the angle between two non-negative matrices, in [0, 90]) or
        ``"px"`` (unbounded).
    description : str
        One line for reports.
    family : str
        One of ``FAMILIES``: "pixel", "boundary", "similarity", "distance", "obstacle"
        (the critical parts of an obstacle scene; NaN for a scene without parts).
    bounds : tuple of float or None
        The range of the values, from the unit (:data:`bench_common.results.UNIT_BOUNDS`,
        where a reader of ``metadata.json`` finds the same rule); None when unbounded.
    """

    name: str
    higher_is_better: bool
    unit: str
    description: str
    family: str

    def __post_init__(self):
        if self.family not in FAMILIES:
            raise unknown_name_error("metric family", self.family, FAMILIES)

    @property
    def bounds(self) -> tuple[float, float] | None:
        return UNIT_BOUNDS.get(self.unit)


_SPECS = [
    ("precision", True, "fraction", "Pixel-exact precision: TP / detected pixels.", "pixel"),
    ("recall", True, "fraction", "Pixel-exact recall: TP / true contour pixels.", "pixel"),
    ("f1", True, "fraction", "Pixel-exact F1, harmonic mean of precision and recall.", "pixel"),
    ("iou", True, "fraction", "Intersection over union of the edge pixel sets.", "pixel"),
    ("accuracy", True, "fraction", "Fraction of all pixels classified correctly.", "pixel"),
    ("tol_precision", True, "fraction", "Precision with one-to-one matching within max_dist.",
     "boundary"),
    ("tol_recall", True, "fraction", "Recall with one-to-one matching within max_dist.",
     "boundary"),
    ("tol_f1", True, "fraction", "F1 with one-to-one matching within max_dist.", "boundary"),
    ("cosine", True, "fraction", "Cosine between the contour matrix and the image (Fig. 10).",
     "similarity"),
    ("angle_deg", False, "degrees", "Angle between the contour matrix and the image (Fig. 11).",
     "similarity"),
    ("cosine_excess", True, "cosine", "Cosine above that of as many pixels placed at random.",
     "similarity"),
    ("jaccard", True, "fraction", "Jaccard similarity with the reference edges (Fig. 10).",
     "similarity"),
    ("pratt_fom", True, "fraction", "Pratt's figure of merit, alpha = 1/9.", "distance"),
    ("mean_dist", False, "px", "Mean distance from detected pixels to the true contour.",
     "distance"),
    ("hausdorff", False, "px", "Largest distance from a detected pixel to the true contour.",
     "distance"),
    ("part_recall", True, "fraction", "Share of the obstacle's visible critical parts found "
     f"(>= {FOUND_FRACTION:g} of a part's contour matched within max_dist).", "obstacle"),
    ("part_recall_horizontal", True, "fraction", "Part recall over the parts that run "
     "horizontally in the image (nosings, curb edges, bases, door heads).", "obstacle"),
    ("part_recall_vertical", True, "fraction", "Part recall over the parts that run "
     "vertically in the image (pole and pillar sides, door leaves).", "obstacle"),
    ("first_nosing_found", True, "fraction", "1 if the first step's nosing is found, else 0 "
     "(stairs only).", "obstacle"),
    ("ground_false_rate", False, "fraction", "Share of the walkable ground's pixels detected "
     "with no true contour within max_dist (texture taken for contour).", "obstacle"),
]  # fmt: skip

#: Every metric ``score_all`` computes, by column name, in column order.
METRICS: dict[str, Metric] = {spec[0]: Metric(*spec) for spec in _SPECS}


def get_metric(name: str) -> Metric:
    """The :class:`Metric` registered as ``name``.

    Raises
    ------
    ValueError
        "Unknown metric 'x'. Did you mean ...? Available: ..." for an unknown name.

    Examples
    --------
    >>> get_metric("tol_f1").family
    'boundary'
    """
    try:
        return METRICS[name]
    except (KeyError, TypeError):
        raise unknown_name_error("metric", name, METRICS) from None


def score_all(
    pred, gt, *, image, geometry=None, reference=None, max_dist=1.0, parts=None, ground=None
) -> dict:
    """Every registered metric for one case, as plain Python floats.

    Parameters
    ----------
    pred : array_like of bool, shape (H, W)
        Detected edge pixels.
    gt : array_like of bool, shape (H, W)
        True contour pixels.
    image : array_like
        The original image, for ``cosine``, ``angle_deg`` and ``cosine_excess`` (2-D or
        RGB, any dtype :func:`csm.image.as_gray` accepts), of the same (H, W).
    geometry : dict, optional
        The scene's analytic contour (see :func:`benchmarks.metrics.contour_distances`).
        When None, ``mean_dist`` and ``hausdorff`` are measured to the centres of the
        ``gt`` pixels instead (distance transform), which differs from the analytic
        distance by up to about half a pixel.
    reference : array_like of bool, optional
        Reference edges for ``jaccard``; defaults to ``gt``.
    max_dist : float or "bsds", optional
        Tolerance of the ``tol_*`` metrics (see :func:`benchmarks.metrics.boundary_scores`)
        and of the obstacle metrics (a number; "bsds" gives them the BSDS distance).
    parts : mapping of str to array_like of bool, optional
        An obstacle scene's critical parts (:attr:`synthetic.street.StreetScene.parts`).
    ground : array_like of bool, optional
        Its walkable ground (:attr:`synthetic.street.StreetScene.ground`).

    Returns
    -------
    dict of str to float
        One entry per name of :data:`METRICS`, in that order; the obstacle family
        (:func:`benchmarks.metrics.parts.obstacle_scores`) is NaN without ``parts``.

    Examples
    --------
    >>> import numpy as np
    >>> gt = np.zeros((4, 4), bool); gt[1, :] = True
    >>> scores = score_all(gt, gt, image=gt.astype(np.uint8) * 255)
    >>> scores["f1"], scores["tol_f1"], scores["hausdorff"], list(scores) == list(METRICS)
    (1.0, 1.0, 0.0, True)
    """
    pred, gt = check_pair(pred, gt)
    if reference is None:
        reference = gt
    else:
        reference = check_edge_map(reference, name="reference")
        check_same_shape(reference, name="reference", like=pred, like_name="pred")
    tol = boundary_scores(pred, gt, max_dist=max_dist)
    tol_dist = bsds_max_dist(gt.shape) if isinstance(max_dist, str) else max_dist
    cosine = cosine_similarity(pred, image)
    values = {
        **pixel_scores(pred, gt),
        **{f"tol_{key}": value for key, value in tol.items()},
        "cosine": cosine,
        "angle_deg": angle_from_cosine(cosine),
        "cosine_excess": cosine - chance_cosine(pred, image),
        "jaccard": jaccard(pred, reference),
        **distance_scores(pred, gt, geometry=geometry),
        **obstacle_scores(pred, gt, parts, ground, max_dist=tol_dist),
    }
    return {name: float(values[name]) for name in METRICS}
