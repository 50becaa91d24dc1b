"""Worker pools start clean after the parent has run OpenCV's thread pool.

A worker forked from such a parent inherits OpenCV's locks but not its threads, and hangs
for ever in its first ``cv2.setNumThreads`` (seen with ``csm-bench bench``, whose parent
runs the optimiser comparison before the quick profile's pool starts). Each check runs in
a fresh interpreter with a time limit, so a hang fails the test instead of the suite.
"""

import os
import subprocess
import sys
import textwrap

import pytest

#: Seconds for a check that takes a few on this machine; past it the pool is hung.
HANG_LIMIT_S = 240

PARENT_RUNS_OPENCV = """
import cv2
import numpy as np

cv2.setNumThreads(2)
frame = (np.random.default_rng(0).random((1500, 1500)) * 255).astype(np.uint8)
for _ in range(10):
    cv2.Canny(cv2.GaussianBlur(frame, (0, 0), 3), 10, 50)
"""


def run_fresh(code: str) -> str:
    script = textwrap.dedent(PARENT_RUNS_OPENCV) + textwrap.dedent(code)
    try:
        done = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, timeout=HANG_LIMIT_S
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"the worker pool hung (no answer in {HANG_LIMIT_S} s)")
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_local_executor_workers_call_opencv():
    out = run_fresh(
        """
        from benchmarks.running.executor import LocalExecutor

        with LocalExecutor(workers=2) as executor:
            # cv2.setNumThreads is where a forked worker hung.
            answers = dict(executor.imap_unordered(cv2.setNumThreads, [1] * 6))
        print(sorted(answers))
        """
    )
    assert out.split() == ["[0,", "1,", "2,", "3,", "4,", "5]"]


def test_optimize_own_pool_calls_opencv():
    out = run_fresh(
        """
        from csm import optimize

        image = np.zeros((48, 48), np.uint8)
        image[12:36, 12:36] = 200
        result = optimize(image, configs=1, population=4, generations=2, seed=0, workers=2)
        print(len(result.configs))
        """
    )
    assert out.split() == ["1"]


def test_workers_see_the_environment_of_the_pools_start(monkeypatch):
    # A fork server started earlier (by another pool) has an older environment: the
    # workers must still see the creator's, as forked ones would.
    from benchmarks.running.executor import LocalExecutor

    with LocalExecutor(workers=2) as executor:
        assert set(
            dict(executor.imap_unordered(os.getenv, ["CSM_BENCH_TEST_VARIABLE"] * 3)).values()
        ) == {None}
    monkeypatch.setenv("CSM_BENCH_TEST_VARIABLE", "set later")
    with LocalExecutor(workers=2) as executor:
        seen = dict(executor.imap_unordered(os.getenv, ["CSM_BENCH_TEST_VARIABLE"] * 3))
    assert set(seen.values()) == {"set later"}


def test_pool_is_not_plain_fork():
    from benchmarks.running.executor import worker_context

    assert worker_context().get_start_method() != "fork"
