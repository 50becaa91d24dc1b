"""Timing: the quick profile end to end, one round.

``csm-bench run --profile quick --force`` into a temporary directory: generate every
scene, detect with every method (HED included), score, write the results and the
report. Run by ``csm-bench bench`` (pytest-benchmark; not part of the test suite).
"""

from __future__ import annotations

from benchmarks.cli import main


def test_quick_profile(benchmark, tmp_path):
    out = tmp_path / "quick"
    argv = ["run", "--profile", "quick", "--out", str(out), "--force", "--no-progress"]
    benchmark.extra_info.update(method="quick profile end to end", size="")
    code = benchmark.pedantic(main, args=(argv,), rounds=1, iterations=1)
    assert code == 0
    benchmark.extra_info["rows"] = sum(1 for _ in (out / "results.csv").open()) - 1
