"""The walking sequences of a profile: every method on every sequence, cached and parallel.

A profile's ``[[sequences]]`` (:class:`benchmarks.running.profiles.SequenceSpec`) expand into
:class:`SequenceCase` s: each sequence x degradation level x seed, in that order. One task
renders a case's frames (:func:`synthetic.walk.make_sequence`; rendering costs far more
than detecting, so a case is rendered once for all the methods) and scores every method
of the profile, with its profile parameters, by :func:`benchmarks.running.sequences.score_sequence`.
Tasks run on the task engine (:func:`benchmarks.running.engine.run_cached`), through the runner's
executor and cache, under a key derived from everything that determines them, so a rerun reuses them and the
tables are the same whatever the number of workers.

The run writes two tables beside ``results.csv`` (:func:`bench_common.results.write_results`,
their SHA-256 in ``metadata.json``), read back by
:func:`bench_common.results.sequences.read_sequences`, which holds their columns:
``sequences.csv``, one row per method, case and frame, and ``sequence_parts.csv``, one row
per method, case and part of the obstacle (``critical`` marks the obstacle's critical
part, :data:`benchmarks.running.sequences.CRITICAL_PARTS`).
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field

import numpy as np
import pandas as pd

from bench_common.results.rules import FLOODED_GROUND, FOUND_FRACTION
from bench_common.results.sequences import (
    FRAMES_TABLE,
    PARTS_TABLE,
    frame_table,
    lead_typed,
    part_table,
)
from benchmarks.running.cache_key import cache_key, check_worker, cpu_class
from benchmarks.running.cases import degradation_seed
from benchmarks.running.engine import CachedTask, detector_for, run_cached
from benchmarks.running.sequences import CRITICAL_PARTS, degrade_sequence, score_sequence

__all__ = [
    "SCORING",
    "SequenceCase",
    "SequenceTask",
    "build_sequence_cases",
    "execute_sequence_task",
    "labelled_tables",
    "render_sequence",
    "run_sequences",
]

FORMAT = 2  # 2: a critical part per obstacle, and the flood-aware part columns
#: How the tables are scored, in the words of metadata.json (``sequence_scoring``).
SCORING = {
    "found_fraction": FOUND_FRACTION,
    "found": "a part is found in a frame when at least found_fraction of its contour pixels "
    "are matched within max_dist by the one-to-one matching of the whole map",
    "kept": "kept_frame is the first frame from which the part is found in every later frame",
    "critical": "one part per obstacle, the edge a walker must find first: "
    + ", ".join(f"{part} of {obstacle}" for obstacle, part in CRITICAL_PARTS.items()),
    "unflooded": "the columns ending _unflooded count a part as not found in a frame whose "
    f"map takes more than {FLOODED_GROUND:g} of the walkable ground for contour",
    "flicker": "share of the detections of two consecutive frames that the known motion does "
    "not explain within max_dist (NaN on frame 0)",
    "distance": "metres from the camera to the obstacle's front, along the walk",
}


@dataclass(frozen=True)
class SequenceCase:
    """One walking sequence of the grid: what determines its frames."""

    obstacle: str
    frames: int
    fps: float
    seed: int
    size: tuple[int, int]
    degradation: str = "none"
    level: float = 0.0
    params: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["size"] = list(self.size)
        return d

    def degradation_seed(self) -> int:
        """Seed of the degradation's noise (each frame then draws its own from it)."""
        return degradation_seed(self.seed, self.degradation, stream=2)


def build_sequence_cases(profile) -> list[SequenceCase]:
    """Every sequence case of ``profile``: sequences x degradation levels x seeds."""
    return [
        SequenceCase(
            obstacle=spec.obstacle,
            frames=spec.frames,
            fps=spec.fps,
            seed=seed,
            size=spec.size,
            degradation=kind,
            level=float(level),
            params=dict(spec.params),
        )
        for spec in profile.sequences
        for kind, levels in spec.degradations
        for level in levels
        for seed in spec.seeds
    ]


def render_sequence(case: SequenceCase) -> list:
    """The frames of ``case``, degraded (level 0 of any kind is the clean walk)."""
    from synthetic.walk import make_sequence

    frames = make_sequence(
        case.obstacle,
        frames=case.frames,
        fps=case.fps,
        size=case.size,
        seed=case.seed,
        **case.params,
    )
    return degrade_sequence(frames, [(case.degradation, case.level)], seed=case.degradation_seed())


@dataclass(frozen=True)
class SequenceTask(CachedTask):
    """Every method of a profile on one sequence case."""

    case: SequenceCase
    methods: tuple  # ((name, label, params, fingerprint, cpu), ...)
    max_dist: float
    code_version: str
    found_fraction: float = FOUND_FRACTION

    def key(self) -> str:
        """The cache key: :func:`benchmarks.running.cache_key.cache_key` of this task."""
        return cache_key(
            code=self.code_version,
            params={
                "format": FORMAT,
                "kind": "sequence",
                "methods": [list(m[:3]) for m in self.methods],
                "max_dist": self.max_dist,
                "found_fraction": self.found_fraction,
            },
            model=json.dumps([m[3] for m in self.methods]),
            inputs=self.case.to_dict(),
            cpu=json.dumps([m[4] for m in self.methods]),
        )

    def compute(self) -> list[dict]:
        """:func:`execute_sequence_task`."""
        return execute_sequence_task(self)


def _json_safe(records: list[dict]) -> list[dict]:
    """Records with NaN and <NA> as None: cache entries are strict JSON."""
    return [
        {
            k: None
            if v is pd.NA or (isinstance(v, float) and math.isnan(v))
            else v.item()
            if isinstance(v, np.generic)
            else v
            for k, v in record.items()
        }
        for record in records
    ]


def execute_sequence_task(task: SequenceTask) -> list[dict]:
    """Render the task's sequence and score every method on it: one row per method,
    ``{"label", "frames": [records], "parts": [records]}``."""
    import cv2

    cv2.setNumThreads(1)
    frames = render_sequence(task.case)
    rows = []
    for name, label, params, fingerprint, cpu in task.methods:
        detector = detector_for(name, params, fingerprint=fingerprint)
        check_worker(detector, model=fingerprint, cpu=cpu)
        scores = score_sequence(
            detector,
            frames,
            fps=task.case.fps,
            max_dist=task.max_dist,
            found_fraction=task.found_fraction,
        )
        rows.append(
            {
                "label": label,
                "frames": _json_safe(scores.frames.to_dict("records")),
                "parts": _json_safe(scores.parts.to_dict("records")),
            }
        )
    return rows


def _lead(label: str, case: SequenceCase) -> dict:
    return {
        "method": label,
        "obstacle": case.obstacle,
        "seed": case.seed,
        "degradation": case.degradation,
        "level": case.level,
    }


def run_sequences(profile, *, executor, cache_dir, force, progress, counts, code):
    """Score every method of ``profile`` on its sequences.

    Parameters
    ----------
    profile : benchmarks.running.profiles.Profile
    executor, cache_dir, force, progress, counts
        As for :func:`benchmarks.running.engine.run_cached`.
    code : str
        :func:`benchmarks.running.cache_key.code_hash`.

    Returns
    -------
    dict of str to pandas.DataFrame
        ``{FRAMES_TABLE: per frame, PARTS_TABLE: per part}``, rows in grid order
        (case, then method in profile order, then frame or part).
    """
    methods = []
    for spec in profile.methods:
        params = dict(spec.params)
        detector = detector_for(spec.name, params)
        methods.append((spec.name, spec.label, params, detector.fingerprint(), cpu_class(detector)))
    cases = build_sequence_cases(profile)
    tasks = [
        SequenceTask(
            case=case, methods=tuple(methods), max_dist=profile.max_dist, code_version=code
        )
        for case in cases
    ]
    rows = run_cached(
        tasks,
        executor=executor,
        cache_dir=cache_dir,
        force=force,
        desc=f"{profile.name}: sequences",
        progress=progress,
        counts=counts,
    ).rows
    per_case = len(methods)
    frames, parts = [], []
    for i, row in enumerate(rows):
        lead = _lead(row["label"], cases[i // per_case])
        frames.extend({**lead, **record} for record in row["frames"])
        parts.extend({**lead, **record} for record in row["parts"])
    return {
        FRAMES_TABLE: lead_typed(frame_table, frames),
        PARTS_TABLE: lead_typed(part_table, parts),
    }


def labelled_tables(scores, lead: dict) -> dict[str, pd.DataFrame]:
    """The two tables of one method's :class:`~benchmarks.running.sequences.SequenceScores`, as the
    run writes them: ``lead`` (a value for each of
    :data:`~bench_common.results.sequences.LEAD_COLUMNS`) first."""
    return {
        FRAMES_TABLE: lead_typed(
            frame_table, [{**lead, **r} for r in scores.frames.to_dict("records")]
        ),
        PARTS_TABLE: lead_typed(
            part_table, [{**lead, **r} for r in scores.parts.to_dict("records")]
        ),
    }
