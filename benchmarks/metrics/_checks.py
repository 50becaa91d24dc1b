"""Input validation shared by every metric: one set of rules, one wording of errors."""

from __future__ import annotations

import numpy as np

__all__ = ["check_edge_map", "check_pair", "check_same_shape"]


def check_edge_map(array, *, name: str) -> np.ndarray:
    """Return ``array`` as a 2-D bool ndarray; it must be bool or numeric holding only 0 and 1."""
    arr = np.asarray(array)
    if arr.ndim != 2:
        raise ValueError(
            f"Invalid {name}. Should be a 2-D array. Got: {arr.ndim}-D array of shape {arr.shape}"
        )
    if arr.size == 0:
        raise ValueError(f"Invalid {name}. Should be a non-empty array. Got: shape {arr.shape}")
    if arr.dtype == np.bool_:
        return arr
    if not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise ValueError(f"Invalid {name} dtype. Should be bool or numeric 0/1. Got: {arr.dtype}")
    # NaN fails both comparisons, so it is rejected here too.
    if not ((arr == 0) | (arr == 1)).all():
        raise ValueError(f"Invalid {name}. Should hold only 0 and 1 (or be bool).")
    return arr == 1


def check_same_shape(arr: np.ndarray, *, name: str, like: np.ndarray, like_name: str) -> None:
    if arr.shape != like.shape:
        raise ValueError(
            f"Invalid {name}. Should have the same shape as {like_name} {like.shape}. "
            f"Got: {arr.shape}"
        )


def check_pair(pred, gt, *, gt_name: str = "gt") -> tuple[np.ndarray, np.ndarray]:
    """Validate a prediction and a ground truth edge map of the same shape."""
    pred = check_edge_map(pred, name="pred")
    gt = check_edge_map(gt, name=gt_name)
    check_same_shape(gt, name=gt_name, like=pred, like_name="pred")
    return pred, gt
