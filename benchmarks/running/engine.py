"""The task engine: one cache and one detector lifecycle for everything a run computes.

Every result csm-bench computes is a :class:`CachedTask`: a detector on a synthetic case
(:class:`benchmarks.running.tasks.Task`), every method on a walking sequence
(:class:`benchmarks.running.sequence_runner.SequenceTask`) or a method or a prediction file on a
BSDS image (:class:`benchmarks.bsds.runner.BsdsTask`). A task knows its cache key
(:func:`benchmarks.running.cache_key.cache_key` of the code, every parameter, the model's
fingerprint, the input and the CPU class) and computes its rows, JSON-serialisable
dicts, in whatever process an executor runs it. :func:`run_cached` runs a list of tasks
and keeps each one's rows in ``<cache_dir>/<key>.json``:

- an entry records its key, the column order and the rows (NaN as null); it is written
  atomically (:func:`bench_common.atomic.atomic_write_json`) as soon as its task ends;
- an entry is served only when the key it records is the task's and the task allows it
  (:meth:`CachedTask.reusable`: the maps it saved are intact); an unreadable, damaged or
  foreign entry is computed again and overwritten;
- Ctrl-C raises :class:`RunInterrupted`, which counts the entries on disk (what a rerun
  reuses).

Detectors live as long as the process (:func:`detector_for`): a process builds a method
with given parameters once and reuses it for every task, building it again only for a
task keyed on another fingerprint (its model file changed since). A run's parent builds
each of its methods once too, after :func:`forget_detectors` (so that a model file
changed since an earlier run is read again): the keys need its fingerprint, CPU class
and tuning space, and a worker in the parent's process (one local worker) reuses it.
"""

from __future__ import annotations

import json
from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from bench_common.atomic import atomic_write_json
from benchmarks.running.executor import Executor

__all__ = [
    "CachedRows",
    "CachedTask",
    "RunInterrupted",
    "detector_for",
    "forget_detectors",
    "run_cached",
    "warm_up",
]


class CachedTask(ABC):
    """One cached computation: its key, its rows, and whether a cached entry may serve."""

    @abstractmethod
    def key(self) -> str:
        """The cache key: :func:`benchmarks.running.cache_key.cache_key` of everything that
        determines the rows."""

    @abstractmethod
    def compute(self) -> list[dict]:
        """The rows: JSON-serialisable dicts with the same keys (NaN allowed at the top
        level). Called in a worker process: the task must be picklable."""

    def reusable(self) -> bool:
        """Whether a cached entry may be served; False computes it again (by default
        always True; a task that writes files beside its entry checks them)."""
        return True


class RunInterrupted(KeyboardInterrupt):
    """Ctrl-C during a run: how much finished (it is cached) and how much there was."""

    def __init__(self, done: int, total: int):
        super().__init__(f"{done}/{total} tasks finished")
        self.done, self.total = done, total


@dataclass
class CachedRows:
    """What :func:`run_cached` returns: each task's rows, and whether they were cached."""

    per_task: list[list[dict]]
    cached: list[bool]

    @property
    def rows(self) -> list[dict]:
        """Every row, in task order."""
        return [row for rows in self.per_task for row in rows]


def _compute(task: CachedTask) -> list[dict]:
    # Module-level, so that process pools can pickle it.
    return task.compute()


def _write_entry(path: Path, key: str, rows: list[dict]) -> None:
    # JSON objects are written with sorted keys: the column order is kept beside them,
    # so that rows read back have the columns of fresh ones. JSON has no NaN (a metric
    # that does not apply, e.g. part recall of a flat shape): null.
    columns = list(rows[0]) if rows else []
    rows = [
        {k: None if isinstance(v, float) and np.isnan(v) else v for k, v in row.items()}
        for row in rows
    ]
    atomic_write_json(path, {"key": key, "columns": columns, "rows": rows})


def _read_entry(path: Path, key: str) -> list[dict] | None:
    """The rows of the entry at ``path`` if it is whole and records ``key``, else None."""
    try:
        entry = json.loads(path.read_text(encoding="utf-8"))
        if entry["key"] != key:
            return None
        columns, nan = entry["columns"], float("nan")
        return [
            {name: nan if row[name] is None else row[name] for name in columns}
            for row in entry["rows"]
        ]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        return None  # missing, truncated, not an entry of this format


def run_cached(
    tasks,
    *,
    executor: Executor,
    cache_dir: Path | None,
    force: bool = False,
    progress: bool = False,
    desc: str = "",
    unit: str = "task",
    counts: dict | None = None,
) -> CachedRows:
    """Each task's rows, computing on ``executor`` only those not in the cache.

    Parameters
    ----------
    tasks : sequence of CachedTask
    executor : benchmarks.running.executor.Executor
        Where the tasks to compute run.
    cache_dir : Path or None
        The entries' folder (created); None computes every task and stores nothing.
    force : bool, optional
        Compute every task again, overwriting its entry.
    progress : bool, optional
        Show a progress bar (``desc``, in ``unit``) on stderr.
    desc, unit : str, optional
        The bar's label and unit.
    counts : dict, optional
        Its ``"total"``, ``"cached"`` and ``"computed"`` grow by this call's.

    Returns
    -------
    CachedRows

    Raises
    ------
    RunInterrupted
        On Ctrl-C: every entry written so far stays, for a rerun to reuse.
    """
    tasks = list(tasks)
    paths = None
    per_task: list[list[dict] | None] = [None] * len(tasks)
    if cache_dir is not None:
        cache_dir = Path(cache_dir)
        cache_dir.mkdir(parents=True, exist_ok=True)
        keys = [task.key() for task in tasks]  # one hash per task
        paths = [cache_dir / f"{key}.json" for key in keys]
        if not force:
            for i, task in enumerate(tasks):
                if paths[i].is_file() and task.reusable():
                    per_task[i] = _read_entry(paths[i], keys[i])
    cached = [rows is not None for rows in per_task]
    todo = [i for i, hit in enumerate(cached) if not hit]
    bar = tqdm(
        total=len(tasks),
        initial=len(tasks) - len(todo),
        desc=desc,
        unit=unit,
        disable=not progress,
        dynamic_ncols=True,
    )
    try:
        for j, rows in executor.imap_unordered(_compute, [tasks[i] for i in todo]):
            i = todo[j]
            if paths is not None:
                _write_entry(paths[i], keys[i], rows)
            per_task[i] = rows
            bar.update(1)
    except KeyboardInterrupt:
        # Counted on disk: an entry whose rename the Ctrl-C waited for is cached even
        # though the interrupt came before its rows were counted here.
        if paths is None:
            done = sum(rows is not None for rows in per_task)
        else:
            done = sum(path.is_file() for path in paths)
        bar.close()
        raise RunInterrupted(done, len(tasks)) from None
    bar.close()
    if counts is not None:
        counts["total"] += len(tasks)
        counts["computed"] += len(todo)
        counts["cached"] += len(tasks) - len(todo)
    return CachedRows(per_task=per_task, cached=cached)


#: This process's detectors, by (method, parameters, setting): built once per process.
_DETECTORS: dict[str, object] = {}

#: (detector, image shape) pairs this process has already run once, see warm_up.
_WARMED: set[tuple[int, tuple]] = set()


def detector_for(
    method: str, params: dict, *, fingerprint: str | None = None, setting: dict | None = None
):
    """This process's detector for ``method`` and ``params``, with ``setting`` over them.

    Built (:func:`baselines.get`) at the first call with these arguments, then reused.
    One whose fingerprint is not ``fingerprint`` (a task's) is built anew: its model
    file changed since this process built it. A setting's detector derives from the
    one of ``params`` (:meth:`baselines.Detector.with_params`: a model shares its session).

    Raises
    ------
    ValueError
        For an unknown method or invalid parameters (:func:`baselines.get`).
    """
    import baselines

    key = _canonical([method, params, setting or {}])
    detector = _DETECTORS.get(key)
    if detector is None or fingerprint not in (None, detector.fingerprint()):
        if detector is not None:
            _WARMED.difference_update({w for w in _WARMED if w[0] == id(detector)})
        if setting:
            base = detector_for(method, params, fingerprint=fingerprint)
            own = _canonical({**base.params, **setting}) == _canonical(base.params)
            # A setting that changes nothing (a tuned method's own) is the detector itself.
            detector = _DETECTORS[key] = base if own else base.with_params(setting)
        else:
            detector = _DETECTORS[key] = baselines.get(method, **params)
    return detector


def _canonical(value) -> str:
    return json.dumps(value, sort_keys=True, default=str)


def forget_detectors() -> None:
    """Drop this process's detectors, so that a run keys its tasks on fresh fingerprints."""
    _DETECTORS.clear()
    _WARMED.clear()


def warm_up(detector, image) -> None:
    """Run ``detector`` on ``image`` once, untimed, the first time this process runs it at
    this image size.

    A detector's first call in a process pays one-time costs (lazy imports, caches,
    first allocations; 3-5x a later call for CSM and Sobel) that are not the method's:
    after this, every timed call is a steady-state one.
    """
    key = (id(detector), image.shape)  # detectors live as long as the process
    if key not in _WARMED:
        detector.detect(image)
        _WARMED.add(key)
