"""Temporal stability of contour maps over a sequence whose motion is known.

Between two frames of a walk the camera moves, so contours move too. The motion of every
pixel is known exactly in a synthetic sequence (:func:`synthetic.walk.motion`): a
detection of the previous frame is expected where its world point projects in the
current one. **Flicker** counts what the motion does not explain: previous detections
whose expected position has no detection within ``max_dist`` (they vanished) and current
detections with no expected previous detection within ``max_dist`` (they appeared), over
the detections of both frames.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

from bench_common.checks import check_number

from ._checks import check_pair

__all__ = ["first_kept", "flicker"]


def flicker(previous, current, motion, *, max_dist=1.0) -> float:
    """Share of the detections of two consecutive frames that the motion does not explain.

    Parameters
    ----------
    previous, current : array_like of bool, shape (H, W)
        Contour maps of two consecutive frames.
    motion : array_like of float, shape (H, W, 2)
        Where each pixel of the previous frame is in the current one, as ``(x, y)`` =
        (column, row); NaN where it is unknown (the sky), and those detections are left out.
    max_dist : float, optional
        Tolerance in pixels (inclusive).

    Returns
    -------
    float
        ``(vanished + appeared) / (previous detections + current detections)`` in [0, 1];
        0.0 when neither frame has a detection.

    Examples
    --------
    >>> previous = np.zeros((4, 6), bool); previous[1, :] = True
    >>> rows, cols = np.mgrid[0:4, 0:6].astype(float)
    >>> down_one = np.stack([cols, rows + 1], axis=-1)  # everything moved one row down
    >>> flicker(previous, np.roll(previous, 1, axis=0), down_one)
    0.0
    >>> flicker(previous, previous, down_one, max_dist=0.5)  # stayed put: all unexplained
    1.0
    """
    previous, current = check_pair(previous, current, gt_name="current")
    motion = np.asarray(motion, dtype=np.float64)
    if motion.shape != (*previous.shape, 2):
        raise ValueError(
            f"Invalid motion. Should have shape {(*previous.shape, 2)}. Got: {motion.shape}"
        )
    max_dist = check_number(max_dist, name="max_dist", positive=True)
    expected = motion[previous]
    expected = expected[np.isfinite(expected).all(axis=1)]
    found = np.argwhere(current)[:, ::-1].astype(np.float64)  # (x, y)
    total = len(expected) + len(found)
    if total == 0:
        return 0.0
    vanished = len(expected) if len(found) == 0 else _unmatched(expected, found, max_dist)
    appeared = len(found) if len(expected) == 0 else _unmatched(found, expected, max_dist)
    return float((vanished + appeared) / total)


def _unmatched(points: np.ndarray, others: np.ndarray, max_dist: float) -> int:
    distance, _ = cKDTree(others).query(points, k=1, distance_upper_bound=max_dist + 1e-9)
    return int(np.count_nonzero(~np.isfinite(distance)))


def first_kept(found: Sequence[bool]) -> int | None:
    """The first frame from which a part is found in every later frame, or None.

    Examples
    --------
    >>> first_kept([False, True, False, True, True])
    3
    >>> first_kept([True, False]) is None
    True
    """
    flags = [bool(f) for f in found]
    if not flags or not flags[-1]:
        return None
    k = len(flags)
    while k > 0 and flags[k - 1]:
        k -= 1
    return k
