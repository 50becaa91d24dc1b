"""The wearable section's figures: part recall against each body-camera degradation, and
example maps of the obstacles."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bench_common.results.maps import MAPS_DIR, map_folder, read_map
from bench_common.results.sequences import UNFLOODED

from .. import figures as F
from ..common import display_name
from ..document import Paragraph
from ..tables import chained_groups
from .context import chain_steps_text, degradation_unit

__all__ = ["example_figures", "recall_figure"]


def recall_figure(summary: pd.DataFrame, metadata: dict, colors: dict) -> Figure:
    """Part recall against the level of each degradation, one panel per degradation of
    each group (:func:`~reports.sections.wearable_tables.part_recall_summary`), one line
    per method (``label``: its display name, the key of ``colors``); level 0 is the
    group's clean scene. The part recall is the flood rule's (per map); a cross marks a
    condition where some of a method's maps flood the ground."""
    several = summary["group"].nunique() > 1
    kinds = list(dict.fromkeys(zip(summary["group"], summary["degradation"])))
    kinds = [(g, d) for g, d in kinds if d != "none"]
    ncols = min(3, max(1, len(kinds)))
    nrows = -(-len(kinds) // ncols) if kinds else 1
    width, height = 3.4, 2.6
    w, h = width * ncols + 0.3, height * nrows + 0.3
    fig = Figure(figsize=(w, h), dpi=100)
    FigureCanvasAgg(fig)
    axes = np.atleast_2d(fig.subplots(nrows, ncols, squeeze=False))
    # Margins in inches, as the other figures of the report.
    fig.subplots_adjust(
        left=0.62 / w, right=1 - 0.12 / w, bottom=0.55 / h, top=1 - 0.35 / h,
        wspace=0.55 / width, hspace=0.9 / height,
    )  # fmt: skip
    for ax in axes.flat[len(kinds) :]:
        ax.set_visible(False)
    for ax, (group, kind) in zip(axes.flat, kinds, strict=False):
        mine = summary[summary["group"] == group]
        rows = pd.concat([mine[mine["degradation"] == d] for d in ("none", kind)])
        for label, frame in rows.groupby("label", sort=False):
            frame = frame.sort_values("level")
            ax.plot(
                frame["level"], frame["part_recall" + UNFLOODED], marker="o", ms=3,
                color=colors.get(label, "k"), label=label,
            )  # fmt: skip
            some = frame[frame["flooded"] > 0]
            ax.plot(some["level"], some["part_recall" + UNFLOODED], "x", ms=8, color="k")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
        ax.set_title(kind.replace("_", " ") + (f" ({group})" if several else ""), fontsize=9)
        unit = degradation_unit(metadata, kind)
        ax.set_xlabel(unit.split(" (")[0] if unit else "level", fontsize=7)
        ax.set_ylabel("part recall", fontsize=8)
        ax.tick_params(labelsize=7)
    axes.flat[0].legend(fontsize=6, loc="best")
    return fig


def _map_folder(ctx, group: str, shape: str, degradation: str, level: float):
    return map_folder(
        ctx.results_dir / MAPS_DIR,
        group=group,
        shape=shape,
        sweep="none",
        sweep_value=0,
        degradation=degradation,
        level=level,
    )


def _cells(ctx, folder) -> list:
    cells = [
        ("image", read_map(folder / "image.png")),
        ("ground truth", read_map(folder / "truth.png")),
    ]
    return cells + [
        (display_name(ctx.metadata, lab), read_map(folder / f"{lab}.png")) for lab in ctx.labels
    ]


def example_figures(ctx) -> list:
    """A mosaic of each obstacle (clean) and one of each degradation at its strongest
    level (on the first obstacle), from the maps the run saved (those of the first seed,
    in folders named by the case's own degradation: a clean case may be level 0 of any).
    The obstacles are those of the first group without a before/after chain; when every
    group has one, of the first group, at level 0 its chain only (so captioned)."""
    if not (ctx.results_dir / MAPS_DIR).is_dir():
        return [Paragraph("Not in this results directory: example maps (the run used --no-maps).")]
    table = ctx.table
    rows = table[(table["protocol"] == "default") & table["part_recall"].notna()]
    chained = chained_groups(ctx.metadata)
    groups = list(dict.fromkeys(rows["group"]))
    group = next((g for g in groups if g not in chained), groups[0])
    rows = rows[rows["group"] == group]
    if group in chained:
        record = next(g for g in ctx.profile.get("scenes", []) if g.get("group") == group)
        state, tile = f"its chain only: {chain_steps_text(record, ctx.metadata)}", "chain only"
    else:
        state, tile = "clean", "clean"
    scenes = []
    for shape in dict.fromkeys(rows["shape"]):
        clean = rows[(rows["shape"] == shape) & (rows["level"] == 0)]
        if clean.empty:
            continue
        folder = _map_folder(ctx, group, shape, clean["degradation"].iloc[0], 0.0)
        if folder.is_dir():
            scenes.append((shape, _cells(ctx, folder)))
    first_shape = rows["shape"].iloc[0]
    mine = rows[(rows["shape"] == first_shape) & (rows["level"] > 0)]
    degraded = [] if not scenes else [(tile, scenes[0][1])]
    for kind in dict.fromkeys(mine["degradation"]):
        level = float(mine.loc[mine["degradation"] == kind, "level"].max())
        folder = _map_folder(ctx, group, first_shape, kind, level)
        if folder.is_dir():
            degraded.append((f"{kind}\n{level:g}", _cells(ctx, folder)))
    blocks = []
    if scenes:
        blocks.append(
            ctx.add_figure(
                "wearable_scenes",
                F.maps_figure(scenes),
                f"Each obstacle of group `{group}`, {state} (first evaluation seed): image, "
                "ground truth and each method's map at its defaults",
            )
        )
    if degraded:
        blocks.append(
            ctx.add_figure(
                "wearable_degradations",
                F.maps_figure(degraded),
                f"`{first_shape}` under each degradation at its strongest level: image, ground "
                "truth (rolling shutter moves it with the geometry) and each method's map",
            )
        )
    if not blocks:
        blocks.append(Paragraph("Not in this results directory: maps of the obstacle scenes."))
    return blocks
