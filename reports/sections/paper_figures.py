"""Report sections after the paper's figures: robustness to degradations (Figure 14),
similarity to the image (Figures 10-11), precision, recall and F1 per shape (Figure 13) and
the contour maps (Figure 12)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from bench_common.results.maps import MAPS_DIR, map_folder, read_map

from .. import figures as F
from .. import tables as T
from ..document import Heading, Paragraph
from .context import Context, degradation_unit, label_of, methods_wide, missing, named

__all__ = ["maps", "prf", "robustness", "similarity"]


def robustness(ctx: Context) -> list:
    blocks = [Heading("Robustness to degradations (Figure 14)")]
    summary = T.robustness_summary(ctx.table, bounds=ctx.bounds)
    if summary.empty:
        return blocks + [missing("degraded scenes of the shapes group")]
    blocks.append(
        Paragraph(
            "F1 and IoU (default parameters, pixel-exact, as the paper's Figure 14) and F1 with "
            "1-px tolerance under the setting tuned per scene family and per degradation "
            "level (each method's tuning space: CSM's block sizes with its thresholds, the "
            "others' thresholds), against the level of each degradation; one panel per shape, "
            "one line per method, the band is the 95% t-interval over seeds."
        )
    )
    csv = ctx.write_csv("robustness", summary)  # too long to print: CSV only
    blocks.append(Paragraph(f"Every point of the curves (mean, interval, n): `{csv}`."))
    for deg in dict.fromkeys(summary["degradation"]):
        fig = F.robustness_figure(
            named(ctx, summary),
            degradation=deg,
            unit=degradation_unit(ctx.metadata, deg),
            colors=ctx.colors,
        )
        blocks.append(
            ctx.add_figure(f"robustness_{deg}", fig, f"F1 and IoU against {deg} level, per shape")
        )
    if not {"salt_pepper", "blur"} & set(summary["degradation"]):
        blocks.append(Paragraph("No salt-and-pepper or blur levels in this profile."))
    return blocks


def similarity(ctx: Context) -> list:
    blocks = [Heading("Similarity to the image and to the reference edges (Figures 10-11)")]
    summary = T.similarity_summary(ctx.table, bounds=ctx.bounds)
    if summary.empty:
        return blocks + [missing("cosine, angle_deg and jaccard columns on clean scenes")]
    blocks += [
        Paragraph(
            "Cosine similarity and angle between the binary contour matrix and the original "
            "image (the paper's Figures 10-11), and Jaccard similarity with the reference "
            "edges; our reference is the exact ground-truth contour (the paper used Canny's "
            "contours of a staircase photograph). Default parameters, clean scenes, mean over "
            "seeds with 95% intervals."
        ),
        ctx.add_table(
            "similarity",
            summary,
            methods_wide(summary, "shape", ctx),
            "Cosine, angle (degrees) and Jaccard per method and scene",
        ),
        ctx.add_figure(
            "similarity",
            F.bars_figure(
                named(ctx, summary), metrics=["cosine", "angle_deg", "jaccard"], colors=ctx.colors
            ),
            "Cosine similarity, angle and Jaccard per scene and method",
        ),
    ]
    return blocks


def prf(ctx: Context) -> list:
    blocks = [Heading("Precision, recall and F1 per shape (Figure 13)")]
    frame = T.table1_paper(ctx.table, ctx.paper, ctx.labels)
    if frame.empty:
        return blocks + [missing("clean default-protocol rows of the shapes group")]
    blocks += [
        Paragraph("The paper's protocol (as Table 1 (a)); crosses mark the paper's values."),
        ctx.add_figure(
            "prf_per_shape",
            F.prf_figure(named(ctx, frame), colors=ctx.colors),
            "Precision, recall and F1 per shape and method (pixel-exact)",
        ),
    ]
    return blocks


def _spread(values, k=3):
    """Up to ``k`` values: the first, the last and one in the middle."""
    values = sorted(dict.fromkeys(values))
    if len(values) <= k:
        return values
    idx = np.unique(np.linspace(0, len(values) - 1, k).round().astype(int))
    return [values[i] for i in idx]


def _map_rows(ctx: Context, rows: pd.DataFrame, *, vary: str):
    """The grid rows (title, cells) of the maps of ``rows``' cases, varying ``vary``."""
    grid = []
    rows = rows.drop_duplicates(["shape", "sweep", "sweep_value", "degradation", "level"])
    for case, clean in zip(rows.itertuples(index=False), T.is_clean(rows), strict=True):
        folder = map_folder(
            ctx.results_dir / MAPS_DIR,
            group=case.group,
            shape=case.shape,
            sweep=case.sweep,
            sweep_value=case.sweep_value,
            degradation=case.degradation,
            level=case.level,
        )
        if not folder.is_dir():
            continue
        if vary == "level":
            title = (
                "clean"
                if clean
                else "chain only"  # level 0 of a chained group (T.is_clean)
                if case.level == 0
                else f"{case.degradation} {case.level:g}"
            )
        else:
            title = f"{case.sweep} {case.sweep_value:g}"
        cells = [
            ("image", read_map(folder / "image.png")),
            ("ground truth", read_map(folder / "truth.png")),
        ]
        cells += [(label_of(ctx, lab), read_map(folder / f"{lab}.png")) for lab in ctx.labels]
        grid.append((f"{case.shape}\n{title}", cells))
    return grid


def maps(ctx: Context) -> list:
    blocks = [Heading("Contour maps (Figure 12)")]
    if not (ctx.results_dir / MAPS_DIR).is_dir():
        return blocks + [missing("example contour maps (`maps/`; the run used --no-maps)")]
    blocks.append(
        Paragraph(
            "The first evaluation seed: image, ground-truth contour and each method's contour "
            "map (default parameters) at a few noise levels. "
            f"Maps higher than {F.TILE_PIXELS} px are shown reduced by an integer factor, each "
            "pixel the maximum of its block (the mean for the image), so that every contour "
            "pixel stays visible."
        )
    )
    table = ctx.table[ctx.table["protocol"] == "default"]
    added = 0
    for group in dict.fromkeys(table["group"]):
        rows = table[table["group"] == group]
        sweep = rows[rows["sweep"] != "none"]
        if len(sweep):  # a sweep: its values on the clean image
            clean = sweep[sweep["level"] == 0]
            rows = clean[clean["sweep_value"].isin(_spread(clean["sweep_value"], 4))]
            grids = [("all", _map_rows(ctx, rows, vary="sweep"))]
        else:
            noisy = rows[rows["degradation"].isin(["gaussian_noise", "none"])]
            noisy = noisy[noisy["level"].isin(_spread(noisy["level"]))]
            grids = [
                (shape, _map_rows(ctx, noisy[noisy["shape"] == shape], vary="level"))
                for shape in dict.fromkeys(noisy["shape"])
            ]
        for name, grid in grids:
            if not grid:
                continue
            key = group if name == "all" else f"{group}_{name}"
            caption = f"Contour maps: {group}" + ("" if name == "all" else f", {name}")
            blocks.append(ctx.add_figure(f"maps_{key}", F.maps_figure(grid), caption))
            added += 1
    if not added:
        blocks.append(missing("map images for the cases of the table"))
    return blocks
