"""What every report section shares: the context it writes through, and its cells and notes.

A section is a function ``section(ctx) -> list`` of report blocks (:mod:`reports.document`);
``ctx`` (:class:`Context`) holds the loaded results and writes the section's tables and
figures. A section whose data the profile did not produce says so (:func:`missing`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from bench_common.atomic import atomic_write_bytes, atomic_write_csv
from bench_common.results import metric_bounds

from .. import figures as F
from ..common import display_name
from ..document import Figure, Paragraph, Table, fmt_number

__all__ = [
    "INTERVAL_NOTE",
    "Context",
    "chain_steps_text",
    "chain_text",
    "ci",
    "condition_text",
    "degradation_unit",
    "isa_text",
    "label_of",
    "methods_wide",
    "missing",
    "named",
    "vs",
]


INTERVAL_NOTE = (
    "Intervals are two-sided 95% Student-t intervals over the evaluation seeds "
    "(mean +- t(0.975, n-1) sd / sqrt(n)), clipped to the metric's range; none with a "
    "single seed. With few seeds they are wide: that is the honest uncertainty."
)


@dataclass
class Context:
    """The loaded results and the files written so far."""

    table: pd.DataFrame
    tuning: pd.DataFrame
    metadata: dict
    results_dir: Path
    out: Path
    paper: pd.DataFrame
    labels: list[str]
    colors: dict  # display name -> colour
    figures: list[Path] = field(default_factory=list)
    tables: list[Path] = field(default_factory=list)

    @property
    def profile(self) -> dict:
        return self.metadata.get("profile", {})

    @property
    def provenance(self) -> dict:
        return self.metadata.get("provenance", {})

    @property
    def bounds(self) -> dict:
        """Each bounded metric's range, as the run recorded it."""
        return metric_bounds(self.metadata)

    def write_csv(self, name: str, numbers: pd.DataFrame) -> str:
        """Write ``tables/<name>.csv``; return its path relative to the report."""
        path = self.out / "tables" / f"{name}.csv"
        atomic_write_csv(path, numbers)
        self.tables.append(path)
        return f"tables/{name}.csv"

    def add_table(
        self, name: str, numbers: pd.DataFrame, display: pd.DataFrame, caption: str
    ) -> Table:
        return Table(display, caption, csv=self.write_csv(name, numbers))

    def add_figure(self, name: str, fig, caption: str) -> Figure:
        data = F.png_bytes(fig)
        path = self.out / "figures" / f"{name}.png"
        atomic_write_bytes(path, data)
        self.figures.append(path)
        return Figure(f"figures/{name}.png", caption, data)


def vs(ours, paper) -> str:
    """A cell: our value beside the paper's and the difference."""
    if paper is None or not np.isfinite(paper):
        return fmt_number(ours)
    return f"{fmt_number(ours)} (paper {fmt_number(paper)}, \u0394 {ours - paper:+.4f})"


def ci(mean, lo, hi) -> str:
    """A cell: the mean and its interval (the mean alone without an interval)."""
    if not np.isfinite(lo):
        return fmt_number(mean)
    return f"{fmt_number(mean, digits=3)} [{lo:.3f}, {hi:.3f}]"


def label_of(ctx: Context, label: str) -> str:
    """The name a reader sees for the method labelled ``label``."""
    return display_name(ctx.metadata, label)


def named(ctx: Context, frame: pd.DataFrame) -> pd.DataFrame:
    """``frame`` with display names in ``label`` (for figure legends)."""
    return frame.assign(label=[label_of(ctx, lab) for lab in frame["label"]])


def missing(what: str) -> Paragraph:
    """What a section says in place of data the results directory lacks."""
    return Paragraph(f"Not in this results directory: {what}.")


def methods_wide(summary: pd.DataFrame, index: str, ctx) -> pd.DataFrame:
    """Methods as rows, ``metric`` x ``index`` as columns, mean [interval] cells."""
    cells = summary.assign(
        cell=[ci(m, lo, hi) for m, lo, hi in zip(summary["mean"], summary["lo"], summary["hi"])]
    )
    wide = cells.pivot_table(
        index="label", columns=["metric", index], values="cell", aggfunc="first", sort=False
    )
    wide.columns = [f"{m} {v if isinstance(v, str) else format(v, 'g')}" for m, v in wide.columns]
    wide = wide.reindex([lab for lab in ctx.labels if lab in wide.index])
    wide.insert(0, "method", [label_of(ctx, lab) for lab in wide.index])
    return wide.reset_index(drop=True).fillna("\u2014")


def isa_text(cpu_flags: dict | None) -> str:
    """``"; x86-avx2: avx avx2 ..."``: the instruction sets of a record's ``cpu_flags``
    (bench_common.cpu.cpu_flags), which decide onnxruntime's kernels; "" when not recorded."""
    if not isinstance(cpu_flags, dict):
        return ""
    return f"; {cpu_flags.get('class', '?')}: {' '.join(cpu_flags.get('flags', [])) or 'none'}"


def condition_text(degradation: str, level: float) -> str:
    """A condition for the text: "clean" (no degradation, or level 0), else "kind level"."""
    return "clean" if degradation == "none" or level == 0 else f"{degradation} {level:g}"


def degradation_unit(metadata: dict, degradation: str) -> str:
    """The unit the run recorded for ``degradation`` ("" if it recorded none)."""
    return metadata.get("degradations", {}).get(degradation, {}).get("unit", "")


def _option_text(metadata: dict, kind: str, options: dict) -> str:
    """`` at angle 30 deg``: a degradation's options with the units the run recorded."""
    specs = metadata.get("degradations", {}).get(kind, {}).get("options", {})
    texts = []
    for name, value in options.items():
        unit = specs.get(name, {}).get("unit", "")
        unit = {"degrees": "deg"}.get(unit, unit)
        texts.append(f"{name} {value:g}" + (f" {unit}" if unit else ""))
    return f" at {', '.join(texts)}" if texts else ""


def _step_text(metadata: dict, step: dict) -> str:
    kind, level = step.get("kind", "?"), step.get("level", float("nan"))
    unit = degradation_unit(metadata, kind)
    options = step.get("options") or {}
    return (
        f"{kind} {level:g}" + (f" ({unit})" if unit else "") + _option_text(metadata, kind, options)
    )


def chain_steps_text(group: dict, metadata: dict) -> str:
    """A scene group's ``before`` and ``after`` steps, in order, "low_light 4 (EV), then
    ...": the image of its level-0 cases (its chain only)."""
    steps = [*(group.get("before") or []), *(group.get("after") or [])]
    return ", then ".join(_step_text(metadata, step) for step in steps)


def chain_text(group: dict, metadata: dict) -> str:
    """What a profile's scene group (its record in metadata.json) adds to its own
    degradations: "every case is of the scene with ..." for a scene degradation of its
    ``before`` chain (one that moves the geometry, as the run recorded it: a parameter of
    every case's scene, before every image step), "every case also goes through: before
    its own degradation, ...; after it, ..." (units and options as the run recorded them)
    and the options of the degradations it sweeps; "" for a group with none of these."""
    specs = metadata.get("degradations", {})
    before = group.get("before") or []
    scene = [step for step in before if specs.get(step.get("kind"), {}).get("moves_geometry")]
    before, after = (
        ", then ".join(_step_text(metadata, step) for step in steps)
        for steps in ([step for step in before if step not in scene], group.get("after") or [])
    )
    chains = [f"before its own degradation, {before}"] if before else []
    if after:
        chains.append(f"after {'it' if before else 'its own degradation'}, {after}")
    parts = []
    if scene:
        parts.append(
            "every case is of the scene with "
            + ", ".join(_step_text(metadata, step) for step in scene)
            + (", then goes through: " + "; ".join(chains) if chains else "")
        )
    elif chains:
        parts.append("every case also goes through: " + "; ".join(chains))
    options = group.get("degradation_options") or {}
    if options:
        parts.append(
            "it sweeps "
            + ", ".join(f"{k}{_option_text(metadata, k, v)}" for k, v in options.items())
        )
    return "; ".join(parts)
