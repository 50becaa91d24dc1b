"""The runner: profile -> cases -> (scene, detector) -> maps -> scores -> table on disk.

One runner serves every grid. Each (case, method) task is a pure function of its
description, so it can run in any process of any executor; it runs on the task engine
(:mod:`benchmarks.running.engine`), which stores its result in a cache under a key derived from
everything that determines it (case, method and parameters, protocol, metric settings,
code, model fingerprint and, for methods whose results depend on it, the CPU class:
:mod:`benchmarks.running.cache_key`), and builds each detector once per process. A rerun skips
cached tasks, so an interrupted sweep resumes where it stopped and ends with the same
table as an uninterrupted one.

Two protocols share the machinery:

``default``
    every method with its profile parameters on the evaluation seeds;
``tuned``
    the same rule for every method marked ``tune``: its detector gives the profile's
    ``tune_budget`` parameter settings (:meth:`baselines.Detector.tune_space`, its own
    first), each scored on the same tuning cases (the tuning seeds of the groups marked
    ``tune``); per scene group and per condition (clean, and each degradation level on
    its own) the setting with the highest mean tolerance F1 is chosen, ties to the first
    (:func:`choose_settings`), and the evaluation seeds of that group and condition are
    scored with it.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

import baselines
import synthetic
from bench_common.atomic import atomic_path
from bench_common.lock import lock_directory
from bench_common.results import (
    CASE_COLUMNS,
    RESULTS_FORMAT,
    TUNING_COLUMNS,
    metric_record,
    write_results,
)
from bench_common.results.rules import FOUND_FRACTION
from benchmarks.running import provenance
from benchmarks.running.cache_key import cache_key, check_worker, code_hash, cpu_class
from benchmarks.running.cases import Case, build_cases, degradation_spec, render_case
from benchmarks.running.engine import (
    CachedTask,
    detector_for,
    forget_detectors,
    run_cached,
    warm_up,
)
from benchmarks.running.executor import Executor, LocalExecutor
from benchmarks.running.profiles import MethodSpec, Profile

__all__ = [
    "RunResult",
    "Task",
    "choose_settings",
    "execute_task",
    "run_profile",
]

#: How a part's orientation is decided, in the words of metadata.json.
ORIENTATION_RULE = (
    "in the image: horizontal when the principal axis of the part's contour pixels is "
    "within 45 degrees of the rows, vertical otherwise"
)

#: How the tuned protocol chooses, in the words of metadata.json.
TUNING_RULE = (
    "per tuned method, scene group and condition (clean, or one degradation level): of "
    "the method's tune_budget settings (its own first), the one with the highest mean "
    "tolerance F1 over that group's tuning cases of that condition; ties to the first"
)


@dataclass(frozen=True)
class Task(CachedTask):
    """One detector on one case: scored (``kind="score"``) or swept (``"sweep"``)."""

    kind: str
    case: Case
    method: str
    label: str
    params: dict  # the profile's parameters of the method
    protocol: str
    max_dist: float
    code_version: str
    maps_dir: str | None = None
    fingerprint: str = ""
    grid: tuple = field(default_factory=tuple)  # a sweep's settings (dicts)
    cpu: str = ""  # benchmarks.running.cache_key.cpu_class of the detector
    setting: dict = field(default_factory=dict)  # a tuned score's setting, over params

    def key(self) -> str:
        """The cache key: :func:`benchmarks.running.cache_key.cache_key` of this task."""
        return cache_key(
            code=self.code_version,
            params={
                "format": RESULTS_FORMAT,
                "kind": self.kind,
                "method": self.method,
                "label": self.label,  # the rows carry it
                "params": self.params,
                "protocol": self.protocol,
                "max_dist": self.max_dist,
                "grid": list(self.grid),
                "setting": self.setting,
                "maps": self.maps_dir is not None,
            },
            model=self.fingerprint,
            inputs=self.case.to_dict(),
            cpu=self.cpu,
        )

    def compute(self) -> list[dict]:
        """:func:`execute_task`."""
        return execute_task(self)

    def reusable(self) -> bool:
        """Whether every map the task writes decodes (true for a task without maps): a
        cached task whose map is damaged or missing is run again, which rewrites it."""
        return self.maps_dir is None or all(map(_map_readable, _map_paths(self).values()))


#: This process's last rendered cases, by case: a case's methods are neighbouring tasks,
#: and an obstacle scene costs more to render than most detectors take on it.
_SCENES: dict[str, tuple] = {}
_SCENES_KEPT = 4


def _rendered(case: Case) -> tuple:
    """:func:`benchmarks.running.cases.render_case` of ``case``, from this process's last few."""
    key = json.dumps(case.to_dict(), sort_keys=True, default=str)
    if key not in _SCENES:
        if len(_SCENES) >= _SCENES_KEPT:
            del _SCENES[next(iter(_SCENES))]  # the oldest
        scene, image = render_case(case)
        image.setflags(write=False)  # shared by the case's methods, as scene.image is
        _SCENES[key] = (scene, image)
    return _SCENES[key]


def _case_fields(task: Task) -> dict:
    c = task.case
    return {
        "protocol": task.protocol,
        "group": c.group,
        "shape": c.shape,
        "sweep": c.sweep,
        "sweep_value": c.sweep_value,
        "degradation": c.degradation,
        "level": c.level,
        "seed": c.seed,
        "method": task.method,
        "label": task.label,
    }


def _map_paths(task: Task) -> dict[str, Path]:
    """The example maps of a task with maps: its case's image and truth (shared by the
    case's methods) and its method's contours, by name."""
    c = task.case
    folder = (
        Path(task.maps_dir)
        / c.group
        / (f"{c.shape}_{c.sweep}{c.sweep_value:g}_{c.degradation}{c.level:g}")
    )
    return {name: folder / f"{name}.png" for name in ("image", "truth", task.label)}


def _map_readable(path: Path) -> bool:
    from benchmarks.files.imageio import decode_image

    try:
        decode_image(path)
    except ValueError:  # missing, truncated or not a PNG
        return False
    return True


def _save_maps(task: Task, scene, image, edges) -> None:
    import cv2

    arrays = {
        "image": image,
        "truth": scene.contour.astype(np.uint8) * 255,
        task.label: edges.astype(np.uint8) * 255,
    }
    for name, path in _map_paths(task).items():
        if name != task.label and _map_readable(path):
            continue  # written by another method of the case
        ok, buf = cv2.imencode(".png", np.ascontiguousarray(arrays[name]))
        if ok:
            with atomic_path(path) as tmp:
                tmp.write_bytes(buf.tobytes())


def execute_task(task: Task) -> list[dict]:
    """Run one task and return its rows (one for "score", one per grid value for "sweep")."""
    import cv2

    from benchmarks import metrics

    cv2.setNumThreads(1)  # timings are single-threaded, whatever the executor
    scene, image = _rendered(task.case)
    detector = detector_for(
        task.method, task.params, fingerprint=task.fingerprint, setting=task.setting
    )
    check_worker(detector, model=task.fingerprint, cpu=task.cpu)
    base = _case_fields(task)
    if task.kind == "sweep":
        maps = detector.detect_sweep(image, task.grid)
        rows = []
        for index, (setting, edges) in enumerate(zip(task.grid, maps, strict=True)):
            scores = metrics.boundary_scores(edges, scene.contour, max_dist=task.max_dist)
            rows.append(
                {
                    **base,
                    "setting": index,
                    "params": json.dumps(setting, sort_keys=True),
                    "tol_precision": scores["precision"],
                    "tol_recall": scores["recall"],
                    "tol_f1": scores["f1"],
                }
            )
        return rows
    warm_up(detector, image)  # the timed call is a steady-state one
    start = time.perf_counter()
    edges = detector.detect(image)
    elapsed = time.perf_counter() - start
    scores = metrics.score_all(
        edges,
        scene.contour,
        image=image,
        geometry=scene.geometry,
        max_dist=task.max_dist,
        parts=getattr(scene, "parts", None),  # an obstacle scene's critical parts
        ground=getattr(scene, "ground", None),
    )
    if task.maps_dir is not None:
        _save_maps(task, scene, image, edges)
    return [{**base, **scores, "time_s": elapsed}]


# A temporary file of ``atomic_path``: "." + final name + "." + mkstemp's 8 random
# characters + the final name's suffix.
_TEMPORARY = re.compile(r"^\.(?P<name>.+(?P<suffix>\.[^.]+))\.[A-Za-z0-9_]{8}(?P=suffix)$")


def _remove_stale_temporaries(out: Path) -> None:
    """Delete the temporary files a killed run left in ``out`` (cache, tables, maps).

    They are never read as results (their names differ from the final ones), but
    would pile up over crashes. A user's own dotfiles do not match the pattern.
    """
    for path in out.rglob(".*"):
        if path.is_file() and _TEMPORARY.match(path.name):
            path.unlink(missing_ok=True)


@dataclass
class RunResult:
    """What a run wrote: the table, the tuning sweep and where they are."""

    table: pd.DataFrame
    tuning: pd.DataFrame
    metadata: dict
    out: Path


def _condition(degradation: str, level: float) -> tuple[str, float]:
    """A case's condition: ``("none", 0.0)`` for every clean case (level 0 of any kind
    is the clean image, see :func:`benchmarks.running.cases.render_case`), else its own."""
    return ("none", 0.0) if degradation == "none" or level == 0 else (degradation, float(level))


def _tuning_cases(profile: Profile) -> list[Case]:
    """The tuning cases, each clean scene once: the level-0 cases of every degradation
    are one case of condition "none" (the same image, tuned on once)."""
    cases, seen = [], set()
    for case in build_cases(profile, role="tune"):
        degradation, level = _condition(case.degradation, case.level)
        case = dataclasses.replace(case, degradation=degradation, level=level)
        key = json.dumps(case.to_dict(), sort_keys=True, default=str)
        if key not in seen:
            seen.add(key)
            cases.append(case)
    return cases


_CASE_KEYS = ["group", "shape", "sweep", "sweep_value", "degradation", "level", "seed"]


def _method_record(spec: MethodSpec) -> dict:
    """A method's entry of ``metadata.json``: its parameters and how they were chosen
    (``overrides``: what the profile sets otherwise than the defaults)."""
    detector = detector_for(spec.name, dict(spec.params))
    return {
        "method": spec.name,
        "params": detector.params,
        "description": baselines.describe()[spec.name],
        "defaults_chosen": detector.defaults_text(),
        "overrides": detector.overrides(),
        "tuned_on_ground_truth": bool(detector.ground_truth_note()),
    }


def choose_settings(tuning: pd.DataFrame, budget: int) -> dict[str, dict]:
    """The tuned setting of every method per scene group and condition.

    Parameters
    ----------
    tuning : pandas.DataFrame
        ``tuning.csv``'s rows: the case columns, ``label`` and :data:`TUNING_COLUMNS`,
        one row per (case, method, setting).
    budget : int
        The number of settings every method was given.

    Returns
    -------
    dict
        Per label: ``budget`` and ``chosen``, one record per (group, condition) in the
        order of the rows: ``group``, ``degradation``, ``level`` (``"none"``, 0 for
        clean), ``setting`` (index), ``params``, ``mean_tol_f1`` (its mean tolerance F1
        over the cases), ``own_tol_f1`` (the same for setting 0, the method's own) and
        ``cases``. The rule is :data:`TUNING_RULE`.

    Raises
    ------
    ValueError
        ``budget`` not an integer >= 1; a table without rows or without a column of
        :data:`TUNING_COLUMNS`, ``label`` or the case columns; a case whose settings are
        not exactly 0 (the method's own) to ``budget - 1``; or methods tuned on different
        cases.
    """
    from bench_common.checks import check_int

    budget = check_int(budget, name="budget")
    if not isinstance(tuning, pd.DataFrame) or tuning.empty:
        raise ValueError(f"Invalid tuning table. Should have rows. Got: {tuning!r}")
    missing = [c for c in ["label", *_CASE_KEYS, *TUNING_COLUMNS] if c not in tuning.columns]
    if missing:
        raise ValueError(
            f"Invalid tuning table. Should have the columns {', '.join(missing)}. "
            f"Got the columns: {', '.join(map(str, tuning.columns))}"
        )
    tuning = tuning.copy()
    conditions = [_condition(d, lv) for d, lv in zip(tuning["degradation"], tuning["level"])]
    tuning["degradation"] = [d for d, _ in conditions]
    tuning["level"] = [lv for _, lv in conditions]
    chosen, cases = {}, {}
    for label, frame in tuning.groupby("label", sort=False):
        counts = frame.groupby(_CASE_KEYS, sort=False)["setting"].nunique()
        if (counts != budget).any() or len(frame) != budget * len(counts):
            raise ValueError(
                f"Invalid tuning table. Every case of {label!r} should have {budget} "
                f"distinct settings. Got: {sorted(set(counts))} (rows {len(frame)})"
            )
        settings = set(frame["setting"].tolist())
        if settings != set(range(budget)):
            raise ValueError(
                f"Invalid tuning table. The settings of {label!r} should be 0 (its own) to "
                f"{budget - 1}. Got: {sorted(settings, key=str)}"
            )
        cases[label] = set(counts.index)
        records = []
        for (group, degradation, level), rows in frame.groupby(
            ["group", "degradation", "level"], sort=False
        ):
            means = rows.groupby("setting", sort=True)["tol_f1"].mean()
            best = int(means.idxmax())  # the first maximum: ties go to the first setting
            records.append(
                {
                    "group": group,
                    "degradation": degradation,
                    "level": float(level),
                    "setting": best,
                    "params": json.loads(rows.loc[rows["setting"] == best, "params"].iloc[0]),
                    "mean_tol_f1": float(means.loc[best]),
                    "own_tol_f1": float(means.iloc[0]),
                    "cases": int(rows["seed"].size // budget),
                }
            )
        chosen[label] = {"budget": budget, "chosen": records}
    reference = next(iter(cases.values()), set())
    for label, own in cases.items():
        if own != reference:
            raise ValueError(
                f"Invalid tuning table: {label!r} was tuned on other cases than "
                f"{next(iter(cases))!r} ({len(own ^ reference)} differ); every tuned method "
                "must be tuned on the same cases"
            )
    return chosen


def _tasks(profile: Profile, cases, methods, *, protocol, kind, code, maps_dir, setting_for=None):
    """One task per (case, method); ``setting_for(spec, case)`` gives a tuned score's
    setting, and a sweep's settings are the method's tuning space."""
    tasks = []
    for case in cases:
        for spec in methods:
            params = dict(spec.params)
            detector = detector_for(spec.name, params)
            tasks.append(
                Task(
                    kind=kind,
                    case=case,
                    method=spec.name,
                    label=spec.label,
                    params=params,
                    protocol=protocol,
                    max_dist=profile.max_dist,
                    code_version=code,
                    maps_dir=maps_dir
                    if case.seed == profile.seeds[0] and kind == "score"
                    else None,
                    fingerprint=detector.fingerprint(),
                    grid=tuple(detector.tune_space(profile.tune_budget) if kind == "sweep" else ()),
                    cpu=cpu_class(detector),
                    setting={} if setting_for is None else setting_for(spec, case),
                )
            )
    return tasks


def run_profile(
    profile: Profile,
    out,
    *,
    executor: Executor | None = None,
    force: bool = False,
    progress: bool = True,
    save_maps: bool = True,
) -> RunResult:
    """Run every case of ``profile`` and write the results into ``out``.

    Writes ``results.csv`` (and ``results.parquet`` with pyarrow), ``tuning.csv``,
    ``metadata.json`` (provenance, profile, metric directions and units, tuned
    values, the scene generators' parameters, each degradation's unit and range),
    ``sequences.csv`` and ``sequence_parts.csv`` when it has walking sequences
    (:mod:`benchmarks.running.sequence_runner`), example contour maps under ``maps/`` and,
    for a profile with an ``[optimizers]`` section, ``optimizers.json``
    (:mod:`benchmarks.studies.optimizer_comparison`, reused when unchanged), each atomically. The rows are
    in grid order and identical whatever the executor and worker count, except the
    ``time_s`` column (wall time of ``detect``).

    Raises
    ------
    ValueError
        A method marked ``tune`` has nothing to tune (before anything is created), or
        another process is running into ``out`` (:func:`bench_common.lock.lock_directory`:
        refused at once, rather than both runs computing every task).
    """
    # This process builds each method's detector once for the run, fresh (a model file
    # may have changed since it built them): their fingerprints, CPU classes and tuning
    # spaces key the tasks, and a worker in this process reuses them.
    forget_detectors()
    for spec in profile.methods:
        if spec.tune and not detector_for(spec.name, dict(spec.params)).tunable:
            raise ValueError(f"Method {spec.label!r} has tune = true but nothing to tune.")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    with lock_directory(out, name="out"):
        # Only under the lock: another run's temporaries are not stale, they are in use.
        _remove_stale_temporaries(out)
        return _run_locked(
            profile, out, executor=executor, force=force, progress=progress, save_maps=save_maps
        )


def _run_locked(profile: Profile, out: Path, *, executor, force, progress, save_maps) -> RunResult:
    from benchmarks import metrics

    cache_dir = out / "cache"
    cache_dir.mkdir(exist_ok=True)
    counts = {"total": 0, "cached": 0, "computed": 0}
    maps_dir = str(out / "maps") if save_maps else None
    own_executor = executor is None
    executor = executor or LocalExecutor()
    code = code_hash()
    started = time.perf_counter()
    try:
        eval_cases = build_cases(profile, role="eval")
        tune_cases = _tuning_cases(profile)
        tuned_methods = [m for m in profile.methods if m.tune]

        tasks = _tasks(
            profile,
            eval_cases,
            profile.methods,
            protocol="default",
            kind="score",
            code=code,
            maps_dir=maps_dir,
        )
        sweep_tasks = _tasks(
            profile,
            tune_cases,
            tuned_methods,
            protocol="tuned",
            kind="sweep",
            code=code,
            maps_dir=None,
        )
        rows = run_cached(
            tasks + sweep_tasks,
            executor=executor,
            cache_dir=cache_dir,
            force=force,
            desc=f"{profile.name}: default + tuning",
            progress=progress,
            counts=counts,
        ).rows
        n_default = sum(1 for _ in tasks)
        default_rows = rows[:n_default]
        tuning = pd.DataFrame(rows[n_default:])
        chosen = choose_settings(tuning, profile.tune_budget) if len(tuning) else {}
        index = {
            (label, r["group"], r["degradation"], r["level"]): r["setting"]
            for label, t in chosen.items()
            for r in t["chosen"]
        }
        spaces = {task.label: task.grid for task in sweep_tasks}

        def tuned_setting(spec: MethodSpec, case: Case) -> dict:
            key = (spec.label, case.group, *_condition(case.degradation, case.level))
            return spaces[spec.label][index[key]]

        tuned_groups = {g.group for g in profile.scenes if g.tune}
        tuned_cases = [c for c in eval_cases if c.group in tuned_groups]
        tuned_tasks = _tasks(
            profile,
            tuned_cases,
            tuned_methods,
            protocol="tuned",
            kind="score",
            code=code,
            maps_dir=None,
            setting_for=tuned_setting,
        )
        tuned_rows = run_cached(
            tuned_tasks,
            executor=executor,
            cache_dir=cache_dir,
            force=force,
            desc=f"{profile.name}: tuned",
            progress=progress,
            counts=counts,
        ).rows
        sequences = None
        if profile.sequences:
            from benchmarks.running.sequence_runner import run_sequences

            sequences = run_sequences(
                profile,
                executor=executor,
                cache_dir=cache_dir,
                force=force,
                progress=progress,
                counts=counts,
                code=code,
            )
    finally:
        if own_executor:
            executor.close()
    if profile.optimizers is not None:  # before metadata.json, which marks a complete run
        from benchmarks.studies.optimizer_comparison import run_comparison

        run_comparison(
            profile.optimizers, size=profile.size, out=out, force=force, progress=progress
        )

    table = pd.DataFrame(default_rows + tuned_rows)
    metric_names = [c for c in table.columns if c not in CASE_COLUMNS and c != "time_s"]
    metadata = {
        "format": RESULTS_FORMAT,
        "profile": profile.to_dict(),
        "profile_sha256": hashlib.sha256(profile.text.encode()).hexdigest(),
        "provenance": provenance.collect(
            executor=type(executor).__name__,
            workers=executor.workers,
            models={
                m.label: detector_for(m.name, dict(m.params)).fingerprint() for m in profile.methods
            },
        ),
        "methods": {m.label: _method_record(m) for m in profile.methods},
        "tuned": chosen,
        "tuning": {
            "budget": profile.tune_budget,
            "seeds": list(profile.tuning_seeds),
            "groups": [g.group for g in profile.scenes if g.tune],
            "methods": [m.label for m in tuned_methods],
            "rule": TUNING_RULE,
        },
        # What a report needs to label the degradation axes, so it never imports synthetic.
        "degradations": {
            kind: degradation_spec(kind)
            for group in profile.scenes
            for kind, _ in group.degradations
            if kind != "none"
        },
        # The generators' own parameters, so that a report describes the scenes from them.
        "scenes": {
            g.group: synthetic.describe_scenes(g.shapes, size=profile.size, contour=g.contour)
            for g in profile.scenes
        },
        # How the obstacle columns decide "found" and "orientation".
        "parts": {"found_fraction": FOUND_FRACTION, "orientation": ORIENTATION_RULE},
        "metrics": {
            name: metric_record(
                higher_is_better=metrics.get_metric(name).higher_is_better,
                unit=metrics.get_metric(name).unit,
                description=metrics.get_metric(name).description,
                bounds=metrics.get_metric(name).bounds,
            )
            for name in metric_names
        },
        "time_s": metric_record(
            higher_is_better=False,
            unit="s",
            description=(
                "wall time of one detect() call, single-threaded, after an untimed first "
                "call of that detector at that size in the worker"
            ),
            bounds=None,
        ),
        # Tasks of this invocation: those found in the cache were not recomputed.
        "tasks": counts,
        "elapsed_s": round(time.perf_counter() - started, 3),
    }
    if sequences is not None:  # how the sequence tables were scored, for the report
        from benchmarks.running.sequence_runner import SCORING

        metadata["sequence_scoring"] = SCORING
    metadata = write_results(out, table, tuning, metadata, sequences=sequences)
    return RunResult(table=table, tuning=tuning, metadata=metadata, out=out)
