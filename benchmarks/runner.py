"""The runner: profile -> cases -> (scene, detector) -> maps -> scores -> table on disk.

One runner serves every grid. Each (case, method) task is a pure function of its
description, so it can run in any process of any executor; its result is stored in a
cache under a key derived from everything that determines it (case, method and
parameters, protocol, metric settings, code, model fingerprint and, for methods whose
results depend on it, the CPU class: :mod:`benchmarks.cache_key`), written atomically.
A rerun skips cached tasks, so an interrupted sweep resumes where it stopped and ends
with the same table as an uninterrupted one.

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
import io
import json
import re
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm.auto import tqdm

import baselines
import synthetic
from bench_common.atomic import atomic_path, atomic_write_csv, atomic_write_json
from bench_common.lock import lock_directory

from . import provenance
from .cache_key import cache_key, check_worker, code_hash, cpu_class
from .cases import Case, build_cases, degradation_spec, render_case
from .executor import Executor, LocalExecutor
from .metrics.parts import FOUND_FRACTION
from .profiles import MethodSpec, Profile

__all__ = [
    "CASE_COLUMNS",
    "RunResult",
    "Task",
    "choose_settings",
    "detector_for",
    "execute_task",
    "read_side_table",
    "run_cached",
    "run_profile",
]

CASE_COLUMNS = [
    "protocol",
    "group",
    "shape",
    "sweep",
    "sweep_value",
    "degradation",
    "level",
    "seed",
    "method",
    "label",
]
RESULTS_FORMAT = 1

#: The columns of ``tuning.csv`` after the case columns: the setting's index in the
#: method's tuning space, its parameters (JSON) and its scores on the case.
TUNING_COLUMNS = ["setting", "params", "tol_precision", "tol_recall", "tol_f1"]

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
class Task:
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
    cpu: str = ""  # benchmarks.cache_key.cpu_class of the detector
    setting: dict = field(default_factory=dict)  # a tuned score's setting, over params

    def key(self) -> str:
        """The cache key: :func:`benchmarks.cache_key.cache_key` of this task."""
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


# Per-process caches: a detector is built (and an ONNX session opened) once per process.
_DETECTORS: dict[str, baselines.Detector] = {}


#: (detector, image shape) pairs this process has already run once, see execute_task.
_WARMED: set[tuple[int, tuple]] = set()

#: This process's last rendered cases, by case: a case's methods are neighbouring tasks,
#: and an obstacle scene costs more to render than most detectors take on it.
_SCENES: dict[str, tuple] = {}
_SCENES_KEPT = 4


def _rendered(case: Case) -> tuple:
    """:func:`benchmarks.cases.render_case` of ``case``, from this process's last few."""
    key = json.dumps(case.to_dict(), sort_keys=True, default=str)
    if key not in _SCENES:
        if len(_SCENES) >= _SCENES_KEPT:
            del _SCENES[next(iter(_SCENES))]  # the oldest
        scene, image = render_case(case)
        image.setflags(write=False)  # shared by the case's methods, as scene.image is
        _SCENES[key] = (scene, image)
    return _SCENES[key]


def detector_for(
    method: str, params: dict, *, fingerprint: str | None = None, setting: dict | None = None
) -> baselines.Detector:
    """This process's detector for ``method`` and ``params``, with ``setting`` over them.

    One whose fingerprint is not ``fingerprint`` (a task's) is built anew: its model
    file changed since this process built it. A setting's detector derives from the
    one of ``params`` (:meth:`baselines.Detector.with_params`: a model shares its session).
    """
    key = json.dumps([method, params, setting or {}], sort_keys=True, default=str)
    detector = _DETECTORS.get(key)
    if detector is None or fingerprint not in (None, detector.fingerprint()):
        if detector is not None:
            _WARMED.difference_update({w for w in _WARMED if w[0] == id(detector)})
        if setting:
            base = detector_for(method, params, fingerprint=fingerprint)
            detector = _DETECTORS[key] = base.with_params(setting)
        else:
            detector = _DETECTORS[key] = baselines.get(method, **params)
    return detector


def _forget_detectors() -> None:
    """Drop this process's detectors, so that a run keys its tasks on fresh fingerprints."""
    _DETECTORS.clear()
    _WARMED.clear()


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
    from .imageio import decode_image

    try:
        decode_image(path)
    except ValueError:  # missing, truncated or not a PNG
        return False
    return True


def _maps_intact(task: Task) -> bool:
    """Whether every map a task writes decodes (always true for a task without maps): a
    cached task whose map is damaged or missing is run again, which rewrites it."""
    return task.maps_dir is None or all(map(_map_readable, _map_paths(task).values()))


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

    from . import metrics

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
    warm_key = (id(detector), image.shape)  # detectors live as long as the process
    if warm_key not in _WARMED:
        # A detector's first call in a process pays one-time costs (lazy imports, caches,
        # first allocations; 3-5x a later call for CSM and Sobel) that are not the
        # method's: run it once untimed, so every timed call is a steady-state one.
        detector.detect(image)
        _WARMED.add(warm_key)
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


def _write_entry(path: Path, rows: list[dict]) -> None:
    # JSON objects are written with sorted keys: the column order is kept beside them,
    # so that a table assembled from cached rows has the columns of a fresh one. JSON
    # has no NaN (a metric that does not apply, e.g. part recall of a flat shape): null.
    columns = list(rows[0]) if rows else []
    rows = [
        {k: None if isinstance(v, float) and np.isnan(v) else v for k, v in row.items()}
        for row in rows
    ]
    atomic_write_json(path, {"columns": columns, "rows": rows})


def _read_entry(path: Path) -> list[dict]:
    entry = json.loads(path.read_text())
    columns = entry["columns"]
    nan = float("nan")
    return [
        {name: nan if row[name] is None else row[name] for name in columns} for row in entry["rows"]
    ]


def run_cached(
    tasks,
    *,
    executor: Executor,
    cache_dir: Path,
    force: bool,
    desc: str,
    progress,
    counts: dict,
    work=execute_task,
    intact=_maps_intact,
):
    """Rows of every task, in task order, computing only those not cached (by ``work``,
    which returns a task's rows; the walking sequences have their own). A cached entry
    is reused only when ``intact(task)`` (by default: the maps it saved are all there).

    Adds the number of tasks, cached and computed to ``counts``.
    """
    results: list[list[dict] | None] = [None] * len(tasks)
    paths = [cache_dir / f"{task.key()}.json" for task in tasks]  # one hash per task
    todo: list[int] = []
    for i, path in enumerate(paths):
        if not force and path.is_file() and intact(tasks[i]):
            try:
                results[i] = _read_entry(path)
                continue
            except (ValueError, KeyError, TypeError):
                pass  # unreadable entry: recompute it
        todo.append(i)
    bar = tqdm(
        total=len(tasks),
        initial=len(tasks) - len(todo),
        desc=desc,
        unit="task",
        disable=not progress,
        dynamic_ncols=True,
    )
    try:
        for j, rows in executor.imap_unordered(work, [tasks[i] for i in todo]):
            i = todo[j]
            _write_entry(paths[i], rows)
            results[i] = rows
            bar.update(1)
    except KeyboardInterrupt:
        # Counted on disk: an entry whose rename the Ctrl-C waited for is cached even
        # though the interrupt came before its rows were counted here.
        done = sum(path.is_file() for path in paths)
        bar.close()
        raise RunInterrupted(done, len(tasks)) from None
    bar.close()
    counts["total"] += len(tasks)
    counts["computed"] += len(todo)
    counts["cached"] += len(tasks) - len(todo)
    return [row for rows in results for row in rows]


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


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during a run: how much finished (it is cached) and how much there was."""

    def __init__(self, done: int, total: int):
        super().__init__(f"{done}/{total} tasks finished")
        self.done, self.total = done, total


@dataclass
class RunResult:
    """What a run wrote: the table, the tuning sweep and where they are."""

    table: pd.DataFrame
    tuning: pd.DataFrame
    metadata: dict
    out: Path


def _condition(degradation: str, level: float) -> tuple[str, float]:
    """A case's condition: ``("none", 0.0)`` for every clean case (level 0 of any kind
    is the clean image, see :func:`benchmarks.cases.render_case`), else its own."""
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
    (:mod:`benchmarks.sequence_runner`), example contour maps under ``maps/`` and,
    for a profile with an ``[optimizers]`` section, ``optimizers.json``
    (:mod:`benchmarks.optimizer_comparison`, reused when unchanged), each atomically. The rows are
    in grid order and identical whatever the executor and worker count, except the
    ``time_s`` column (wall time of ``detect``).

    Raises
    ------
    ValueError
        A method marked ``tune`` has nothing to tune (before anything is created), or
        another process is running into ``out`` (:func:`bench_common.lock.lock_directory`:
        refused at once, rather than both runs computing every task).
    """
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
    from . import metrics

    cache_dir = out / "cache"
    cache_dir.mkdir(exist_ok=True)
    counts = {"total": 0, "cached": 0, "computed": 0}
    maps_dir = str(out / "maps") if save_maps else None
    own_executor = executor is None
    executor = executor or LocalExecutor()
    code = code_hash()
    _forget_detectors()  # a model file may have changed since this process built them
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
        )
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
        )
        sequences = None
        if profile.sequences:
            from .sequence_runner import run_sequences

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
        from .optimizer_comparison import run_comparison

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
            name: {
                "higher_is_better": metrics.get_metric(name).higher_is_better,
                "unit": metrics.get_metric(name).unit,
                "description": metrics.get_metric(name).description,
            }
            for name in metric_names
        },
        "time_s": {
            "higher_is_better": False,
            "unit": "s",
            "description": (
                "wall time of one detect() call, single-threaded, after an untimed first "
                "call of that detector at that size in the worker"
            ),
        },
        # Tasks of this invocation: those found in the cache were not recomputed.
        "tasks": counts,
        "elapsed_s": round(time.perf_counter() - started, 3),
    }
    if sequences is not None:  # how the sequence tables were scored, for the report
        from .sequence_runner import SCORING

        metadata["sequence_scoring"] = SCORING
    metadata = write_results(out, table, tuning, metadata, sequences=sequences)
    return RunResult(table=table, tuning=tuning, metadata=metadata, out=out)


def write_results(
    out: Path,
    table: pd.DataFrame,
    tuning: pd.DataFrame,
    metadata: dict,
    *,
    sequences=None,
) -> dict:
    """Write the results files atomically (metadata last: its presence marks a complete run).

    Returns the metadata written: ``metadata`` with ``rows``, ``results_sha256`` and
    ``tuning_sha256``, the row count of ``results.csv`` and the SHA-256 of both tables,
    by which :func:`read_results` knows they are the ones the run wrote, whole. Each
    table of ``sequences`` (:func:`benchmarks.sequence_runner.run_sequences`: name ->
    table) is written as ``<name>.csv``, its SHA-256 recorded as ``<name>_sha256``
    (:func:`read_side_table` reads it).
    """
    results = atomic_write_csv(out / "results.csv", table)
    tuning_file = atomic_write_csv(out / "tuning.csv", tuning)
    metadata = {
        **metadata,
        "rows": len(table),
        "results_sha256": hashlib.sha256(results.read_bytes()).hexdigest(),
        "tuning_sha256": hashlib.sha256(tuning_file.read_bytes()).hexdigest(),
    }
    for name, side in (sequences or {}).items():
        side_file = atomic_write_csv(out / f"{name}.csv", side)
        metadata[f"{name}_sha256"] = hashlib.sha256(side_file.read_bytes()).hexdigest()
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        pass
    else:
        # Through a file object: pyarrow refuses a file name that is not valid UTF-8.
        with atomic_path(out / "results.parquet") as tmp, open(tmp, "wb") as fh:
            table.to_parquet(fh, index=False)
    atomic_write_json(out / "metadata.json", metadata)
    return metadata


# The keys of metadata.json a report reads, with the types it needs: a dict is an object
# whose listed keys are checked when present ("*": every value), [t] an array of t,
# (t, t) an array of exactly two; float is any number. Other keys are not checked.
_METADATA_TYPES = {
    "rows": int,
    "results_sha256": str,
    "tuning_sha256": str,
    "sequences_sha256": str,
    "sequence_parts_sha256": str,
    "elapsed_s": float,
    "profile": {
        "size": (int, int),
        "max_dist": float,
        "methods": [{"name": str, "label": str}],
        "scenes": [{"shapes": [str], "degradations": {"*": list}}],
    },
    "provenance": {"git": {"commit": str}, "models": dict, "packages": dict},
    "methods": {"*": {"method": str, "params": dict}},
    "tuned": {
        "*": {
            "budget": int,
            "chosen": [
                {
                    "group": str,
                    "degradation": str,
                    "level": float,
                    "setting": int,
                    "params": dict,
                    "mean_tol_f1": float,
                }
            ],
        }
    },
    "tuning": {"budget": int, "seeds": [int], "groups": [str], "methods": [str]},
    "degradations": {"*": {"unit": str}},
    "scenes": {
        "*": {
            "size": (int, int),
            "contour": {"name": str, "definition": str},
            "shapes": {"*": {"description": str, "gray_levels": {"*": float}, "drawn": dict}},
        }
    },
}
_TYPE_NAMES = {int: "an integer", float: "a number", str: "a string", list: "an array"}


def _check_types(value, spec, key: str, path: Path) -> None:
    """A ValueError naming ``path`` and ``key`` unless ``value`` has the type of ``spec``."""
    if isinstance(spec, dict) or spec is dict:
        expected, ok = "an object", isinstance(value, dict)
    elif isinstance(spec, list):
        expected, ok = "an array", isinstance(value, list)
    elif isinstance(spec, tuple):
        expected = f"an array of {len(spec)}"
        ok = isinstance(value, list) and len(value) == len(spec)
    else:
        expected = _TYPE_NAMES[spec]
        kinds = (int, float) if spec is float else spec
        ok = isinstance(value, kinds) and not isinstance(value, bool)
    if not ok:
        where = f"key {key!r}" if key else "the top level"
        raise ValueError(
            f"Invalid metadata.json {str(path)!r}: {where} should be {expected}. Got: {value!r}"
        )
    if isinstance(spec, dict):
        for name, sub in spec.items():
            for child in value if name == "*" else [name] if name in value else []:
                _check_types(value[child], sub, f"{key}.{child}" if key else child, path)
    elif isinstance(spec, (list, tuple)):
        for i, item in enumerate(value):
            sub = spec[0] if isinstance(spec, list) else spec[i]
            _check_types(item, sub, f"{key}[{i}]", path)


def _read_metadata(path: Path) -> dict:
    try:
        metadata = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise ValueError(
            f"Invalid metadata.json {str(path)!r}: not UTF-8 text: {exc.reason} at byte {exc.start}"
        ) from None
    except json.JSONDecodeError as exc:
        raise ValueError(
            f"Invalid metadata.json {str(path)!r}: not valid JSON: {exc.msg} at line "
            f"{exc.lineno}, column {exc.colno}"
        ) from None
    _check_types(metadata, _METADATA_TYPES, "", path)
    if "rows" not in metadata:
        raise ValueError(
            f"Invalid metadata.json {str(path)!r}: missing key 'rows' (the row count of "
            "results.csv, which every csm-bench run records)"
        )
    return metadata


def _read_csv(path: Path, data: bytes) -> pd.DataFrame:
    try:
        return pd.read_csv(io.BytesIO(data))
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ValueError(
            f"Invalid {path.name} {str(path)!r}: not a readable CSV table: {exc}"
        ) from None


def _table_bytes(path: Path) -> bytes:
    """The bytes of a table a run wrote, or a ValueError naming it and how to rewrite it."""
    try:
        return path.read_bytes()
    except OSError as exc:
        problem = "missing" if isinstance(exc, FileNotFoundError) else exc.strerror or str(exc)
        raise ValueError(
            f"Invalid results directory {str(path.parent)!r}: {path.name} is {problem} "
            f"({str(path)!r}); rerun `csm-bench run` into this directory (with the same "
            "profile) to rewrite it from its cache"
        ) from None


def read_results(out) -> tuple[pd.DataFrame, pd.DataFrame, dict]:
    """Load ``results.csv``, ``tuning.csv`` and ``metadata.json`` from a results directory.

    ``results.csv`` must have the row count and the SHA-256 that ``metadata.json``
    records. A directory written before the hash was recorded is read with a
    ``UserWarning``, its table checked by the row count alone.

    Raises
    ------
    ValueError
        No ``metadata.json``; ``metadata.json`` not JSON, or a key of the wrong type
        (the message names the file and the key); ``results.csv`` or ``tuning.csv``
        missing or unreadable (the message names the file and how to rewrite it), not a
        CSV table, or not the table the run wrote (truncated, edited or from another run).
    """
    out = Path(out)
    meta_path = out / "metadata.json"
    if not meta_path.is_file():
        raise ValueError(f"Not a results directory (no metadata.json): {str(out)!r}")
    metadata = _read_metadata(meta_path)
    results_path = out / "results.csv"
    data = _table_bytes(results_path)  # hashed and parsed once: both see the same bytes
    table = _read_csv(results_path, data)
    if len(table) != metadata["rows"]:
        raise ValueError(
            f"Invalid results.csv {str(results_path)!r}: {len(table)} rows, but metadata.json "
            f"records {metadata['rows']}: the table is truncated or was edited; rerun "
            "`csm-bench run` into this directory to rewrite it from its cache"
        )
    recorded = metadata.get("results_sha256")
    if recorded is None:
        warnings.warn(
            f"{str(meta_path)!r} records no results_sha256 (written by an older csm-bench): "
            "results.csv is checked by its row count only",
            UserWarning,
            stacklevel=2,
        )
    else:
        _check_digest(results_path, data, recorded)
    tuning_path = out / "tuning.csv"
    tuning_data = _table_bytes(tuning_path)
    if "tuning_sha256" in metadata:  # recorded since the tuning table is checked too
        _check_digest(tuning_path, tuning_data, metadata["tuning_sha256"])
    tuning = _read_csv(tuning_path, tuning_data) if len(tuning_data) > 1 else pd.DataFrame()
    return table, tuning, metadata


def read_side_table(out, name: str) -> pd.DataFrame | None:
    """A table a run wrote beside ``results.csv`` (``sequences.csv``: ``name="sequences"``), checked
    against the SHA-256 ``metadata.json`` records for it (``<name>_sha256``).

    Returns None when the metadata records none (the run had nothing to write there; a
    file without a record is another run's and is not read).

    Raises
    ------
    ValueError
        No ``metadata.json``, the file missing although recorded, not a CSV table, or not
        the one the run wrote.
    """
    out = Path(out)
    meta_path = out / "metadata.json"
    if not meta_path.is_file():
        raise ValueError(f"Not a results directory (no metadata.json): {str(out)!r}")
    recorded = _read_metadata(meta_path).get(f"{name}_sha256")
    if recorded is None:
        return None
    path = out / f"{name}.csv"
    if not path.is_file():
        raise ValueError(
            f"Missing {path.name} {str(path)!r}: metadata.json records it; rerun `csm-bench "
            "run` into this directory to rewrite it from its cache"
        )
    data = path.read_bytes()
    _check_digest(path, data, recorded)
    return _read_csv(path, data)


def _check_digest(path: Path, data: bytes, recorded: str) -> None:
    """A ValueError naming ``path`` unless ``data`` (its bytes) has the recorded SHA-256."""
    if hashlib.sha256(data).hexdigest() != recorded:
        raise ValueError(
            f"Invalid {path.name} {str(path)!r}: its SHA-256 differs from the one "
            "metadata.json records: it was changed after the run; rerun `csm-bench run` into "
            "this directory to rewrite it from its cache"
        )
