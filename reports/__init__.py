"""Reports: results files -> Markdown, self-contained HTML and CSV tables.

``build_report(results_dir, *, out)`` reads a results directory written by
:func:`benchmarks.runner.run_profile` and writes ``report.md`` (figures as PNG files
beside it), ``report.html`` (one file, figures embedded) and ``tables/*.csv``. It runs
no detector.
"""

from .build import build_report

__all__ = ["build_report"]
