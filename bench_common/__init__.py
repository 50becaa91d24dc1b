"""Building blocks every package of the suite may use, and which import none of them.

- :mod:`bench_common.atomic`: atomic file writes (a reader sees the old file or the
  whole new one);
- :mod:`bench_common.checks`: the integer and finite-number argument checks, with the
  suite's one error format;
- :mod:`bench_common.naming`: the "Unknown x 'y'. Did you mean ...?" error of every
  name lookup (shapes, degradations, methods, metrics), and file names as printable text;
- :mod:`bench_common.lock`: the lock that keeps a second process out of a directory
  one process writes (a results directory);
- :mod:`bench_common.cpu`: the CPU's instruction-set flags and the class that decides
  onnxruntime's kernels (provenance, cache keys, the regression baseline).
- :mod:`bench_common.results`: the results layer, the files a run writes and a report
  reads (tables, metadata with each metric's direction, unit and bounds, the walking
  sequences' tables, ``timing.json``, saved maps) and the rules the obstacle columns are
  read by; file formats only, no science.

Keeping them here lets ``synthetic``, ``baselines``, ``benchmarks`` and ``reports`` share
one implementation while data still flows one way between those packages.
"""
