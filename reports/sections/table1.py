"""Report sections: Table 1 under the paper's protocol (a) and under a fair one (b), with
how each method's parameters were chosen and tuned."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from .. import figures as F
from .. import tables as T
from ..document import Heading, Paragraph, fmt_number
from ..paper import PAPER_SHAPES
from .context import INTERVAL_NOTE, Context, ci, label_of, missing, named, vs

__all__ = ["BELOW_DEFAULTS", "table1_fair", "table1_paper"]


#: How the defaults of the shipped methods were chosen (baselines/presets/README.md).
_DEFAULTS_CHOSEN = (
    "MATLAB-parity thresholds for Sobel and Canny, CSM's and SM's from the paper's own GA "
    "and fitness on images no profile evaluates, HED at its decision boundary"
)


def _chosen_text(ctx: Context, labels) -> str:
    """How the parameters of the rows ``labels`` were chosen, from ``metadata.json``'s
    methods: the defaults, what the profile sets otherwise, and what was tuned on ground
    truth (a sentence continuing "each method with its profile parameters")."""
    methods = ctx.metadata.get("methods", {})
    labels = list(dict.fromkeys(labels))
    where = "(how each was chosen: the Methods table under Provenance)"
    overrides = [
        f"`{lab}` "
        + ", ".join(f"{k}={json.dumps(v)}" for k, v in methods[lab]["overrides"].items())
        for lab in labels
        if methods.get(lab, {}).get("overrides")
    ]
    truth = [f"`{lab}`" for lab in labels if methods.get(lab, {}).get("tuned_on_ground_truth")]
    if not overrides and not truth:
        return f", none chosen on ground truth: {_DEFAULTS_CHOSEN} {where}."
    text = f" {where}. The defaults were chosen without ground truth ({_DEFAULTS_CHOSEN})"
    if overrides:
        text += "; the profile sets otherwise " + "; ".join(overrides)
    if truth:
        return text + (
            f". Chosen on ground truth: {', '.join(truth)} (tuned on ground truth, see its "
            "Methods row), so this table does not put every method on the same footing."
        )
    return text + "; none of them was chosen on ground truth."


def table1_paper(ctx: Context) -> list:
    blocks = [Heading("Table 1 (a): the paper's protocol")]
    frame = T.table1_paper(ctx.table, ctx.paper, ctx.labels)
    if frame.empty:
        return blocks + [
            missing(f"clean default-protocol rows of the shapes group ({', '.join(PAPER_SHAPES)})")
        ]
    display = pd.DataFrame(
        {
            "shape": frame["shape"],
            "method": [label_of(ctx, lab) for lab in frame["label"]],
            "paper row": frame["paper_method"],
            **{
                name: [vs(o, p) for o, p in zip(frame[m], frame[f"{m}_paper"])]
                for m, name in (
                    ("precision", "precision"),
                    ("recall", "recall"),
                    ("f1", "F1"),
                    ("iou", "IoU"),
                )
            },
            "time (s)": [
                f"{fmt_number(o)} (paper {fmt_number(p)})" if np.isfinite(p) else fmt_number(o)
                for o, p in zip(frame["time_s"], frame["time_s_paper"])
            ],
        }
    )
    blocks += [
        Paragraph(
            "Pixel-exact matching (a detected pixel counts only on a ground-truth contour "
            "pixel), one clean scene per shape (the first evaluation seed), each method with "
            f"its profile parameters{_chosen_text(ctx, frame['label'])} \u0394 = "
            "ours minus the paper's. Times are ours on this machine and the paper's on its "
            "own; compare ratios, not seconds."
        ),
        ctx.add_table(
            "table1_paper_protocol",
            frame,
            display,
            "Table 1 under the paper's protocol: ours (paper, difference)",
        ),
    ]
    return blocks


def _tuned_setting(tuned: dict, label: str, *, group: str = "shapes") -> str:
    """The parameters a tuned method uses on the clean scenes of ``group`` (JSON), or ""."""
    for record in tuned.get(label, {}).get("chosen", []):
        if record["group"] == group and record["degradation"] == "none":
            return json.dumps(record["params"], sort_keys=True)
    return ""


def _tuning_text(ctx: Context) -> str:
    """What the tuned protocol tuned on what, from metadata.json's ``tuning``."""
    tuning = ctx.metadata.get("tuning")
    if not tuning:
        return "Each method's parameters tuned on the tuning seeds (highest mean tolerance F1). "
    groups = ", ".join(f"`{g}`" for g in tuning["groups"])
    return (
        f"Every tuned method ({', '.join(tuning['methods'])}) scored the same budget of "
        f"{tuning['budget']} parameter settings, its own defaults first, on the same tuning "
        f"cases (tuning seeds {tuning['seeds']}, never evaluated). Per scene family "
        f"({groups}) and per condition (clean, and each degradation level on its own) the "
        "setting with the highest mean tolerance F1 on that family's tuning cases of that "
        "condition is kept, ties to the method's own, and scores that family and condition "
        "on the evaluation seeds. "
        + _space_text(ctx)
        + "This table: the clean shapes, each method under its setting chosen on the clean "
        "tuning shapes (column `tuned`). "
    )


def _leaves(value, path: str = ""):
    """(path, value) of every leaf of a setting: ``configs.m``, ``threshold_scale``."""
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _leaves(item, f"{path}.{key}" if path else key)
    elif isinstance(value, list):
        for item in value:
            yield from _leaves(item, path)
    else:
        yield path, value


def _span(values: list) -> str:
    """A parameter's values over a tuning space: other values listed, numbers as a range."""
    numeric = [isinstance(v, (int, float)) and not isinstance(v, bool) for v in values]
    numbers = [float(v) for v, n in zip(values, numeric) if n]
    words = list(dict.fromkeys(json.dumps(v) for v, n in zip(values, numeric) if not n))
    if numbers:
        low, high = min(numbers), max(numbers)
        words.append(f"{low:.4g}" + (f" to {high:.4g}" if high > low else ""))
    return " or ".join(words)


def _space_text(ctx: Context) -> str:
    """How wide each method's tuning space is: the range of every parameter over the
    settings tuning.csv records (its own setting included)."""
    if ctx.tuning.empty or not {"label", "setting", "params"} <= set(ctx.tuning.columns):
        return ""
    parts = []
    for label, rows in ctx.tuning.groupby("label", sort=False):
        ranges: dict[str, list] = {}
        for params in rows.drop_duplicates("setting")["params"]:
            for path, value in _leaves(json.loads(params)):
                ranges.setdefault(path, []).append(value)
        spans = ", ".join(f"{path} {_span(v)}" for path, v in ranges.items())
        count = rows["setting"].nunique()
        parts.append(f"{label_of(ctx, label)}, {count} settings: {spans or 'no parameters'}")
    return "Each method's tuning space (its parameters' ranges over the settings): " + (
        "; ".join(parts) + ". "
    )


#: A tuned setting below the defaults by more than this (tolerance F1) is named.
BELOW_DEFAULTS = 0.01


def _tuned_below_defaults(ctx: Context) -> str:
    """The clean shapes where a method's tuned setting scores below its defaults on the
    evaluation seeds: the tuning seeds can prefer a setting by less than the spread
    between seeds, and the table should not hide it."""
    keys = ["shape", "label"]
    if "tol_f1" not in ctx.table.columns:
        return ""
    means = {
        protocol: T.clean_rows(ctx.table, protocol=protocol, groups=["shapes"])
        .groupby(keys)["tol_f1"]
        .mean()
        for protocol in ("default", "tuned")
    }
    both = pd.concat(means, axis=1).dropna()
    below = both[both["tuned"] < both["default"] - BELOW_DEFAULTS]
    if below.empty:
        return ""
    listed = "; ".join(
        f"{label_of(ctx, label)} on the {shape}: {r['tuned']:.3f} tuned against "
        f"{r['default']:.3f} at its defaults"
        for (shape, label), r in below.iterrows()
    )
    return (
        f" Tuned is below the defaults by more than {BELOW_DEFAULTS:g} in {len(below)} of "
        f"{len(both)} (shape, method) pairs: {listed}. The rule keeps the best mean on the "
        "tuning seeds, which need not be the best on the evaluation seeds; the tuning "
        "table of the Provenance section gives the chosen setting's tuning F1 beside the "
        "defaults' (own)."
    )


def table1_fair(ctx: Context) -> list:
    blocks = [Heading("Table 1 (b): a fair protocol")]
    frame = T.table1_fair(ctx.table, ctx.paper, ctx.labels, bounds=ctx.bounds)
    if frame.empty:
        return blocks + [
            missing(
                "tuned-protocol rows of the shapes group (methods marked `tune` in the profile)"
            )
        ]
    tuned = ctx.metadata.get("tuned", {})
    display = pd.DataFrame(
        {
            "shape": frame["shape"],
            "method": [label_of(ctx, lab) for lab in frame["label"]],
            "paper row": frame["paper_method"],
            "seeds": frame["n"],
            "tuned": [_tuned_setting(tuned, lab) for lab in frame["label"]],
            **{
                name: [
                    f"{ci(r[m], r[f'{m}_lo'], r[f'{m}_hi'])} (paper "
                    f"{fmt_number(r[f'{m}_paper'])}, \u0394 {r[f'{m}_diff']:+.4f})"
                    if np.isfinite(r[f"{m}_paper"])
                    else ci(r[m], r[f"{m}_lo"], r[f"{m}_hi"])
                    for _, r in frame.iterrows()
                ]
                for m, name in (
                    ("tol_precision", "precision (1 px)"),
                    ("tol_recall", "recall (1 px)"),
                    ("tol_f1", "F1 (1 px)"),
                )
                if m in frame.columns
            },
        }
    )
    untuned = [lab for lab in ctx.labels if lab not in set(frame["label"])]
    blocks += [
        Paragraph(
            f"Tolerance matching (one-to-one, within {ctx.profile.get('max_dist', 1.0):g} px). "
            + _tuning_text(ctx)
            + INTERVAL_NOTE
            + " The paper's values are pixel-exact, at its own parameters, on its own scenes: "
            "the difference from them mixes the 1-px tolerance, the tuning and the scenes, "
            "and isolates none of them. Against Table 1 (a) (pixel-exact, default "
            "parameters, the same scene generator, its first evaluation seed) the change is "
            "the tolerance, the tuning and the mean over every evaluation seed together."
            + _tuned_below_defaults(ctx)
        ),
        ctx.add_table(
            "table1_fair_protocol",
            frame,
            display,
            "Table 1 under the fair protocol: mean [95% interval] (paper, difference)",
        ),
    ]
    needed = {"label", "group", "level", "setting", "tol_f1"}
    if not ctx.tuning.empty and needed <= set(ctx.tuning.columns):
        # The clean tuning shapes, the cases behind this table's settings; x is the
        # setting's index in the method's tuning space (a setting may set several
        # parameters: CSM's sizes and threshold, Canny's two thresholds).
        clean = ctx.tuning[(ctx.tuning["group"] == "shapes") & (ctx.tuning["level"] == 0)]
        sweep = clean.assign(param="setting (0: its own)", value=clean["setting"])
        chosen = {
            label_of(ctx, lab): {"value": r["setting"]}
            for lab, t in tuned.items()
            for r in t.get("chosen", [])
            if r["group"] == "shapes" and r["degradation"] == "none"
        }
        if not sweep.empty:
            blocks.append(
                ctx.add_figure(
                    "tuning",
                    F.tuning_figure(named(ctx, sweep), chosen, colors=ctx.colors),
                    "The tuning sweep on the clean tuning shapes: mean tolerance F1 of each "
                    "setting of a method's tuning space (0: its own); dashed = the setting "
                    "chosen (parameters in the Provenance section)",
                )
            )
    if untuned:
        blocks.append(Paragraph(f"Not tuned in this profile (absent above): {', '.join(untuned)}."))
    return blocks
