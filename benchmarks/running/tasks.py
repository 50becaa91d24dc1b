"""The synthetic runner's task: one detector on one case, scored or swept.

A :class:`Task` is a pure function of its description, so it can run in any process of
any executor; it runs on the task engine (:mod:`benchmarks.running.engine`), which stores
its result in a cache under a key derived from everything that determines it (case,
method and parameters, protocol, metric settings, code, model fingerprint and, for
methods whose results depend on it, the CPU class: :mod:`benchmarks.running.cache_key`),
and builds each detector once per process. :func:`execute_task` renders the case (from
this process's last few scenes), runs the detector, scores its map and, for a task with
maps, saves the example maps. The runner (:mod:`benchmarks.running.runner`) builds the
tasks of a profile.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from bench_common.atomic import atomic_path
from bench_common.results import RESULTS_FORMAT
from bench_common.results.maps import map_folder
from benchmarks.running.cache_key import cache_key, check_worker
from benchmarks.running.cases import Case, render_case
from benchmarks.running.engine import CachedTask, detector_for, warm_up

__all__ = ["Task", "execute_task"]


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
    folder = map_folder(
        task.maps_dir,
        group=c.group,
        shape=c.shape,
        sweep=c.sweep,
        sweep_value=c.sweep_value,
        degradation=c.degradation,
        level=c.level,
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
