"""Building blocks every package of the suite may use, and which import none of them.

- :mod:`bench_common.atomic`: atomic file writes (a reader sees the old file or the
  whole new one);
- :mod:`bench_common.checks`: the integer and finite-number argument checks, with the
  suite's one error format;
- :mod:`bench_common.naming`: the "Unknown x 'y'. Did you mean ...?" error of every
  name lookup (shapes, degradations, methods, metrics);
- :mod:`bench_common.lock`: the lock that keeps a second process out of a directory
  one process writes (a results directory);
- :mod:`bench_common.cpu`: the CPU's instruction-set flags and the class that decides
  onnxruntime's kernels (provenance, cache keys, the regression baseline).

Keeping them here lets ``synthetic``, ``baselines``, ``benchmarks`` and ``reports`` share
one implementation while data still flows one way between those packages.
"""
