"""Temporal stability of contour maps over a sequence whose motion is known.

Between two frames of a walk the camera moves, so contours move too. The motion of every
pixel is known exactly in a synthetic sequence (:func:`synthetic.walk.motion`): a
detection of the previous frame is expected where its world point projects in the
current one. **Flicker** counts what the motion does not explain: previous detections
whose expected position has no detection within ``max_dist`` (they vanished) and current
detections with no expected previous detection within ``max_dist`` (they appeared), over
the detections of both frames whose counterpart in the other frame can be known.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.spatial import cKDTree

from bench_common.checks import check_number
from benchmarks.metrics._checks import check_pair

__all__ = ["first_kept", "flicker", "seen_before"]


def seen_before(motion) -> np.ndarray:
    """The pixels of the current frame whose point the previous frame showed, known.

    A current pixel is seen before when a point of the previous frame with a known motion
    lands in it (rounded to the nearest pixel centre). The motion is sampled every half
    pixel, bilinearly between pixel centres (NaN next to an unknown pixel), so a view that
    expands by less than 2 times between frames leaves no gaps.

    Parameters
    ----------
    motion : ndarray of float, shape (H, W, 2)
        As for :func:`flicker`.

    Returns
    -------
    ndarray of bool, shape (H, W)
    """
    h, w = motion.shape[:2]
    samples = [
        motion,
        (motion[:, :-1] + motion[:, 1:]) / 2,
        (motion[:-1] + motion[1:]) / 2,
        (motion[:-1, :-1] + motion[:-1, 1:] + motion[1:, :-1] + motion[1:, 1:]) / 4,
    ]
    landed = np.concatenate([sample.reshape(-1, 2) for sample in samples])
    landed = np.rint(landed[np.isfinite(landed).all(axis=1)])
    inside = (landed[:, 0] >= 0) & (landed[:, 0] < w) & (landed[:, 1] >= 0) & (landed[:, 1] < h)
    cols, rows = landed[inside].astype(np.intp).T
    out = np.zeros((h, w), bool)
    out[rows, cols] = True
    return out


def flicker(previous, current, motion, *, max_dist=1.0) -> float:
    """Share of the detections of two consecutive frames that the motion does not explain.

    Only detections whose counterpart in the other frame can be known are counted, the
    same rule both ways: a previous detection whose point is unknown (the sky) or leaves
    the frame, and a current detection whose point the previous frame did not show with a
    known motion (the sky, or what comes into view; :func:`seen_before`), are left out.
    Each counted detection is matched against every detection of the other frame.

    Parameters
    ----------
    previous, current : array_like of bool, shape (H, W)
        Contour maps of two consecutive frames.
    motion : array_like of float, shape (H, W, 2)
        Where each pixel of the previous frame is in the current one, as ``(x, y)`` =
        (column, row); NaN where it is unknown (the sky).
    max_dist : float, optional
        Tolerance in pixels (inclusive).

    Returns
    -------
    float
        ``(vanished + appeared) / (counted previous + counted current detections)`` in
        [0, 1]; 0.0 when none is counted.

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
    h, w = previous.shape
    expected = motion[previous]
    expected = expected[np.isfinite(expected).all(axis=1)]
    landing = np.rint(expected)
    stays = (landing[:, 0] >= 0) & (landing[:, 0] < w) & (landing[:, 1] >= 0) & (landing[:, 1] < h)
    found = np.argwhere(current & seen_before(motion))[:, ::-1].astype(np.float64)  # (x, y)
    every_found = np.argwhere(current)[:, ::-1].astype(np.float64)
    counted = expected[stays]
    total = len(counted) + len(found)
    if total == 0:
        return 0.0
    vanished = _unmatched(counted, every_found, max_dist)
    appeared = _unmatched(found, expected, max_dist)
    return float((vanished + appeared) / total)


def _unmatched(points: np.ndarray, others: np.ndarray, max_dist: float) -> int:
    if len(points) == 0 or len(others) == 0:
        return len(points)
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
