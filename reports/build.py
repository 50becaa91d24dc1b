"""Build the report of a results directory: Markdown, self-contained HTML, CSV tables.

:func:`build_report` reads what :func:`benchmarks.running.runner.run_profile` wrote (and the
optional ``timing.json``, ``optimizers.json`` and ``fit_paper.json``) through the results
layer (:mod:`bench_common.results`) and runs no detector. Each section
(:mod:`reports.sections`) is a function of the loaded results returning report blocks; a
section whose data the profile did not produce says so instead of failing.
"""

from __future__ import annotations

from pathlib import Path

from bench_common.atomic import atomic_directory, atomic_write_text

from . import figures as F
from .common import display_name
from .document import render_markdown
from .html import render_html
from .loading import load_results, method_labels
from .paper import load_paper_table1
from .sections import (
    about,
    checklist,
    navigation,
    optimizers,
    paper_figures,
    scenes,
    shine,
    table1,
    table1c,
    timing,
    wearable,
)
from .sections.context import Context

__all__ = ["REPORT_ENTRIES", "SECTIONS", "build_report"]

#: What a report directory holds: an existing ``out`` holding anything else is refused,
#: since the report replaces the directory whole.
REPORT_ENTRIES = ("report.md", "report.html", "figures", "tables")

#: The sections in report order (the introduction has no heading of level 2).
SECTIONS = (
    about.intro,
    scenes.scenes,
    table1.table1_paper,
    table1.table1_fair,
    table1c.table1c,
    checklist.claims_checklist,
    paper_figures.robustness,
    paper_figures.similarity,
    paper_figures.prf,
    paper_figures.maps,
    shine.shine,
    navigation.navigation_tuned,
    wearable.wearable,
    timing.timing,
    optimizers.optimizers,
    about.provenance,
    about.differences,
)


def build_report(results_dir, *, out=None) -> dict:
    """Build the report of a results directory.

    Parameters
    ----------
    results_dir : str or Path
        A directory written by :func:`benchmarks.running.runner.run_profile`.
    out : str or Path, optional
        Where to write the report (default ``results_dir / "report"``).

    Returns
    -------
    dict
        ``markdown`` and ``html`` (paths of ``report.md`` and ``report.html``),
        ``figures`` and ``tables`` (lists of the PNG and CSV paths written).

    Raises
    ------
    ValueError
        ``results_dir`` is not a results directory or lacks required columns; ``out`` is a
        file, or a directory holding files a report does not write.

    Notes
    -----
    Runs no detector; figures are deterministic. The report is built whole in a folder beside
    ``out``, renamed onto it at the end: an error leaves ``out`` as it was.
    """
    results_dir = Path(results_dir)
    table, tuning, metadata = load_results(results_dir)
    out = results_dir / "report" if out is None else Path(out)
    if out.exists() and not out.is_dir():
        raise ValueError(f"Invalid out. Should be a directory. Got: {str(out)!r}")
    foreign = (
        sorted(p.name for p in out.iterdir() if p.name not in REPORT_ENTRIES)
        if out.is_dir()
        else []
    )
    if foreign:
        raise ValueError(
            f"Invalid out. Should be a new or empty directory or a report's (the report "
            f"replaces it whole). Got {str(out)!r}, holding {', '.join(foreign[:5])}"
        )
    labels = method_labels(table, metadata)
    with atomic_directory(out) as staging:
        ctx = Context(
            table=table,
            tuning=tuning,
            metadata=metadata,
            results_dir=results_dir,
            out=staging,
            paper=load_paper_table1(),
            labels=labels,
            colors=F.method_colors([display_name(metadata, lab) for lab in labels]),
        )
        blocks = [block for section in SECTIONS for block in section(ctx)]
        title = f"csm-bench report ({ctx.profile.get('name', 'unknown')} profile)"
        atomic_write_text(staging / "report.md", render_markdown(blocks))
        atomic_write_text(staging / "report.html", render_html(blocks, title=title))
    return {
        "markdown": out / "report.md",
        "html": out / "report.html",
        "figures": [out / p.relative_to(staging) for p in ctx.figures],
        "tables": [out / p.relative_to(staging) for p in ctx.tables],
    }
