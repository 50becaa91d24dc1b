"""Pixel-exact scores of an edge map against the true contour (the paper's Table 1)."""

from __future__ import annotations

import numpy as np

from benchmarks.metrics._checks import check_pair
from benchmarks.metrics._counts import f1_from, iou_from, precision_recall

__all__ = ["pixel_scores"]


def pixel_scores(pred, gt) -> dict[str, float]:
    """Precision, recall, F1, IoU and accuracy of the edge pixel sets, pixel for pixel.

    Parameters
    ----------
    pred : array_like of bool, shape (H, W)
        Detected edge pixels (bool, or numeric holding only 0 and 1).
    gt : array_like of bool, shape (H, W)
        True contour pixels, same shape as ``pred``.

    Returns
    -------
    dict of str to float
        ``precision`` = TP / |pred|, ``recall`` = TP / |gt|, ``f1`` their harmonic mean,
        ``iou`` = |pred & gt| / |pred | gt| and ``accuracy`` = (TP + TN) / (H * W),
        as plain Python floats.

    Raises
    ------
    ValueError
        If an input is not a non-empty 2-D 0/1 array, or the shapes differ.

    Notes
    -----
    A predicted pixel counts only if it is exactly on a true pixel; see
    :func:`benchmarks.metrics.boundary_scores` for a distance tolerance. Empty sets follow
    the conventions table of :mod:`benchmarks.metrics`: both empty gives 1.0 everywhere,
    exactly one empty gives 0.0 for precision, recall, F1 and IoU. Accuracy is dominated
    by the background on sparse edge maps, which is why the paper's accuracies are
    close to 1.

    Examples
    --------
    >>> import numpy as np
    >>> pred = np.array([[1, 1, 0, 0]], dtype=bool)
    >>> gt = np.array([[0, 1, 1, 0]], dtype=bool)
    >>> pixel_scores(pred, gt)
    {'precision': 0.5, 'recall': 0.5, 'f1': 0.5, 'iou': 0.3333333333333333, 'accuracy': 0.5}
    """
    pred, gt = check_pair(pred, gt)
    n_pred = int(np.count_nonzero(pred))
    n_gt = int(np.count_nonzero(gt))
    tp = int(np.count_nonzero(pred & gt))
    union = n_pred + n_gt - tp
    precision, recall = precision_recall(tp, n_pred, n_gt)
    return {
        "precision": precision,
        "recall": recall,
        "f1": f1_from(precision, recall),
        "iou": iou_from(tp, union),
        "accuracy": float((pred.size - union + tp) / pred.size),
    }
