"""The task engine: one cache rule and one detector lifecycle for both runners.

A detector registered here counts its constructions and takes its fingerprint (the
version of its "model") when it is built. The synthetic runner and the BSDS evaluation
run it through :mod:`benchmarks.running.engine`: a changed parameter, a changed code hash or a
changed fingerprint is computed again in both, an unchanged rerun is served whole from
the cache, and one local worker builds the detector once for every task.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from bsds_fixture import BSDS_THRESHOLDS

import baselines
from baselines import registry
from benchmarks.bsds import evaluate_split
from benchmarks.bsds import runner as bsds_runner
from benchmarks.running import engine
from benchmarks.running import runner as synthetic_runner
from benchmarks.running.cases import Case
from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import load_profile
from benchmarks.running.tasks import Task


class Counting(baselines.Detector):
    """A test detector that counts its constructions: grey-level edges."""

    #: The parameters of every construction, in order.
    built: list[dict] = []
    #: The fingerprint the next construction reads, as a detector reads its model file.
    version = "v1"

    def __init__(self, *, threshold: float = 0.1):
        super().__init__(threshold=float(threshold))
        Counting.built.append(dict(self.params))
        self._version = Counting.version

    def strength(self, image) -> np.ndarray:
        grey = image.mean(axis=2) if image.ndim == 3 else image
        return (np.asarray(grey, np.float32) / 255).astype(np.float32)

    def detect(self, image) -> np.ndarray:
        gy, gx = np.gradient(self.strength(image))
        return np.hypot(gx, gy) > self.params["threshold"]

    def fingerprint(self) -> str:
        return self._version


@pytest.fixture(autouse=True)
def counting(monkeypatch):
    """``counting`` registered for the test only, no construction counted yet, and no
    detector of an earlier test kept by this process."""
    monkeypatch.setattr(registry, "_REGISTRY", dict(registry._REGISTRY))
    baselines.register("counting")(Counting)
    monkeypatch.setattr(Counting, "built", [])
    monkeypatch.setattr(Counting, "version", "v1")
    engine.forget_detectors()
    yield
    engine.forget_detectors()


_PROFILE = """
name = "engine"
size = [64, 64]
seeds = [0, 1]
tuning_seeds = [100]

[[methods]]
name = "counting"
params = {{ threshold = {threshold} }}

[[scenes]]
group = "shapes"
shapes = ["rectangle", "circle"]
"""
SYNTHETIC_TASKS = 4  # 2 shapes x 2 seeds
BSDS_IMAGES = 3


def run_synthetic(folder, threshold):
    """The synthetic runner on one local worker: ``(computed, cached, scores)``."""
    path = folder / f"engine-{threshold}.toml"
    path.write_text(_PROFILE.format(threshold=threshold), encoding="utf-8")
    profile = load_profile(path)
    Counting.built.clear()  # the constructions of the run only
    result = synthetic_runner.run_profile(
        profile,
        folder / "run",
        executor=LocalExecutor(workers=1),
        progress=False,
        save_maps=False,
    )
    tasks = result.metadata["tasks"]
    return tasks["computed"], tasks["cached"], result.table["tol_f1"].tolist()


def run_bsds(folder, threshold, *, root):
    """The BSDS evaluation on one local worker: ``(computed, cached, counts)``."""
    Counting.built.clear()
    run = evaluate_split(
        root,
        "val",
        method="counting",
        params={"threshold": threshold},
        cache_dir=folder / "bsds-cache",
        n_thresholds=BSDS_THRESHOLDS,
        workers=1,
        progress=False,
    )
    cached = [r["cached"] for r in run.per_image]
    counts = [r["counts"].to_dict() for r in run.per_image]
    return cached.count(False), cached.count(True), counts


@pytest.fixture(params=["synthetic", "bsds"])
def either(request, bsds, tmp_path):
    """One of the two runners, as ``run(threshold) -> (computed, cached, results)``, and
    its task count and the module whose ``code_hash`` keys its tasks."""
    if request.param == "synthetic":
        return (lambda t: run_synthetic(tmp_path, t)), SYNTHETIC_TASKS, synthetic_runner
    return (lambda t: run_bsds(tmp_path, t, root=bsds.root)), BSDS_IMAGES, bsds_runner


class TestBothRunners:
    def test_unchanged_rerun_is_served_from_the_cache(self, either):
        run, n, _ = either
        computed, cached, first = run(0.1)
        assert (computed, cached) == (n, 0)
        computed, cached, again = run(0.1)
        assert (computed, cached) == (0, n)
        assert again == first

    def test_changed_parameter_is_computed_again(self, either):
        run, n, _ = either
        run(0.1)
        assert run(0.3)[:2] == (n, 0)
        assert Counting.built == [{"threshold": 0.3}]
        assert run(0.1)[:2] == (0, n)  # the first parameter's entries are still there

    def test_changed_code_is_computed_again(self, either, monkeypatch):
        run, n, module = either
        _, _, first = run(0.1)
        monkeypatch.setattr(module, "code_hash", lambda: "another version of the code")
        computed, cached, again = run(0.1)
        assert (computed, cached) == (n, 0)
        assert again == first  # the same numbers: the code did not change them here

    def test_changed_fingerprint_is_computed_again(self, either):
        # The detector reads its fingerprint when it is built: a run builds its detector
        # afresh, so it keys its tasks on the new one.
        run, n, _ = either
        run(0.1)
        Counting.version = "v2"
        assert run(0.1)[:2] == (n, 0)
        assert run(0.1)[:2] == (0, n)

    def test_one_worker_builds_the_detector_once(self, either):
        # The parent builds it to key the tasks; the local worker (this process) reuses
        # it for every task.
        run, n, _ = either
        assert run(0.1)[0] == n > 1
        assert Counting.built == [{"threshold": 0.1}]


def _task(seed: int, *, fingerprint: str = "v1") -> Task:
    case = Case(group="shapes", shape="rectangle", seed=seed, size=(32, 32))
    params = {"threshold": 0.1}
    return Task(
        "score", case, "counting", "counting", params, "default", 1.0, "code",
        fingerprint=fingerprint,
    )  # fmt: skip


class TestEngine:
    def test_a_worker_builds_each_detector_once_across_tasks(self, tmp_path):
        tasks = [_task(seed) for seed in range(6)]
        with LocalExecutor(workers=1) as executor:
            done = engine.run_cached(tasks, executor=executor, cache_dir=tmp_path)
        assert done.cached == [False] * 6 and len(done.rows) == 6
        assert Counting.built == [{"threshold": 0.1}]

    def test_a_task_keyed_on_another_fingerprint_rebuilds_it(self, tmp_path):
        with LocalExecutor(workers=1) as executor:
            engine.run_cached([_task(0)], executor=executor, cache_dir=tmp_path)
            Counting.version = "v2"
            tasks = [_task(seed, fingerprint="v2") for seed in range(3)]
            engine.run_cached(tasks, executor=executor, cache_dir=tmp_path)
        assert Counting.built == [{"threshold": 0.1}] * 2

    def test_entry_records_its_key_and_a_foreign_or_damaged_one_is_recomputed(self, tmp_path):
        tasks = [_task(0), _task(1), _task(2)]
        with LocalExecutor(workers=1) as executor:
            first = engine.run_cached(tasks, executor=executor, cache_dir=tmp_path)
            paths = [tmp_path / f"{task.key()}.json" for task in tasks]
            shutil.copyfile(paths[0], paths[1])  # task 0's rows under task 1's key
            paths[2].write_text(paths[2].read_text()[:20])  # truncated
            again = engine.run_cached(tasks, executor=executor, cache_dir=tmp_path)
            third = engine.run_cached(tasks, executor=executor, cache_dir=tmp_path)
        assert again.cached == [True, False, False]
        assert third.cached == [True, True, True]
        seeds = [rows[0]["seed"] for rows in again.per_task]
        assert seeds == [0, 1, 2]
        assert [rows[0]["tol_f1"] for rows in third.per_task] == [
            rows[0]["tol_f1"] for rows in first.per_task
        ]

    def test_without_a_cache_every_task_is_computed_and_nothing_written(self, tmp_path):
        with LocalExecutor(workers=1) as executor:
            done = engine.run_cached([_task(0), _task(1)], executor=executor, cache_dir=None)
        assert done.cached == [False, False]
        assert [rows[0]["seed"] for rows in done.per_task] == [0, 1]
        assert list(tmp_path.iterdir()) == []

    def test_a_setting_is_built_once_and_the_own_setting_not_at_all(self):
        own = engine.detector_for("counting", {"threshold": 0.1})
        assert (
            engine.detector_for("counting", {"threshold": 0.1}, setting={"threshold": 0.1}) is own
        )
        other = engine.detector_for("counting", {"threshold": 0.1}, setting={"threshold": 0.4})
        again = engine.detector_for("counting", {"threshold": 0.1}, setting={"threshold": 0.4})
        assert again is other and other.params == {"threshold": 0.4}
        assert Counting.built == [{"threshold": 0.1}, {"threshold": 0.4}]
