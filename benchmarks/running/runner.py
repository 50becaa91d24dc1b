"""The runner: profile -> cases -> (scene, detector) -> maps -> scores -> table on disk.

One runner serves every grid. :func:`run_profile` locks the output directory, removes the
temporaries a killed run left there, builds a profile's tasks (:class:`Task`, one
detector on one case: :mod:`benchmarks.running.tasks`), runs them on the task engine
(:mod:`benchmarks.running.engine`), which serves cached tasks from ``DIR/cache/`` (so an
interrupted sweep resumes where it stopped and ends with the same table as an
uninterrupted one), and writes the tables and ``metadata.json``.

Two protocols share the machinery:

``default``
    every method with its profile parameters on the evaluation seeds;
``tuned``
    the same rule for every method marked ``tune``: its detector gives the profile's
    ``tune_budget`` parameter settings (:meth:`baselines.Detector.tune_space`, its own
    first), each scored on the same tuning cases (the tuning seeds of the groups marked
    ``tune``); per scene group and per condition (clean, and each degradation level on
    its own) the setting with the highest mean tolerance F1 is chosen, ties to the first
    (:func:`choose_settings`: :mod:`benchmarks.running.tuning`), and the evaluation seeds
    of that group and condition are scored with it.
"""

from __future__ import annotations

import hashlib
import re
import time
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

import synthetic
from bench_common.lock import lock_directory
from bench_common.results import CASE_COLUMNS, RESULTS_FORMAT, metric_record, write_results
from bench_common.results.maps import MAPS_DIR
from bench_common.results.rules import FOUND_FRACTION
from benchmarks.running import provenance
from benchmarks.running.cache_key import code_hash, cpu_class
from benchmarks.running.cases import Case, SceneError, build_cases, degradation_spec
from benchmarks.running.engine import detector_for, forget_detectors, run_cached
from benchmarks.running.executor import Executor, LocalExecutor
from benchmarks.running.profiles import MethodSpec, Profile
from benchmarks.running.tasks import Task
from benchmarks.running.tuning import TUNING_RULE, choose_settings, condition, tuning_cases

__all__ = [
    "RunResult",
    "choose_settings",
    "run_profile",
]

#: How a part's orientation is decided, in the words of metadata.json.
ORIENTATION_RULE = (
    "in the image: horizontal when the principal axis of the part's contour pixels is "
    "within 45 degrees of the rows, vertical otherwise"
)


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


def _method_record(spec: MethodSpec) -> dict:
    """A method's entry of ``metadata.json``: its parameters and how they were chosen
    (``overrides``: what the profile sets otherwise than the defaults)."""
    detector = detector_for(spec.name, dict(spec.params))
    return {
        "method": spec.name,
        "params": detector.params,
        "description": detector.description,
        "defaults_chosen": detector.defaults_text(),
        "overrides": detector.overrides(),
        "tuned_on_ground_truth": bool(detector.ground_truth_note()),
    }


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
    maps_dir = str(out / MAPS_DIR) if save_maps else None
    own_executor = executor is None
    executor = executor or LocalExecutor()
    code = code_hash()
    started = time.perf_counter()
    try:
        eval_cases = build_cases(profile, role="eval")
        tune_cases = tuning_cases(profile)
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
        n_default = len(tasks)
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
            key = (spec.label, case.group, *condition(case.degradation, case.level))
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
    except SceneError as exc:  # the seed's draws: the load checked the rest
        if not any(cache_dir.iterdir()):  # nothing ran: leave --out as it was
            cache_dir.rmdir()
        group = exc.args[0]
        index = [g.group for g in profile.scenes].index(group)
        raise ValueError(
            f"Invalid profile {profile.source}: scenes[{index}] (group {group!r}): {exc}"
        ) from None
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
            for kind, *_ in (*group.degradations, *group.before, *group.after)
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
