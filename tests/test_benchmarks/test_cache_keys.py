"""No stale cache entry in either runner.

A result is served from the cache only for the same code, parameters, model, input and
CPU class: change a detector's source (in a copy of the tree), its model file or
description, an input image or the CPU class, and both the main runner and the BSDS
evaluation compute it again, with the new value.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from bsds_fixture import BSDS_THRESHOLDS

from benchmarks.bsds import evaluate_split
from benchmarks.running import cache_key
from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import load_profile
from benchmarks.running.runner import run_profile

ROOT = Path(__file__).resolve().parents[2]

_HEADER = """
name = "keys"
size = [64, 64]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "sobel"
params = { threshold = "matlab", thinning = true }
"""
_SCENES = """
[[scenes]]
group = "shapes"
shapes = ["rectangle"]
"""


def write_profile(folder: Path, model: Path | None = None) -> Path:
    """One synthetic case, run by sobel (exact) and, given a model, onnx (CPU-dependent)."""
    onnx = ""
    if model is not None:
        onnx = f'[[methods]]\nname = "onnx"\nparams = {{ model = "{model.as_posix()}" }}\n'
    path = folder / "keys.toml"
    path.write_text(_HEADER + onnx + _SCENES, encoding="utf-8")
    return path


def run_main(bsds, out: Path) -> dict:
    """The main runner with sobel and onnx: ``{"tasks": counts, "f1": {label: tol F1}}``."""
    result = run_profile(
        load_profile(write_profile(out.parent, bsds.model)),
        out,
        executor=LocalExecutor(workers=1),
        progress=False,
        save_maps=False,
    )
    return {
        "tasks": result.metadata["tasks"],
        "f1": dict(zip(result.table["label"], result.table["tol_f1"], strict=True)),
    }


def run_bsds(bsds, cache: Path, method: str, **params):
    return evaluate_split(
        bsds.root,
        "val",
        method=method,
        params=params,
        cache_dir=cache,
        n_thresholds=BSDS_THRESHOLDS,
        progress=False,
    )


def cached(run) -> list[bool]:
    return [r["cached"] for r in run.per_image]


class TestKey:
    FIELDS = {"code": "c", "params": {"t": 1}, "model": "", "inputs": {"seed": 0}, "cpu": ""}

    @pytest.mark.parametrize(
        "field, other",
        [
            ("code", "d"),
            ("params", {"t": 2}),
            ("model", "sha"),
            ("inputs", {"seed": 1}),
            ("cpu", "x86-avx2"),
        ],
    )
    def test_every_field_changes_the_key(self, field, other):
        assert cache_key.cache_key(**self.FIELDS) != cache_key.cache_key(
            **{**self.FIELDS, field: other}
        )

    def test_every_task_field_is_in_the_main_runners_key(self):
        from dataclasses import fields, replace

        from benchmarks.running.cases import Case
        from benchmarks.running.tasks import Task

        case = Case(group="shapes", shape="rectangle", seed=0, size=(64, 64))
        task = Task("score", case, "sobel", "sobel", {"threshold": 1.0}, "default", 1.0, "code")
        changes = {
            "kind": "sweep",
            "case": replace(case, seed=1),
            "method": "canny",
            "label": "other",
            "params": {"threshold": 2.0},
            "protocol": "tuned",
            "max_dist": 2.0,
            "code_version": "other code",
            "maps_dir": "maps",
            "fingerprint": "sha",
            "grid": ({"threshold": 1.0}, {"threshold": 2.0}),
            "cpu": "x86-avx2",
            "setting": {"threshold": 3.0},
        }
        assert set(changes) == {f.name for f in fields(Task)}
        keys = {replace(task, **{name: value}).key() for name, value in changes.items()}
        assert len(keys - {task.key()}) == len(changes)

    @pytest.mark.parametrize(
        "change",
        [
            {"n_thresholds": 5},
            {"max_dist": 0.01},
            {"thin": False},
            {"nms": True},
            {"params": {"threshold": "otsu"}},
        ],
    )
    def test_every_bsds_parameter_is_in_its_key(self, bsds, tmp_path, change):
        kwargs = {"method": "sobel", "params": {}, "n_thresholds": BSDS_THRESHOLDS}
        kwargs.update(cache_dir=tmp_path / "c", progress=False)
        assert cached(evaluate_split(bsds.root, "val", **kwargs)) == [False] * 3
        assert cached(evaluate_split(bsds.root, "val", **{**kwargs, **change})) == [False] * 3
        assert cached(evaluate_split(bsds.root, "val", **kwargs)) == [True] * 3

    def test_cpu_class_only_for_cpu_dependent_methods(self, bsds):
        import baselines

        assert cache_key.cpu_class(baselines.get("sobel")) == ""
        onnx = baselines.get("onnx", model=bsds.model)
        assert cache_key.cpu_class(onnx) == cache_key.isa_class() != ""

    def test_worker_of_another_model_or_class_refuses(self, bsds, monkeypatch):
        import baselines

        monkeypatch.setattr(cache_key, "isa_class", lambda: "x86-avx2")
        sobel, onnx = baselines.get("sobel"), baselines.get("onnx", model=bsds.model)
        cache_key.check_worker(sobel, model="", cpu="")
        cache_key.check_worker(onnx, model=onnx.fingerprint(), cpu="x86-avx2")
        with pytest.raises(
            ValueError, match="class 'x86-avx2' differs from the client's 'x86-amx'"
        ):
            cache_key.check_worker(onnx, model=onnx.fingerprint(), cpu="x86-amx")
        with pytest.raises(ValueError, match="fingerprint .* differs from the client's 'abc'"):
            cache_key.check_worker(onnx, model="abc", cpu="x86-avx2")


class TestBothRunners:
    def test_same_inputs_hit_the_cache(self, bsds, tmp_path):
        first = run_main(bsds, tmp_path / "run")
        assert first["tasks"] == {"total": 2, "cached": 0, "computed": 2}
        again = run_main(bsds, tmp_path / "run")
        assert again["tasks"] == {"total": 2, "cached": 2, "computed": 0}
        assert again["f1"] == first["f1"]
        for method, params in (("sobel", {}), ("onnx", {"model": str(bsds.model)})):
            assert cached(run_bsds(bsds, tmp_path / "c", method, **params)) == [False] * 3
            assert cached(run_bsds(bsds, tmp_path / "c", method, **params)) == [True] * 3

    def test_changed_model_file(self, bsds, tmp_path):
        before = run_main(bsds, tmp_path / "run")
        assert before["f1"]["onnx"] > 0  # the grey level is no edge map, but it finds some
        assert run_bsds(bsds, tmp_path / "c", "onnx", model=str(bsds.model)).summary.ods > 0.9
        bsds.write_model(weights=(0.0, 0.0, 0.0))  # a model that sees no edge
        after = run_main(bsds, tmp_path / "run")
        assert after["tasks"] == {"total": 2, "cached": 1, "computed": 1}  # sobel's is kept
        assert after["f1"] == {"sobel": before["f1"]["sobel"], "onnx": 0.0}
        rerun = run_bsds(bsds, tmp_path / "c", "onnx", model=str(bsds.model))
        assert cached(rerun) == [False] * 3
        assert rerun.summary.ods == 0.0

    def test_a_worker_rebuilds_a_detector_whose_model_changed(self, bsds, monkeypatch):
        # A worker that outlives a run (a dask worker) holds the detector it built; a
        # task keyed on the new model file must not run the old one.
        import baselines
        from benchmarks.running import engine, tasks
        from benchmarks.running.cases import Case

        monkeypatch.setattr(engine, "_DETECTORS", {})
        monkeypatch.setattr(engine, "_WARMED", set())
        params = {"model": str(bsds.model)}
        case = Case(group="shapes", shape="rectangle", seed=0, size=(64, 64))

        def task():
            detector = baselines.get("onnx", **params)
            return tasks.Task("score", case, "onnx", "onnx", params, "default", 1.0, "code",
                               fingerprint=detector.fingerprint(),
                               cpu=cache_key.cpu_class(detector))  # fmt: skip

        assert tasks.execute_task(task())[0]["tol_f1"] > 0
        bsds.write_model(weights=(0.0, 0.0, 0.0))
        assert tasks.execute_task(task())[0]["tol_f1"] == 0.0

    def test_changed_model_description(self, bsds, tmp_path):
        before = run_main(bsds, tmp_path / "run")
        run_bsds(bsds, tmp_path / "c", "onnx", model=str(bsds.model))
        # The same model file fed values 1/1000 of what it was: the strengths fall under
        # the main runner's threshold, and the BSDS maps scale back by their maximum.
        text = bsds.model.read_text(encoding="utf-8")
        bsds.model.write_text(text.replace("0.00392156862745098", "3.92e-6"), encoding="utf-8")
        after = run_main(bsds, tmp_path / "run")
        assert after["tasks"] == {"total": 2, "cached": 1, "computed": 1}
        assert after["f1"] == {"sobel": before["f1"]["sobel"], "onnx": 0.0}
        assert cached(run_bsds(bsds, tmp_path / "c", "onnx", model=str(bsds.model))) == [False] * 3

    def test_changed_cpu_class(self, bsds, tmp_path, monkeypatch):
        run_main(bsds, tmp_path / "run")
        run_bsds(bsds, tmp_path / "c", "onnx", model=str(bsds.model))
        run_bsds(bsds, tmp_path / "c", "sobel")
        other = "x86-avx2" if cache_key.isa_class() != "x86-avx2" else "x86-avx512vnni"
        monkeypatch.setattr(cache_key, "isa_class", lambda: other)
        # Only the CPU-dependent method is computed again.
        assert run_main(bsds, tmp_path / "run")["tasks"] == {
            "total": 2,
            "cached": 1,
            "computed": 1,
        }
        assert cached(run_bsds(bsds, tmp_path / "c", "onnx", model=str(bsds.model))) == [False] * 3
        assert cached(run_bsds(bsds, tmp_path / "c", "sobel")) == [True] * 3

    def test_changed_input_image(self, bsds, tmp_path):
        # The main runner's input is its case, a scene drawn by synthetic's code: a
        # changed scene is a changed source (test_changed_detector_source).
        first = run_bsds(bsds, tmp_path / "c", "onnx", model=str(bsds.model))
        assert first.per_image[0]["counts"].sum_p.tolist() == [100] * BSDS_THRESHOLDS
        image = bsds.root / "images" / "val" / "1.jpg"
        shutil.copyfile(bsds.root / "images" / "val" / "3.jpg", image)
        second = run_bsds(bsds, tmp_path / "c", "onnx", model=str(bsds.model))
        assert cached(second) == [False, True, True]
        # Image 3's lines: the top one (0.9) always, the bottom one (0.3) at 0.2 only.
        assert second.per_image[0]["counts"].sum_p.tolist() == [200, 100, 100, 100]

    def test_changed_ground_truth(self, bsds, tmp_path):
        run_bsds(bsds, tmp_path / "c", "sobel")
        truth = bsds.root / "groundTruth" / "val"
        shutil.copyfile(truth / "3.mat", truth / "1.mat")
        assert cached(run_bsds(bsds, tmp_path / "c", "sobel")) == [False, True, True]


# Run in a copy of the tree: both runners on the fixture, twice (the second run must be
# served from the cache), printing what they computed.
_SCRIPT = textwrap.dedent(
    """
    import json, sys
    from pathlib import Path

    import baselines
    from benchmarks.bsds import evaluate_split
    from benchmarks.running.executor import LocalExecutor
    from benchmarks.running.profiles import load_profile
    from benchmarks.running.runner import run_profile

    root, profile, out = map(Path, sys.argv[1:])
    assert Path(baselines.__file__).is_relative_to(Path.cwd()), baselines.__file__
    report = []
    for _ in range(2):
        result = run_profile(load_profile(profile), out / "run", executor=LocalExecutor(workers=1),
                             progress=False, save_maps=False)
        bsds = evaluate_split(root, "val", method="sobel", cache_dir=out / "cache",
                              n_thresholds=4, progress=False)
        report.append({
            "tasks": result.metadata["tasks"],
            "f1": result.table["tol_f1"].tolist(),
            "cached": [r["cached"] for r in bsds.per_image],
            "ods": bsds.summary.ods,
        })
    print(json.dumps(report))
    """
)


def test_changed_detector_source(bsds, tmp_path):
    tree = tmp_path / "tree"
    for package in ("bench_common", "csm", "synthetic", "baselines", "benchmarks", "reports"):
        # With __pycache__ and the files' times: the copy reuses the compiled bytecode
        # and numba kernels instead of compiling them again (seconds).
        shutil.copytree(ROOT / package, tree / package)
    profile = write_profile(tmp_path)

    def run():
        command = [sys.executable, "-c", _SCRIPT, str(bsds.root), str(profile), str(tmp_path)]
        done = subprocess.run(command, cwd=tree, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout)

    first, again = run()
    assert first["tasks"]["computed"] == 1 and first["cached"] == [False] * 3
    assert again["tasks"]["cached"] == 1 and again["cached"] == [True] * 3
    assert again["f1"] == first["f1"] and again["ods"] == first["ods"]
    # The vertical derivative is gone: horizontal boundaries no longer show.
    sobel = tree / "baselines" / "sobel.py"
    source = sobel.read_text(encoding="utf-8")
    assert source.count("gy = cv2.Sobel(") == 1
    sobel.write_text(source.replace("gy = cv2.Sobel(", "gy = 0 * cv2.Sobel("), encoding="utf-8")
    changed, _ = run()
    assert changed["tasks"]["computed"] == 1 and changed["cached"] == [False] * 3
    assert changed["f1"] != first["f1"] and changed["ods"] < first["ods"]
