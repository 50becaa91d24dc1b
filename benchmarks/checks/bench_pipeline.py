"""Timing: the quick profile end to end, one round.

``csm-bench run --profile quick --force`` into a temporary directory, as its own
process (interpreter start and imports included, as a user runs it): generate every
scene, detect with every method (HED included), score, write the results and the
report. Run by ``csm-bench bench`` (pytest-benchmark; not part of the test suite).
"""

from __future__ import annotations

import subprocess
import sys


def test_quick_profile(benchmark, tmp_path):
    out = tmp_path / "quick"
    command = [sys.executable, "-m", "benchmarks", "run", "--profile", "quick", "--out", str(out)]
    command += ["--force", "--no-progress"]
    benchmark.extra_info.update(method="quick profile end to end", size="")
    done = benchmark.pedantic(
        subprocess.run, args=(command,), kwargs={"capture_output": True}, rounds=1, iterations=1
    )
    assert done.returncode == 0, done.stderr.decode(errors="replace")
    benchmark.extra_info["rows"] = sum(1 for _ in (out / "results.csv").open()) - 1
