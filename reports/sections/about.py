"""Report sections that frame the results: the introduction, the provenance, and what
differs from the paper and why."""

from __future__ import annotations

import json

import pandas as pd

from bench_common.naming import display_name

from ..document import Bullets, Heading, Paragraph
from ..paper import CITATION
from .context import INTERVAL_NOTE, Context, chain_text, condition_text, isa_text

__all__ = ["differences", "intro", "provenance"]


def intro(ctx: Context) -> list:
    prof, prov = ctx.profile, ctx.provenance
    size = prof.get("size", ["?", "?"])
    return [
        Heading("csm-bench report: the combined submatrix method against Sobel, Canny and HED", 1),
        Paragraph(
            f"Built from the profile `{prof.get('name', 'unknown')}`"
            + (f" ({prof['description']})" if prof.get("description") else "")
            + f": {size[0]}x{size[1]} scenes, "
            f"evaluation seeds {prof.get('seeds', '?')}, tuning seeds "
            f"{prof.get('tuning_seeds', '?')}, {len(ctx.table)} result rows, run on "
            f"{prov.get('date', 'an unknown date')}."
            + (
                " The `quick` profile is a CI-sized smoke grid; quote the `full` profile's numbers."
                if prof.get("source") == "'quick' (shipped)"
                else ""
            )
        ),
        Paragraph(
            f"Paper: {CITATION}. Its learned model is a YOLO-like network; ours is HED "
            "(Xie & Tu 2015) run with ONNX Runtime, labelled `hed`, and compared with the "
            'paper\'s "YOLO" row.'
        ),
    ]


def _kv(pairs) -> pd.DataFrame:
    # display_name: a path or command with bytes that are not UTF-8 (a folder's name) fits
    # a pandas string column, the Markdown and the HTML.
    values = [display_name(str(v)) for _, v in pairs]
    return pd.DataFrame({"item": [k for k, _ in pairs], "value": values})


def provenance(ctx: Context) -> list:
    prov, prof, meta = ctx.provenance, ctx.profile, ctx.metadata
    git = prov.get("git", {})
    pairs = [
        ("profile", prof.get("name", "unknown")),
        ("profile file", prof.get("source", "")),
        ("profile sha256", meta.get("profile_sha256", "")),
        ("evaluation seeds", prof.get("seeds", "")),
        ("tuning seeds", prof.get("tuning_seeds", "")),
        ("image size", "x".join(str(s) for s in prof.get("size", []))),
        ("git commit", f"{git.get('commit', 'unknown')}{' (dirty)' if git.get('dirty') else ''}"),
        ("code version", prov.get("code_version", "")),
        ("date", prov.get("date", "")),
        ("command", prov.get("command", "")),
        ("executor", f"{prov.get('executor', '')}, {prov.get('workers', '?')} workers"),
        (
            "cpu",
            f"{prov.get('cpu', '')} ({prov.get('cpu_count', '?')} logical CPUs"
            f"{isa_text(prov.get('cpu_flags'))})",
        ),
        ("platform", prov.get("platform", "")),
        ("rows", meta.get("rows", len(ctx.table))),
        ("run time (s)", meta.get("elapsed_s", "")),
        ("results directory", str(ctx.results_dir)),
    ]
    pairs += [(f"model {lab}", h or "(no model file)") for lab, h in prov.get("models", {}).items()]
    kv = _kv(pairs)
    packages = _kv(sorted(prov.get("packages", {}).items()))
    methods = pd.DataFrame(
        [
            {
                "label": lab,
                "method": m.get("method", ""),
                "params": json.dumps(m.get("params", {}), sort_keys=True),
                "description": m.get("description", ""),
                "defaults chosen": m.get("defaults_chosen", ""),
            }
            for lab, m in meta.get("methods", {}).items()
        ],
        columns=["label", "method", "params", "description", "defaults chosen"],
    )
    tuned = pd.DataFrame(
        [
            {
                "label": lab,
                "budget": t.get("budget"),
                "group": r["group"],
                "condition": condition_text(r["degradation"], r["level"]),
                "setting": r["setting"],
                "params": json.dumps(r["params"], sort_keys=True),
                "mean_tol_f1": r["mean_tol_f1"],
                "own_tol_f1": r.get("own_tol_f1"),
            }
            for lab, t in meta.get("tuned", {}).items()
            for r in t.get("chosen", [])
        ],
        columns=[
            "label",
            "budget",
            "group",
            "condition",
            "setting",
            "params",
            "mean_tol_f1",
            "own_tol_f1",
        ],
    )
    return [
        Heading("Provenance"),
        ctx.add_table("provenance", kv, kv, "What produced these results"),
        ctx.add_table("packages", packages, packages, "Package versions"),
        ctx.add_table(
            "methods",
            methods,
            methods,
            "Methods, their full parameters and how they were chosen (the defaults never on "
            "ground truth; each row says what its profile sets otherwise, and whether that "
            "was tuned on ground truth)",
        ),
        ctx.add_table(
            "tuned",
            tuned,
            tuned,
            "Tuned settings per method, scene family and condition, chosen on the tuning "
            "seeds (mean tolerance F1 there, and that of the method's own setting); none if "
            "empty",
        ),
    ]


def differences(ctx: Context) -> list:
    prof, meta = ctx.profile, ctx.metadata
    size = prof.get("size", ["?", "?"])
    levels = []
    for group in prof.get("scenes", []):
        degs = "; ".join(f"{k} {v}" for k, v in group.get("degradations", {}).items())
        sweep = group.get("sweep")
        chain = chain_text(group, meta)
        levels.append(
            f"`{group.get('group')}` ({', '.join(group.get('shapes', []))}): "
            f"{degs}" + (f"; sweep {sweep}" if sweep else "") + (f"; {chain}" if chain else "")
        )
    params = [
        f"`{lab}` ({m.get('method')}): {json.dumps(m.get('params', {}), sort_keys=True)}"
        for lab, m in meta.get("methods", {}).items()
    ]
    items = [
        f"Image size: ours {size[0]}x{size[1]} synthetic scenes; the paper does not state the "
        "size of its rectangle, triangle and circle images.",
        "Scenes: the paper's shapes are single images with known contour coordinates; ours "
        "are drawn by `synthetic` from a seed, one scene per evaluation seed, with exact "
        "ground truth (their parameters are in the Scenes section). The paper's protocol "
        "uses the first seed only; the fair protocol every seed.",
        "Noise and degradations: the paper's Figure 14 does not state its noise model or "
        "levels; ours (" + " | ".join(levels) + ") with the units in the run's `metadata.json`.",
        "Parameters the paper does not state for Table 1: CSM's submatrix sizes and "
        "thresholds, Sobel's and Canny's thresholds (we assume MATLAB's automatic "
        "thresholds, `edge(I,'sobel')` / `edge(I,'canny')`), the learned model. Ours: "
        + "; ".join(params)
        + ".",
        'Learned model: the paper\'s "YOLO-like" model is not specified; we run HED (ONNX, '
        "BSDS500 weights) and compare it with the paper's YOLO row.",
        f"Matching: the paper's metrics are pixel-exact; Table 1 (b) and the tolerance "
        f"columns use one-to-one matching within {prof.get('max_dist', 1.0):g} px, because a "
        "contour one pixel off the ground truth is a correct contour.",
        "Figures 10-11: the paper compares against a staircase photograph and takes Canny's "
        "edges as the reference for Jaccard; we use synthetic scenes and their exact "
        "ground-truth contour.",
        "Timing: the paper's times come from its own (unstated) machine and software; ours "
        "are single-threaded on the machine in the Provenance section, so only ratios "
        "between methods are comparable.",
        INTERVAL_NOTE,
    ]
    return [Heading("What differs from the paper and why"), Bullets(tuple(items))]
