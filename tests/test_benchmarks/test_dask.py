"""The dask executor: same table, row for row, as the local one, whatever the workers."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

# dask is a test requirement (tox installs the [dask] extra): a missing install fails.
import dask.distributed as distributed
import pandas as pd
import pytest

from bench_common.results import read_results
from benchmarks.cli import main
from benchmarks.running.executor import DaskExecutor, LocalExecutor, make_executor
from benchmarks.running.profiles import load_profile
from benchmarks.running.runner import run_profile

# Small but complete: three methods, two tuned, two shapes, two noise levels, a tuned
# group (so the tuning sweep and the tuned protocol run too).
PROFILE = textwrap.dedent(
    """
    name = "dask-small"
    size = [64, 64]
    seeds = [0, 1]
    tuning_seeds = [100]

    [[methods]]
    name = "csm"
    tune = true

    [[methods]]
    name = "sobel"
    params = { threshold = "matlab", thinning = true }
    tune = true

    [[methods]]
    name = "canny"
    params = { thresholds = "matlab" }

    [[scenes]]
    group = "shapes"
    shapes = ["rectangle", "circle"]
    degradations = { gaussian_noise = [0, 20] }
    tune = true
    """
)


SCHEDULER = "tcp://127.0.0.1:8786"
SCHEDULER_ERROR = (
    f"Invalid scheduler. Should be given only with the dask executor. "
    f"Got: {SCHEDULER!r} with executor 'local'"
)


def _without_time(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=["time_s"]).reset_index(drop=True)


@pytest.fixture(scope="module")
def profile_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("profile") / "small.toml"
    path.write_text(PROFILE)
    return path


@pytest.fixture(scope="module")
def reference(profile_path, tmp_path_factory):
    """The local, single-process run every other run must reproduce."""
    out = tmp_path_factory.mktemp("local1")
    with LocalExecutor(workers=1) as executor:
        return run_profile(load_profile(profile_path), out, executor=executor, progress=False)


def _assert_same_results(result, reference):
    pd.testing.assert_frame_equal(_without_time(result.table), _without_time(reference.table))
    pd.testing.assert_frame_equal(result.tuning, reference.tuning)
    assert result.metadata["tuned"] == reference.metadata["tuned"]
    # What is on disk is what was returned.
    table, tuning, _ = read_results(result.out)
    pd.testing.assert_frame_equal(
        _without_time(table), _without_time(pd.read_csv(reference.out / "results.csv"))
    )


class TestReference:
    def test_grid_is_complete(self, reference):
        # Rows: 2 shapes x 2 levels x 2 seeds x 3 methods (default) + the same for the
        # 2 tuned methods (tuned protocol). Tasks: those 40, plus 2 shapes x 2 levels x
        # 1 tuning seed x 2 tuned methods sweeps.
        table = reference.table
        assert len(table) == 2 * 2 * 2 * 3 + 2 * 2 * 2 * 2
        assert set(table["protocol"]) == {"default", "tuned"}
        assert set(reference.metadata["tuned"]) == {"csm", "sobel"}
        assert reference.metadata["tasks"] == {"total": 48, "cached": 0, "computed": 48}


class TestLocalPool:
    def test_two_workers_match_one(self, profile_path, reference, tmp_path):
        with LocalExecutor(workers=2) as executor:
            result = run_profile(
                load_profile(profile_path), tmp_path, executor=executor, progress=False
            )
        _assert_same_results(result, reference)
        assert result.metadata["provenance"]["workers"] == 2


class TestDask:
    def test_local_cluster_matches_local_run(self, profile_path, reference, tmp_path):
        executor = make_executor("dask", workers=2)
        assert isinstance(executor, DaskExecutor)
        with executor:
            assert executor.workers == 2
            result = run_profile(
                load_profile(profile_path), tmp_path, executor=executor, progress=False
            )
        _assert_same_results(result, reference)
        assert result.metadata["provenance"]["executor"] == "DaskExecutor"

    def test_existing_scheduler_matches_local_run(self, profile_path, reference, tmp_path):
        with distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster:
            executor = make_executor(scheduler=cluster.scheduler_address)
            with executor:
                assert isinstance(executor, DaskExecutor)
                assert executor.workers == 2
                result = run_profile(
                    load_profile(profile_path), tmp_path, executor=executor, progress=False
                )
                # A second run on the same cluster finds everything cached.
                again = run_profile(
                    load_profile(profile_path), tmp_path, executor=executor, progress=False
                )
        _assert_same_results(result, reference)
        _assert_same_results(again, reference)
        assert again.metadata["tasks"] == {"total": 48, "cached": 48, "computed": 0}

    def test_map_keeps_input_order(self):
        with DaskExecutor(workers=2) as executor:
            assert executor.map(abs, [-3, 1, -2, 0]) == [3, 1, 2, 0]

    @pytest.mark.parametrize("scheduler", ["nonsense", "", "localhost:8786", 8786])
    def test_bad_scheduler_address(self, scheduler):
        with pytest.raises(ValueError, match=r"Invalid scheduler\. .*tcp://HOST:PORT"):
            DaskExecutor(scheduler=scheduler)

    def test_bad_workers(self):
        with pytest.raises(ValueError, match=r"Invalid workers\. .* Got: 0"):
            make_executor("dask", workers=0)

    def test_scheduler_with_the_local_executor_is_an_error(self):
        # It used to switch to dask silently; without a kind, a scheduler still means dask.
        with pytest.raises(ValueError) as info:
            make_executor("local", scheduler=SCHEDULER)
        assert str(info.value) == SCHEDULER_ERROR


class TestCli:
    def test_run_on_dask(self, profile_path, reference, tmp_path):
        out = tmp_path / "out"
        proc = subprocess.run(
            [
                sys.executable,
                "-m",
                "benchmarks",
                "run",
                "--profile",
                str(profile_path),
                "--out",
                str(out),
                "--no-report",
                "--no-progress",
                "--executor",
                "dask",
                "--workers",
                "2",
            ],
            capture_output=True,
            text=True,
            timeout=120,
            env={**os.environ, "PYTHONWARNINGS": "default"},
        )
        assert proc.returncode == 0, proc.stderr
        assert "Traceback" not in proc.stderr
        # A clean shutdown: no warnings about leaked processes or closed streams.
        assert "Warning" not in proc.stderr, proc.stderr
        assert "48 tasks: 48 computed, 0 cached" in proc.stdout
        table = pd.read_csv(out / "results.csv")
        expected = pd.read_csv(reference.out / "results.csv")
        pd.testing.assert_frame_equal(_without_time(table), _without_time(expected))
        meta = json.loads((out / "metadata.json").read_text())
        assert meta["provenance"]["executor"] == "DaskExecutor"

    def test_scheduler_with_executor_local_is_refused(self, profile_path, tmp_path, capsys):
        out = tmp_path / "out"
        argv = ["run", "--profile", str(profile_path), "--out", str(out), "--no-report"]
        code = main([*argv, "--executor", "local", "--scheduler", SCHEDULER])
        assert code == 2
        assert capsys.readouterr().err == f"csm-bench run: error: {SCHEDULER_ERROR}\n"
        assert not out.exists()  # refused before a connection or a folder
