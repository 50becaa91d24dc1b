"""Report section: the staircase and the door at each method's defaults and at its tuned best.

The tuned protocol tunes the navigation scenes like the shapes: per condition (clean, and
each noise level on its own) every tuned method keeps, of the same number of parameter
settings, the one with the highest mean tolerance F1 on the tuning seeds, and is scored
with it on the evaluation seeds. This section sets those rows beside the default ones.
It reads the results table and ``metadata.json`` only (it runs nothing).
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from bench_common.results import metric_bounds

from ..document import Bullets, Heading, Paragraph, fmt_number
from ..tables import SCENE_KEYS, summarize
from .context import condition_text

__all__ = ["GROUP", "TITLE", "navigation_tuned", "navigation_tuned_summary"]

GROUP = "navigation"
TITLE = "Navigation scenes: defaults against tuned"
SHAPES = ("staircase", "door")


def _settings(metadata: dict, group: str) -> dict:
    """(label, degradation, level) -> the chosen record of ``metadata["tuned"]``."""
    return {
        (label, r["degradation"], float(r["level"])): r
        for label, tuned in metadata.get("tuned", {}).items()
        for r in tuned.get("chosen", [])
        if r["group"] == group
    }


def navigation_tuned_summary(table: pd.DataFrame, metadata: dict, *, group: str = GROUP):
    """Tolerance F1 per shape, condition and method, under both protocols.

    Returns
    -------
    pandas.DataFrame
        One row per (shape, condition, method) the default protocol scored, in the
        table's order: ``shape, degradation, level, label``, ``default``, ``default_lo``,
        ``default_hi``, ``tuned``, ``tuned_lo``, ``tuned_hi`` (mean and 95% interval
        over the evaluation seeds; NaN when the method is not tuned), ``n``, and the
        tuned ``setting`` (its parameters as JSON), ``tuning_f1`` and ``own_tuning_f1``
        (the mean tolerance F1 on the tuning seeds of that setting and of the method's
        own). Empty without the group or the ``tol_f1`` column.
    """
    rows = table[(table["group"] == group) & table["shape"].isin(SHAPES)]
    if rows.empty or "tol_f1" not in rows.columns:
        return pd.DataFrame()
    rows = rows.assign(degradation=rows["degradation"].where(rows["level"] != 0, "none"))
    rows = rows.drop_duplicates(subset=[*SCENE_KEYS, "label"], keep="first")
    keys = ["shape", "degradation", "level", "label"]
    summary = summarize(rows, [*keys, "protocol"], ["tol_f1"], bounds=metric_bounds(metadata))
    default = summary[summary["protocol"] == "default"].set_index(keys)
    tuned = summary[summary["protocol"] == "tuned"].set_index(keys)
    out = default[["mean", "lo", "hi", "n"]].rename(
        columns={"mean": "default", "lo": "default_lo", "hi": "default_hi"}
    )
    out = out.join(
        tuned[["mean", "lo", "hi"]].rename(
            columns={"mean": "tuned", "lo": "tuned_lo", "hi": "tuned_hi"}
        )
    ).reset_index()
    chosen = _settings(metadata, group)
    records = [chosen.get((r.label, r.degradation, float(r.level)), {}) for r in out.itertuples()]
    out["setting"] = [json.dumps(r["params"], sort_keys=True) if r else "" for r in records]
    out["tuning_f1"] = [r.get("mean_tol_f1", np.nan) for r in records]
    out["own_tuning_f1"] = [r.get("own_tol_f1", np.nan) for r in records]
    return out


def _interval(mean, lo, hi) -> str:
    if not np.isfinite(mean):
        return "\u2014"
    if not np.isfinite(lo):
        return fmt_number(mean, digits=3)
    return f"{fmt_number(mean, digits=3)} [{lo:.3f}, {hi:.3f}]"


def _best(frame: pd.DataFrame, column: str) -> str:
    scored = frame[np.isfinite(frame[column].to_numpy(dtype=float))]
    if scored.empty:
        return "none"
    top = scored.loc[scored[column].idxmax()]
    return f"{top['label']} ({top[column]:.3f})"


def navigation_tuned(ctx) -> list:
    """The section's blocks. ``ctx`` needs ``table``, ``metadata`` and ``add_table(name,
    numbers, display, caption)``, as :class:`reports.sections.context.Context` has."""
    blocks = [Heading(TITLE)]
    summary = navigation_tuned_summary(ctx.table, ctx.metadata)
    if summary.empty:
        return blocks + [
            Paragraph(f"Not in this results directory: staircase/door scenes (group `{GROUP}`).")
        ]
    tuning = ctx.metadata.get("tuning", {})
    tuned_here = GROUP in tuning.get("groups", [])
    budget = tuning.get("budget", "?")
    blocks.append(
        Paragraph(
            "Tolerance F1 (1 px) on the staircase and the door, mean [95% interval] over the "
            "evaluation seeds: each method at its defaults, and each tuned method under the "
            f"setting it chose for that condition out of the same {budget} settings (its own "
            f"first) on the tuning seeds {tuning.get('seeds', '?')}, per condition: clean and "
            "each noise level on its own. `tuning F1` is that setting's mean on the tuning "
            "seeds, `own` the same for the method's defaults."
            + ("" if tuned_here else " This profile does not tune the navigation group.")
        )
    )
    display = pd.DataFrame(
        {
            "shape": summary["shape"],
            "condition": [
                condition_text(d, lv) for d, lv in zip(summary["degradation"], summary["level"])
            ],
            "method": summary["label"],
            "defaults": [
                _interval(*v) for v in summary[["default", "default_lo", "default_hi"]].to_numpy()
            ],
            "tuned": [_interval(*v) for v in summary[["tuned", "tuned_lo", "tuned_hi"]].to_numpy()],
            "tuning F1 (own)": [
                "\u2014" if not np.isfinite(t) else f"{t:.3f} ({o:.3f})"
                for t, o in zip(summary["tuning_f1"], summary["own_tuning_f1"])
            ],
            "tuned setting": [s or "\u2014" for s in summary["setting"]],
        }
    )
    blocks.append(
        ctx.add_table(
            "navigation_tuned",
            summary,
            display,
            "Staircase and door: tolerance F1 at the defaults and tuned, per condition",
        )
    )
    lines = []
    for (shape, degradation, level), frame in summary.groupby(
        ["shape", "degradation", "level"], sort=False
    ):
        lines.append(
            f"{shape}, {condition_text(degradation, level)}: best at defaults "
            f"{_best(frame, 'default')}, best tuned {_best(frame, 'tuned')}."
        )
    blocks.append(Bullets(tuple(lines)))
    return blocks
