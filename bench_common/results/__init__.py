"""The results layer: the files a run writes and a report reads, and nothing else.

Both sides sit above it: :mod:`benchmarks` writes through it, :mod:`reports` reads through
it, and it imports neither (nor any detector), so a report can be rebuilt anywhere from
the files alone. One job per module:

- :mod:`~bench_common.results.table`: ``results.csv`` and ``tuning.csv``, their columns,
  :func:`write_results`, :func:`read_results` and the tables beside them
  (:func:`read_side_table`), checked by row count and SHA-256;
- :mod:`~bench_common.results.metadata`: ``metadata.json``, the types a reader needs, each
  metric's direction, unit and bounds (:func:`metric_bounds`);
- :mod:`~bench_common.results.sequences`: the walking sequences' two tables;
- :mod:`~bench_common.results.timing`: ``timing.json``;
- :mod:`~bench_common.results.optimizers`: ``optimizers.json`` (the optimiser comparison);
- :mod:`~bench_common.results.maps`: the saved maps, their folders (:func:`map_folder`),
  read back for figures;
- :mod:`~bench_common.results.fit_paper`: ``fit_paper.json`` and its conditions table;
- :mod:`~bench_common.results.bsds`: the files of an ``eval-bsds`` run folder (its
  summary, the dataset-level curve, the per-image table);
- :mod:`~bench_common.results.rules`: the rules by which the obstacle columns are read
  (a part found, a map flooding the ground).
- :mod:`~bench_common.results.json_file`: reading a results JSON file (:func:`read_json`),
  with the one message for a file that is not UTF-8 JSON.
"""

from __future__ import annotations

from .metadata import METADATA_FILE, UNIT_BOUNDS, metric_bounds, metric_record, read_metadata
from .table import (
    CASE_COLUMNS,
    RESULTS_FILE,
    RESULTS_FORMAT,
    TUNING_COLUMNS,
    TUNING_FILE,
    read_results,
    read_side_table,
    write_results,
)

__all__ = [
    "CASE_COLUMNS",
    "METADATA_FILE",
    "RESULTS_FILE",
    "RESULTS_FORMAT",
    "TUNING_COLUMNS",
    "TUNING_FILE",
    "UNIT_BOUNDS",
    "metric_bounds",
    "metric_record",
    "read_metadata",
    "read_results",
    "read_side_table",
    "write_results",
]
