"""Reports: results files -> Markdown, self-contained HTML and CSV tables.

``build_report(results_dir, *, out)`` reads a results directory written by
:func:`benchmarks.running.runner.run_profile` and writes ``report.md`` (figures as PNG files
beside it), ``report.html`` (one file, figures embedded) and ``tables/*.csv``. It runs
no detector and imports no package of the suite but :mod:`bench_common`: it reads the
files through the results layer (:mod:`bench_common.results`), which carries each
metric's direction, unit and bounds, so a report is rebuilt anywhere from the files alone.

:mod:`reports.build` lists the sections in order; each family is a module of
:mod:`reports.sections`, the claims checklist is :mod:`reports.claims`, and
:mod:`reports.tables`, :mod:`reports.figures`, :mod:`reports.document` and
:mod:`reports.html` turn results into tables, figures and pages.
"""

from .build import build_report

__all__ = ["build_report"]
