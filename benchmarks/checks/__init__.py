"""The checks of a run: the metrics regression check against a committed baseline
(:mod:`.regression`), the timing benchmarks (``bench_*.py``, pytest-benchmark) and their
table of ratios (:mod:`.timing`), and peak memory (:mod:`.memory`)."""
