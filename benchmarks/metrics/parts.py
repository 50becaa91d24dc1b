"""Obstacle-level scores: is each critical part of an obstacle found, and how much texture is
taken for contour.

A navigation aid needs the first step's nosing, not a good F1 over the whole frame. These
scores take the labelled parts of a scene (:attr:`synthetic.street.StreetScene.parts`):

* a part is **found** when at least ``found_fraction`` of its contour pixels are matched,
  within ``max_dist``, by the one-to-one matching of the whole map against the whole
  contour (:func:`match_edges`), so that one detected pixel never counts for two parts;
* **part recall** is the fraction of the visible parts (those with a pixel in the frame)
  that are found;
* the **false contour rate** on a region (the textured ground) is the fraction of its
  pixels that are detected although no true contour pixel lies within ``max_dist``;
* :func:`obstacle_scores` gives the results table's obstacle columns of one map: part
  recall, part recall over the parts that run horizontally and over those that run
  vertically in the image (:func:`part_orientation`), whether the first step's nosing is
  found, and the false contour rate on the ground; NaN where the scene has no such parts.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy import ndimage

from bench_common.checks import check_number
from bench_common.results.rules import FOUND_FRACTION  # what "found" means, for the reader too
from benchmarks.metrics._checks import check_edge_map, check_pair, check_same_shape
from benchmarks.metrics.boundary import match_edges

__all__ = [
    "FIRST_NOSING",
    "ORIENTATIONS",
    "false_contour_rate",
    "obstacle_scores",
    "part_orientation",
    "part_scores",
]

#: The part of a staircase whose detection matters first: its nearest step's nosing.
FIRST_NOSING = "nosing_1"
#: How a part runs in the image (:func:`part_orientation`).
ORIENTATIONS = ("horizontal", "vertical")


def part_scores(pred, gt, parts, *, max_dist=1.0, found_fraction=FOUND_FRACTION) -> dict:
    """Which critical parts a contour map finds.

    Parameters
    ----------
    pred : array_like of bool, shape (H, W)
        Detected contour pixels.
    gt : array_like of bool, shape (H, W)
        The whole true contour.
    parts : mapping of str to array_like of bool, shape (H, W)
        Each part's contour pixels; each must be a subset of ``gt``.
    max_dist : float, optional
        Matching tolerance in pixels (inclusive).
    found_fraction : float, optional
        Share of a part's pixels that must be matched for the part to be found, in (0, 1].

    Returns
    -------
    dict
        ``part_recall`` (float: found visible parts / visible parts; 1.0 when no part is
        visible, as for an empty truth elsewhere in :mod:`benchmarks.metrics` — nothing to
        find, nothing missed) and ``parts``: for each part in the given order,
        ``{"pixels": int, "matched_fraction": float, "found": bool}``, with
        ``matched_fraction`` 0.0 and ``found`` False for a part outside the frame.

    Raises
    ------
    ValueError
        For maps that are not 2-D 0/1 arrays of one shape, a part that is not a subset of
        ``gt``, or a tolerance or fraction out of range.

    Examples
    --------
    >>> gt = np.zeros((5, 8), bool); gt[1, :] = gt[3, :] = True
    >>> parts = {"upper": gt & (np.arange(5)[:, None] == 1), "lower": gt & (np.arange(5)[:, None] == 3)}
    >>> pred = np.zeros_like(gt); pred[1, :6] = True
    >>> scores = part_scores(pred, gt, parts)
    >>> scores["part_recall"], scores["parts"]["upper"]["found"], scores["parts"]["lower"]["found"]
    (0.5, True, False)
    """
    pred, gt = check_pair(pred, gt)
    max_dist = check_number(max_dist, name="max_dist", positive=True)
    found_fraction = check_number(found_fraction, name="found_fraction", positive=True)
    if found_fraction > 1:
        raise ValueError(f"Invalid found_fraction. Should be in (0, 1]. Got: {found_fraction!r}")
    if not isinstance(parts, Mapping):
        raise ValueError(f"Invalid parts. Should be a mapping of name to map. Got: {parts!r}")
    matched = np.zeros(gt.shape, bool)
    rows, cols = match_edges(pred, gt, max_dist=max_dist)[1].T
    matched[rows, cols] = True
    out, visible, found = {}, 0, 0
    for name, part in parts.items():
        part = check_edge_map(part, name=f"parts[{name!r}]")
        check_same_shape(part, name=f"parts[{name!r}]", like=gt, like_name="gt")
        if (part & ~gt).any():
            raise ValueError(
                f"Invalid parts[{name!r}]. Should be a subset of gt. "
                f"Got: {int((part & ~gt).sum())} pixels outside it"
            )
        pixels = int(part.sum())
        fraction = float((matched & part).sum() / pixels) if pixels else 0.0
        hit = pixels > 0 and fraction >= found_fraction
        out[name] = {"pixels": pixels, "matched_fraction": fraction, "found": bool(hit)}
        visible += pixels > 0
        found += hit
    return {"part_recall": found / visible if visible else 1.0, "parts": out}


def false_contour_rate(pred, gt, region, *, max_dist=1.0) -> float:
    """Fraction of a region's pixels detected with no true contour pixel within ``max_dist``.

    Parameters
    ----------
    pred, gt : array_like of bool, shape (H, W)
        Detected and true contour pixels.
    region : array_like of bool, shape (H, W)
        Where to count, e.g. the textured ground of a street scene.
    max_dist : float, optional
        Pixels within this Euclidean distance of a true contour pixel are not false.

    Returns
    -------
    float
        In [0, 1]; 0.0 for an empty region.

    Examples
    --------
    >>> gt = np.zeros((4, 6), bool); gt[0, :] = True
    >>> pred = np.zeros_like(gt); pred[1, :] = True; pred[3, :3] = True
    >>> false_contour_rate(pred, gt, np.ones_like(gt))  # row 1 is within 1 px of row 0
    0.125
    """
    pred, gt = check_pair(pred, gt)
    region = check_edge_map(region, name="region")
    check_same_shape(region, name="region", like=gt, like_name="gt")
    max_dist = check_number(max_dist, name="max_dist", positive=True)
    count = int(region.sum())
    if count == 0:
        return 0.0
    far = ndimage.distance_transform_edt(~gt) > max_dist if gt.any() else np.ones(gt.shape, bool)
    return float((pred & far & region).sum() / count)


def part_orientation(part) -> str | None:
    """How a part's pixels run in the image: ``"horizontal"`` or ``"vertical"``.

    The direction of the principal axis of the pixels' coordinates: horizontal when it is
    within 45 degrees of the rows (ties too), vertical otherwise. A nosing seen from the
    front runs horizontally, a pole's side vertically, whatever the perspective does to
    them within those bounds.

    Parameters
    ----------
    part : array_like of bool, shape (H, W)
        The part's contour pixels.

    Returns
    -------
    str or None
        None for a part without a pixel in the frame.

    Examples
    --------
    >>> part = np.zeros((6, 6), bool); part[2, 1:5] = True
    >>> part_orientation(part), part_orientation(part.T)
    ('horizontal', 'vertical')
    """
    part = check_edge_map(part, name="part")
    rows, cols = np.nonzero(part)
    if rows.size == 0:
        return None
    spread = np.cov(np.stack([cols, rows]).astype(float)) if rows.size > 1 else np.zeros((2, 2))
    values, vectors = np.linalg.eigh(spread)
    dx, dy = np.abs(vectors[:, int(np.argmax(values))])
    return "horizontal" if dx >= dy else "vertical"


def _recall(found: list[bool]) -> float:
    return float(np.mean(found)) if found else float("nan")


def obstacle_scores(
    pred, gt, parts=None, ground=None, *, max_dist=1.0, found_fraction=FOUND_FRACTION
) -> dict:
    """The obstacle columns of a results row: what a navigation aid needs of one map.

    Parameters
    ----------
    pred, gt : array_like of bool, shape (H, W)
        Detected and true contour pixels.
    parts : mapping of str to array_like of bool, optional
        The scene's critical parts (:func:`part_scores`); None or empty for a scene
        without (a flat shape).
    ground : array_like of bool, shape (H, W), optional
        The walkable ground, where texture is taken for contour; None for none.
    max_dist, found_fraction : float, optional
        As for :func:`part_scores`.

    Returns
    -------
    dict of str to float
        ``part_recall`` (:func:`part_scores`), ``part_recall_horizontal`` and
        ``part_recall_vertical`` (the same over the visible parts of that
        :func:`part_orientation`; NaN when there is none), ``first_nosing_found`` (1.0 or
        0.0 for a scene whose :data:`FIRST_NOSING` part has a pixel in the frame, NaN
        otherwise: a nosing out of view is neither found nor missed) and
        ``ground_false_rate`` (:func:`false_contour_rate` on ``ground``); every one NaN
        without parts (``ground_false_rate`` without ground): not applicable, not zero.

    Examples
    --------
    >>> gt = np.zeros((6, 8), bool); gt[1, :] = True; gt[:, 6] = True
    >>> parts = {"nosing_1": gt & (np.arange(6)[:, None] == 1), "side": gt & (np.arange(8) == 6)}
    >>> scores = obstacle_scores(gt & (np.arange(6)[:, None] == 1), gt, parts)
    >>> scores["part_recall_horizontal"], scores["part_recall_vertical"], scores["first_nosing_found"]
    (1.0, 0.0, 1.0)
    """
    nan = float("nan")
    out = dict.fromkeys(
        (
            "part_recall",
            "part_recall_horizontal",
            "part_recall_vertical",
            "first_nosing_found",
            "ground_false_rate",
        ),
        nan,
    )
    if parts:
        scores = part_scores(pred, gt, parts, max_dist=max_dist, found_fraction=found_fraction)
        by_orientation = {name: [] for name in ORIENTATIONS}
        for name, part in parts.items():
            orientation = part_orientation(part)
            if orientation is not None:
                by_orientation[orientation].append(scores["parts"][name]["found"])
        out["part_recall"] = float(scores["part_recall"])
        out["part_recall_horizontal"] = _recall(by_orientation["horizontal"])
        out["part_recall_vertical"] = _recall(by_orientation["vertical"])
        first = scores["parts"].get(FIRST_NOSING)
        if first is not None and first["pixels"]:
            out["first_nosing_found"] = float(first["found"])
        if ground is not None:
            out["ground_false_rate"] = false_contour_rate(pred, gt, ground, max_dist=max_dist)
    return out
