"""The report's figures: matplotlib figures from the summary tables, rendered to PNG.

Figures are built with :class:`matplotlib.figure.Figure` on the Agg canvas (no pyplot,
no global backend switch) and saved without the PNG "Software" tag, so the same
results give byte-identical files. Every function returns a Figure; the builder saves
it with :func:`save_png`. Colours follow the profile's method order.
"""

from __future__ import annotations

import io

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = [
    "bars_figure",
    "maps_figure",
    "method_colors",
    "optimizers_figure",
    "prf_figure",
    "png_bytes",
    "robustness_figure",
    "rotation_figure",
    "thumbnail",
    "thumbnail_factor",
    "tuning_figure",
]

_PALETTE = (
    "#d62728",
    "#1f77b4",
    "#2ca02c",
    "#9467bd",
    "#ff7f0e",
    "#8c564b",
    "#e377c2",
    "#7f7f7f",
    "#bcbd22",
    "#17becf",
)

METRIC_TITLES = {
    "f1": "F1 (pixel-exact)",
    "iou": "IoU (pixel-exact)",
    "tol_f1": "F1 (1 px, tuned)",
    "precision": "precision",
    "recall": "recall",
    "cosine": "cosine similarity to the image",
    "angle_deg": "angle to the image (degrees)",
    "jaccard": "Jaccard with the reference edges",
}


def method_colors(labels) -> dict[str, str]:
    """A fixed colour per label, in profile order (CSM first in the shipped profiles)."""
    return {lab: _PALETTE[i % len(_PALETTE)] for i, lab in enumerate(labels)}


def _figure(nrows: int, ncols: int, *, width: float = 3.4, height: float = 2.8):
    """A figure of panels with fixed margins in inches (constrained layout costs more
    than drawing, and the panels' labels are short)."""
    w, h = width * ncols + 0.3, height * nrows + 0.3
    fig = Figure(figsize=(w, h), dpi=100)
    FigureCanvasAgg(fig)
    grid = {
        "left": 0.62 / w,
        "right": 1 - 0.12 / w,
        "bottom": 0.55 / h,
        "top": 1 - 0.35 / h,
        "wspace": 0.55 / width,
        "hspace": 0.9 / height,
    }
    axes = np.atleast_2d(fig.subplots(nrows, ncols, squeeze=False, gridspec_kw=grid))
    return fig, axes


def png_bytes(fig: Figure) -> bytes:
    """The figure as PNG bytes, deterministic (no software/date metadata)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
    return buf.getvalue()


def _band(ax, x, frame, color, label):
    ax.plot(x, frame["mean"], marker="o", ms=3, color=color, label=label)
    if frame["lo"].notna().any():
        ax.fill_between(x, frame["lo"], frame["hi"], color=color, alpha=0.18, linewidth=0)


def robustness_figure(
    summary: pd.DataFrame, *, degradation: str, unit: str, colors: dict
) -> Figure:
    """Figure 14: rows = metrics, columns = shapes, one line per method, 95% band."""
    rows = summary[summary["degradation"] == degradation]
    metrics = [m for m in ("f1", "iou", "tol_f1") if m in set(rows["metric"])]
    shapes = list(dict.fromkeys(rows["shape"]))
    fig, axes = _figure(len(metrics), len(shapes))
    for i, metric in enumerate(metrics):
        for j, shape in enumerate(shapes):
            ax = axes[i, j]
            cell = rows[(rows["metric"] == metric) & (rows["shape"] == shape)]
            for label, frame in cell.groupby("label", sort=False):
                frame = frame.sort_values("level")
                _band(ax, frame["level"].to_numpy(), frame, colors.get(label, "k"), label)
            ax.set_ylim(-0.02, 1.02)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title(shape)
            if i == len(metrics) - 1:
                name = degradation.replace("_", " ")
                ax.set_xlabel(f"{name}: {unit}" if unit else f"{name} level")
            if j == 0:
                ax.set_ylabel(METRIC_TITLES.get(metric, metric))
    axes[0, -1].legend(fontsize=7, loc="best")
    return fig


def bars_figure(summary: pd.DataFrame, *, metrics, colors: dict, x: str = "shape") -> Figure:
    """Figures 10-11: one panel per metric, groups along ``x``, one bar per method."""
    metrics = [m for m in metrics if m in set(summary["metric"])]
    fig, axes = _figure(1, len(metrics), width=4.2, height=3.0)
    labels = list(dict.fromkeys(summary["label"]))
    groups = list(dict.fromkeys(summary[x]))
    width = 0.8 / max(len(labels), 1)
    for j, metric in enumerate(metrics):
        ax = axes[0, j]
        for k, label in enumerate(labels):
            cell = summary[(summary["metric"] == metric) & (summary["label"] == label)]
            cell = cell.set_index(x).reindex(groups)
            pos = np.arange(len(groups)) + (k - (len(labels) - 1) / 2) * width
            err = np.vstack([cell["mean"] - cell["lo"], cell["hi"] - cell["mean"]])
            err = np.where(np.isfinite(err), err, 0.0)
            ax.bar(
                pos,
                cell["mean"],
                width,
                yerr=err,
                capsize=2,
                color=colors.get(label, "k"),
                label=label,
            )
        ax.set_xticks(np.arange(len(groups)), groups, rotation=20, fontsize=8)
        ax.set_title(METRIC_TITLES.get(metric, metric), fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    return fig


def prf_figure(table1: pd.DataFrame, *, colors: dict) -> Figure:
    """Figure 13: precision/recall/F1 per shape and method; crosses = the paper's values."""
    metrics = ["precision", "recall", "f1"]
    shapes = list(dict.fromkeys(table1["shape"]))
    labels = list(dict.fromkeys(table1["label"]))
    fig, axes = _figure(1, len(shapes), width=4.0, height=3.0)
    width = 0.8 / max(len(labels), 1)
    for j, shape in enumerate(shapes):
        ax = axes[0, j]
        rows = table1[table1["shape"] == shape].set_index("label")
        for k, label in enumerate(labels):
            if label not in rows.index:
                continue
            pos = np.arange(len(metrics)) + (k - (len(labels) - 1) / 2) * width
            ax.bar(
                pos,
                [rows.loc[label, m] for m in metrics],
                width,
                color=colors.get(label, "k"),
                label=label,
            )
            paper = [rows.loc[label, f"{m}_paper"] for m in metrics]
            ax.plot(pos, paper, "kx", ms=5, label="paper" if k == 0 else None)
        ax.set_xticks(np.arange(len(metrics)), metrics)
        ax.set_ylim(0, 1.05)
        ax.set_title(shape)
        ax.grid(axis="y", alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    return fig


#: Contour-map tiles are drawn at most this many pixels high: a larger map is reduced by
#: an integer factor (:func:`thumbnail_factor`), never resampled by the renderer.
TILE_PIXELS = 160
_ROW_TITLES_PX, _COLUMN_TITLES_PX, _MARGIN_PX = 130, 40, 6


def thumbnail_factor(height: int) -> int:
    """The integer factor by which the mosaic reduces a map of ``height`` rows."""
    if isinstance(height, bool) or not isinstance(height, (int, np.integer)) or height < 1:
        raise ValueError(f"Invalid height. Should be an integer >= 1. Got: {height!r}")
    return max(1, -(-int(height) // TILE_PIXELS))


def thumbnail(image: np.ndarray, factor: int) -> np.ndarray:
    """``image`` (2-D uint8) reduced ``factor`` times along each axis, one output pixel per
    ``factor`` x ``factor`` block.

    A contour map (only 0 and 255) takes each block's maximum, so every contour pixel
    lights the pixel of its block: no 1-px line or isolated pixel is lost. Any other
    image takes each block's mean. A last partial block repeats the edge row or column.
    """
    if isinstance(factor, bool) or not isinstance(factor, (int, np.integer)) or factor < 1:
        raise ValueError(f"Invalid factor. Should be an integer >= 1. Got: {factor!r}")
    image = np.asarray(image)
    if image.ndim != 2 or image.dtype != np.uint8:
        raise ValueError(
            f"Invalid image. Should be a 2-D uint8 array. Got: {image.dtype} {image.shape}"
        )
    if factor == 1:
        return image
    h, w = image.shape
    pad = ((0, -h % factor), (0, -w % factor))
    blocks = np.pad(image, pad, mode="edge").reshape(
        -(-h // factor), factor, -(-w // factor), factor
    )
    if np.isin(image, (0, 255)).all():
        return blocks.max(axis=(1, 3))
    return np.rint(blocks.mean(axis=(1, 3))).astype(np.uint8)


def maps_figure(grid: list[tuple[str, list[tuple[str, np.ndarray | None]]]]) -> Figure:
    """Figure 12: rows of (row title, [(column title, image or None)]), one mosaic.

    Every tile is reduced by the same integer factor (:func:`thumbnail`: a block maximum
    for contour maps) and the mosaic is drawn pixel for pixel (``figimage``, no
    resampling), so every contour pixel of a map shows in the PNG. A missing image is
    a mid-gray tile; the tiles take the first image's size.
    """
    images = [im for _, cells in grid for _, im in cells if im is not None]
    factor = thumbnail_factor(images[0].shape[0]) if images else 1
    tiles = [
        [None if im is None else thumbnail(im, factor) for _, im in cells] for _, cells in grid
    ]
    shown = [t for row in tiles for t in row if t is not None]
    th, tw = shown[0].shape[:2] if shown else (64, 64)
    ncols = max(len(cells) for _, cells in grid)
    gap = 4
    mosaic = np.full((len(grid) * (th + gap) - gap, ncols * (tw + gap) - gap), 255, np.uint8)
    for i, row in enumerate(tiles):
        for j, tile in enumerate(row):
            tile = np.full((th, tw), 128, np.uint8) if tile is None else tile[:th, :tw]
            y, x = i * (th + gap), j * (tw + gap)
            mosaic[y : y + tile.shape[0], x : x + tile.shape[1]] = tile
    mh, mw = mosaic.shape
    fw, fh = _ROW_TITLES_PX + mw + _MARGIN_PX, _COLUMN_TITLES_PX + mh + _MARGIN_PX
    fig = Figure(figsize=(fw / 100, fh / 100), dpi=100)  # png_bytes saves at 100 dpi
    FigureCanvasAgg(fig)
    fig.figimage(
        mosaic, xo=_ROW_TITLES_PX, yo=_MARGIN_PX, origin="upper", cmap="gray", vmin=0, vmax=255
    )
    # An empty, transparent axes over the mosaic carries the titles.
    ax = fig.add_axes((_ROW_TITLES_PX / fw, _MARGIN_PX / fh, mw / fw, mh / fh))
    ax.patch.set_visible(False)
    ax.set_xlim(0, mw)
    ax.set_ylim(mh, 0)
    titles = [title for title, _ in max((cells for _, cells in grid), key=len)]
    ax.set_xticks([j * (tw + gap) + tw / 2 for j in range(ncols)], titles, fontsize=8)
    ax.xaxis.tick_top()
    ax.set_yticks(
        [i * (th + gap) + th / 2 for i in range(len(grid))],
        [title for title, _ in grid],
        fontsize=7,
    )
    ax.tick_params(length=0)
    for spine in ax.spines.values():
        spine.set_visible(False)
    return fig


def rotation_figure(summary: pd.DataFrame, *, colors: dict) -> Figure:
    """F1 against the swept parameter: columns = degradation/level, rows = metrics."""
    conditions = list(dict.fromkeys(zip(summary["degradation"], summary["level"])))
    metrics = [m for m in ("f1", "tol_f1") if m in set(summary["metric"])]
    fig, axes = _figure(len(metrics), len(conditions), width=3.8)
    sweep = summary["sweep"].iloc[0]
    for j, (deg, level) in enumerate(conditions):
        for i, metric in enumerate(metrics):
            ax = axes[i, j]
            cell = summary[
                (summary["degradation"] == deg)
                & (summary["level"] == level)
                & (summary["metric"] == metric)
            ]
            for label, frame in cell.groupby("label", sort=False):
                frame = frame.sort_values("sweep_value")
                _band(ax, frame["sweep_value"].to_numpy(), frame, colors.get(label, "k"), label)
            ax.set_ylim(-0.02, 1.02)
            ax.grid(alpha=0.3)
            if i == 0:
                ax.set_title("clean" if deg == "none" else f"{deg} {level:g}")
            if i == len(metrics) - 1:
                ax.set_xlabel(f"{sweep} (degrees)" if sweep == "rotation" else sweep)
            if j == 0:
                ax.set_ylabel("F1 (pixel-exact)" if metric == "f1" else "F1 (1 px)")
    axes[0, -1].legend(fontsize=7)
    return fig


def optimizers_figure(runs: pd.DataFrame) -> Figure:
    """Best fitness against evaluations, one panel per fitness, one line per optimizer.

    ``runs`` has ``optimizer``, ``fitness``, ``evaluations`` and ``best_fitness``; several
    runs of one optimizer and fitness are drawn as their mean with a min-max band.
    """
    fitnesses = list(dict.fromkeys(runs["fitness"]))
    fig, axes = _figure(1, len(fitnesses), width=4.2, height=3.2)
    colors = {
        name: _PALETTE[k % len(_PALETTE)] for k, name in enumerate(dict.fromkeys(runs["optimizer"]))
    }
    for j, fitness in enumerate(fitnesses):
        ax = axes[0, j]
        rows = runs[runs["fitness"] == fitness]
        for name, frame in rows.groupby("optimizer", sort=False):
            stats = frame.groupby("evaluations")["best_fitness"].agg(["mean", "min", "max"])
            color = colors[name]
            ax.plot(stats.index, stats["mean"], marker="o", ms=2, color=color, label=str(name))
            if (stats["max"] > stats["min"]).any():
                ax.fill_between(
                    stats.index, stats["min"], stats["max"], color=color, alpha=0.18, linewidth=0
                )
        ax.set_title(f"{fitness} fitness", fontsize=9)
        ax.set_xlabel("fitness evaluations")
        ax.grid(alpha=0.3)
        if j == 0:
            ax.set_ylabel("best fitness so far")
        ax.legend(fontsize=7)
    return fig


def tuning_figure(tuning: pd.DataFrame, chosen: dict, *, colors: dict) -> Figure:
    """Mean tolerance F1 on the tuning seeds against each method's tuned parameter."""
    labels = list(dict.fromkeys(tuning["label"]))
    fig, axes = _figure(1, len(labels), width=3.2, height=2.6)
    for j, label in enumerate(labels):
        ax = axes[0, j]
        rows = tuning[tuning["label"] == label]
        curve = rows.groupby("value", sort=True)["tol_f1"].mean()
        ax.plot(curve.index, curve.to_numpy(), marker="o", ms=3, color=colors.get(label, "k"))
        if label in chosen:
            ax.axvline(chosen[label]["value"], color="k", ls="--", lw=0.8)
        ax.set_title(label, fontsize=9)
        ax.set_xlabel(str(rows["param"].iloc[0]))
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
        if j == 0:
            ax.set_ylabel("mean F1 (1 px), tuning seeds")
    return fig
