"""Scores of a detector over a walking sequence: per frame, and per critical part.

A walking sequence (:func:`synthetic.walk.make_sequence`) is a list of street scenes, one
per frame, each with exact ground truth. :func:`score_sequence` runs a detector on every
frame and gives two tables:

* per frame (:data:`~bench_common.results.sequences.FRAME_COLUMNS`): the tolerance
  precision, recall and F1 of the whole contour (:func:`benchmarks.metrics.boundary_scores`),
  the part recall (:func:`benchmarks.metrics.parts.part_scores`), the flicker against the previous frame
  (:func:`benchmarks.metrics.temporal.flicker`, through the known motion,
  :func:`synthetic.walk.motion`; NaN on frame 0) and the false contour rate on the
  textured ground (:func:`benchmarks.metrics.parts.false_contour_rate`);
* per part (:data:`~bench_common.results.sequences.PART_COLUMNS`): the first frame where
  the part is found, the first frame from which it is found in every later frame
  (:func:`benchmarks.metrics.temporal.first_kept`), and the camera's distance to the
  obstacle at those frames; ``<NA>`` and NaN when it never is. The same four again with
  the ``_unflooded`` suffix count a part as not found in a frame whose map floods the
  ground (:mod:`bench_common.results.rules`). The tables' columns and dtypes are the
  results layer's (:mod:`bench_common.results.sequences`), which reads them back.

The truth of a frame is a :class:`FrameTruth`, built from the scenes
(:func:`sequence_truth`) or read back from the files of ``csm-bench generate --sequence``
(:func:`benchmarks.files.sequence_files.read_sequence`); :func:`score_maps` scores contour maps
against it, so a video's maps (``csm-bench stream --truth``) and a detector's maps of the
scenes are scored by the same code.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from bench_common.checks import check_number
from bench_common.results.rules import FOUND_FRACTION, flooded
from bench_common.results.sequences import UNFLOODED, frame_table, part_table

__all__ = [
    "FrameTruth",
    "SequenceScores",
    "CRITICAL_PARTS",
    "critical_part",
    "degrade_frames",
    "degrade_sequence",
    "iter_truth",
    "score_maps",
    "score_sequence",
    "sequence_truth",
]

#: Each obstacle's critical part: the edge a blind walker must find first, the one that
#: trips or stops them. Stairs: the first step's nosing (the edge the foot meets, up or
#: down); curb: its top edge (the step up, and the line of the road's end); pole and
#: bollard: the base, where a cane or a foot meets the post; door in a wall: the leaf's
#: left edge (a door is found by its opening edge; with a lateral offset of 0 either edge
#: would do, and one part keeps one distance per walk); pillar: its near edge.
CRITICAL_PARTS = {
    "stairs_up": "nosing_1",
    "stairs_down": "nosing_1",
    "curb": "curb_edge",
    "pole": "base",
    "bollard": "base",
    "wall_door": "leaf_left",
    "pillar": "near_edge",
}


def critical_part(obstacle: str, part: str) -> bool:
    """Whether ``part`` of ``obstacle`` is its critical part (:data:`CRITICAL_PARTS`).

    Examples
    --------
    >>> critical_part("stairs_down", "nosing_1"), critical_part("stairs_up", "nosing_2")
    (True, False)
    >>> critical_part("curb", "curb_edge"), critical_part("pole", "left_side")
    (True, False)
    """
    return CRITICAL_PARTS.get(obstacle) == part


@dataclass(frozen=True, eq=False)
class FrameTruth:
    """The ground truth of one frame of a sequence.

    Attributes
    ----------
    obstacle : str
        The obstacle's shape name.
    contour, ground : ndarray of bool, shape (H, W)
        The true contour, and the textured walking surfaces.
    parts : mapping of str to ndarray of bool
        Each critical part's contour pixels, nearest first.
    time_s, distance_m : float
        The frame's time, and the camera's distance to the obstacle's front.
    motion : ndarray of float64, shape (H, W, 2), or None
        Where each pixel of the previous frame is in this one (:func:`synthetic.walk.motion`);
        None for frame 0.
    """

    obstacle: str
    contour: np.ndarray
    ground: np.ndarray
    parts: Mapping
    time_s: float
    distance_m: float
    motion: np.ndarray | None


@dataclass(frozen=True, eq=False)
class SequenceScores:
    """The two tables of a scored sequence: ``frames``
    (:data:`~bench_common.results.sequences.FRAME_COLUMNS`) and ``parts``
    (:data:`~bench_common.results.sequences.PART_COLUMNS`)."""

    frames: pd.DataFrame
    parts: pd.DataFrame


def degrade_sequence(frames: Sequence, steps, *, seed=0) -> list:
    """Every frame of a sequence degraded by ``steps`` (:func:`synthetic.degrade_scene`).

    Frame ``k``'s noise has its own seed, drawn from ``SeedSequence([seed, k])``, so that
    noise does not repeat from frame to frame; the truth is unchanged. No steps (or only
    level-0 ones, the clean image) give the frames themselves. A step is a ``(kind, level)``
    pair or a ``(kind, level, options)`` triple, as in :func:`synthetic.apply_degradations`.

    Examples
    --------
    >>> from synthetic.walk import make_sequence
    >>> frames = make_sequence("pole", frames=2, size=(24, 32), antialias=1)
    >>> noisy = degrade_sequence(frames, [("gaussian_noise", 10)], seed=3)
    >>> [f.degradations for f in noisy], bool((noisy[0].image != frames[0].image).any())
    ([(('gaussian_noise', 10.0),), (('gaussian_noise', 10.0),)], True)
    """
    return list(degrade_frames(frames, steps, seed=seed))


def degrade_frames(frames: Iterable, steps, *, seed=0) -> Iterator:
    """The frames of :func:`degrade_sequence`, degraded one at a time as they are asked for.

    Frame ``k`` gets the noise it gets in :func:`degrade_sequence` (its seed depends only on
    ``seed`` and ``k``), so a walk degraded while it is rendered (``frames`` an iterator,
    :func:`synthetic.walk.iter_sequence`) is the same walk, held one frame at a time.

    Parameters
    ----------
    frames : iterable of synthetic.street.StreetScene
        The frames, clean.
    steps : sequence of (str, float) or (str, float, mapping)
        As for :func:`degrade_sequence` (checked at once); ``"none"`` and level-0 steps are
        left out.
    seed : int, optional
        An integer >= 0 (checked at once).

    Returns
    -------
    iterator of synthetic.street.StreetScene
        Each frame degraded, in order; the frames themselves when no step is left.

    Raises
    ------
    ValueError
        For a bad step or seed, at the call.
    """
    import synthetic
    from synthetic.checks import check_seed

    seed = check_seed(seed)
    if isinstance(steps, str | bytes) or not hasattr(steps, "__iter__"):
        synthetic.check_steps(steps)  # raises, naming the value
    steps = synthetic.check_steps([step for step in steps if not _is_clean_step(step)])
    if not steps:
        return iter(frames)
    return _degraded(frames, steps, seed)


def _is_clean_step(step) -> bool:
    # "none", or a level 0: no change to the image (check_steps knows no kind "none").
    return isinstance(step, tuple | list) and len(step) > 1 and (step[0] == "none" or step[1] == 0)


def _degraded(frames: Iterable, steps: list, seed: int) -> Iterator:
    import synthetic

    for k, frame in enumerate(frames):
        frame_seed = int(np.random.SeedSequence([seed, k]).generate_state(1)[0])
        yield synthetic.degrade_scene(frame, steps, seed=frame_seed)


def sequence_truth(frames: Sequence, *, fps: float = 30.0) -> list[FrameTruth]:
    """The truth of every frame of a walking sequence.

    Parameters
    ----------
    frames : sequence of synthetic.street.StreetScene
        The frames of :func:`synthetic.walk.make_sequence`, clean or degraded
        (:func:`synthetic.degrade_scene`), each with its world points.
    fps : float, optional
        Frames per second: frame ``k`` is at ``k / fps`` seconds.

    Returns
    -------
    list of FrameTruth

    Raises
    ------
    ValueError
        No frames, a frame that is not a street scene with world points, frames of
        different sizes or obstacles, or a bad ``fps``.
    """
    if not isinstance(frames, Sequence) or isinstance(frames, str) or not frames:
        raise ValueError(f"Invalid frames. Should be a non-empty list of scenes. Got: {frames!r}")
    return [truth for _, truth in iter_truth(frames, fps=fps)]


def iter_truth(frames: Iterable, *, fps: float = 30.0) -> Iterator[tuple]:
    """Each frame of a walking sequence with its truth, one frame at a time.

    Only the previous frame (its world points give the motion into the next) and frame
    0's truth (each next truth is checked against it) are kept, so a walk rendered as it
    is read (:func:`synthetic.walk.iter_sequence`) is held a frame or two at a time. The
    truths are those of :func:`sequence_truth`.

    Parameters
    ----------
    frames : iterable of synthetic.street.StreetScene
        As for :func:`sequence_truth`.
    fps : float, optional
        Frames per second (checked at once).

    Returns
    -------
    iterator of (StreetScene, FrameTruth)
        Each frame and its truth, in order.

    Raises
    ------
    ValueError
        As :func:`sequence_truth`, when the iterator reaches the frame at fault (an empty
        ``frames`` gives an empty iterator).
    """
    return _truths(frames, _check_fps(fps))


def _truths(frames: Iterable, fps: float) -> Iterator[tuple]:
    from synthetic.pinhole import Camera
    from synthetic.walk import distance_ahead, motion

    previous = first = None
    for k, frame in enumerate(frames):
        _check_scene(k, frame)
        flow = None
        if previous is not None:
            flow = motion(previous, Camera(**frame.params["camera"]))
        truth = FrameTruth(
            obstacle=frame.shape,
            contour=frame.contour,
            ground=frame.ground,
            parts=frame.parts,
            time_s=k / fps,
            distance_m=distance_ahead(frame),
            motion=flow,
        )
        first = truth if first is None else first
        _check_frame_truth(k, truth, first)
        yield frame, truth
        previous = frame


def _check_scene(k: int, frame) -> None:
    from synthetic.street import StreetScene

    if not isinstance(frame, StreetScene) or frame.points is None:
        raise ValueError(
            f"Invalid frames[{k}]. Should be a synthetic.street.StreetScene with world "
            f"points (synthetic.walk.make_sequence). Got: {type(frame).__name__}"
        )


def _check_fps(fps) -> float:
    fps = check_number(fps, name="fps", positive=True)
    if not 1.0 <= fps <= 1000.0:
        raise ValueError(f"Invalid fps. Should be a number in [1, 1000]. Got: {fps!r}")
    return fps


def _check_frame_truth(k: int, frame: FrameTruth, first: FrameTruth) -> None:
    """Frame ``k``'s truth against frame 0's: the same obstacle, size and parts, and a
    motion field from frame 1 on."""
    if frame.contour.shape != first.contour.shape or frame.obstacle != first.obstacle:
        raise ValueError(
            f"Invalid frames[{k}]. Should show {first.obstacle!r} at "
            f"{first.contour.shape}, as frame 0. Got: {frame.obstacle!r} at "
            f"{frame.contour.shape}"
        )
    if list(frame.parts) != list(first.parts):
        raise ValueError(
            f"Invalid frames[{k}]. Should have the parts of frame 0 {list(first.parts)}. "
            f"Got: {list(frame.parts)}"
        )
    if (frame.motion is None) != (k == 0):
        raise ValueError(f"Invalid frames[{k}]. Should have a motion field from frame 1 on.")


def score_maps(
    maps: Iterable, truth: Sequence[FrameTruth], *, max_dist=1.0, found_fraction=FOUND_FRACTION
) -> SequenceScores:
    """Score one contour map per frame against the truth of a sequence.

    Parameters
    ----------
    maps : iterable of array_like of bool, shape (H, W)
        The detected contours, frame by frame (read lazily: a generator of detections
        keeps only two maps in memory).
    truth : sequence of FrameTruth
        :func:`sequence_truth`, or read from files
        (:func:`benchmarks.files.sequence_files.read_sequence`). Frame ``k`` is taken once,
        when map ``k`` is scored (and frame 0 once more first), so a truth that reads its
        frames as they are asked for is held a frame at a time; each is checked against
        frame 0 then.
    max_dist : float, optional
        Matching tolerance in pixels, for every score.
    found_fraction : float, optional
        Share of a part's pixels that must be matched for it to be found, in (0, 1].

    Returns
    -------
    SequenceScores

    Raises
    ------
    ValueError
        As many maps as frames are needed; bad maps, tolerance or fraction.
    """
    from benchmarks import metrics
    from benchmarks.metrics.parts import false_contour_rate, part_scores
    from benchmarks.metrics.temporal import first_kept, flicker

    if not isinstance(truth, Sequence) or not truth:
        raise ValueError(f"Invalid truth. Should be a non-empty list of FrameTruth. Got: {truth!r}")
    first = truth[0]
    rows, found = [], {name: [] for name in first.parts}
    usable = []  # per frame: its map does not flood the ground
    previous = None
    count = 0
    for k, edges in enumerate(maps):
        if k >= len(truth):
            raise ValueError(f"Invalid maps. Should be {len(truth)}, one per frame. Got: more")
        frame = truth[k]
        _check_frame_truth(k, frame, first)
        edges = np.asarray(edges)
        boundary = metrics.boundary_scores(edges, frame.contour, max_dist=max_dist)
        parts = part_scores(
            edges, frame.contour, frame.parts, max_dist=max_dist, found_fraction=found_fraction
        )
        for name, score in parts["parts"].items():
            found[name].append(score["found"])
        ground_rate = false_contour_rate(edges, frame.contour, frame.ground, max_dist=max_dist)
        usable.append(not bool(flooded(ground_rate)))
        rows.append(
            {
                "frame": k,
                "time_s": frame.time_s,
                "distance_m": frame.distance_m,
                "tol_precision": boundary["precision"],
                "tol_recall": boundary["recall"],
                "tol_f1": boundary["f1"],
                "part_recall": parts["part_recall"],
                "flicker": np.nan
                if previous is None
                else flicker(previous, edges, frame.motion, max_dist=max_dist),
                "ground_false_rate": ground_rate,
            }
        )
        previous = edges.astype(bool)
        count += 1
    if count != len(truth):
        raise ValueError(f"Invalid maps. Should be {len(truth)}, one per frame. Got: {count}")
    distances = [row["distance_m"] for row in rows]

    def when(flags, suffix: str) -> dict:
        first = next((k for k, hit in enumerate(flags) if hit), None)
        kept = first_kept(flags)
        return {
            "found_frame" + suffix: pd.NA if first is None else first,
            "kept_frame" + suffix: pd.NA if kept is None else kept,
            "found_distance_m" + suffix: np.nan if first is None else distances[first],
            "kept_distance_m" + suffix: np.nan if kept is None else distances[kept],
        }

    part_rows = [
        {
            "part": name,
            "critical": critical_part(first.obstacle, name),
            **when(flags, ""),
            **when([hit and ok for hit, ok in zip(flags, usable, strict=True)], UNFLOODED),
        }
        for name, flags in found.items()
    ]
    return SequenceScores(frames=frame_table(rows), parts=part_table(part_rows))


def score_sequence(
    detector, frames, *, fps=30.0, max_dist=1.0, found_fraction=FOUND_FRACTION
) -> SequenceScores:
    """Run a detector on every frame of a walking sequence and score it.

    Parameters
    ----------
    detector : baselines.Detector
        Any object whose ``detect(image)`` returns a boolean contour map.
    frames : sequence of synthetic.street.StreetScene
        The frames (:func:`synthetic.walk.make_sequence`), clean or degraded; the
        detector sees each frame's ``image``.
    fps : float, optional
        Frames per second of the sequence.
    max_dist : float, optional
        Matching tolerance in pixels.
    found_fraction : float, optional
        Share of a part's pixels that must be matched for it to be found.

    Returns
    -------
    SequenceScores
        ``frames``: one row per frame
        (:data:`~bench_common.results.sequences.FRAME_COLUMNS`); ``parts``: one row per
        part of the obstacle, nearest first
        (:data:`~bench_common.results.sequences.PART_COLUMNS`).

    Raises
    ------
    ValueError
        For frames that are not a walking sequence, a detector without ``detect``, or bad
        options.

    Examples
    --------
    >>> from synthetic.walk import make_sequence
    >>> class Truth:  # a detector that returns the true contour of each frame
    ...     def __init__(self, frames): self.maps = iter(f.contour for f in frames)
    ...     def detect(self, image): return next(self.maps)
    >>> frames = make_sequence("curb", frames=3, size=(48, 64), antialias=1)
    >>> scores = score_sequence(Truth(frames), frames)
    >>> scores.frames["tol_f1"].tolist(), int(scores.parts["found_frame"][0])
    ([1.0, 1.0, 1.0], 0)
    """
    if not callable(getattr(detector, "detect", None)):
        raise ValueError(
            f"Invalid detector. Should have a detect(image) method. Got: {type(detector).__name__}"
        )
    truth = sequence_truth(frames, fps=fps)
    maps = (detector.detect(frame.image) for frame in frames)
    return score_maps(maps, truth, max_dist=max_dist, found_fraction=found_fraction)
