"""Sobel and Canny under every condition of the grid: the scenes scored, and one row per
condition of its mean values over the seeds against the paper's.
"""

from __future__ import annotations

import numpy as np

from bench_common.results.fit_paper import CONDITION_KEYS

from .grid import Grid
from .scenes import pixel_pr, render_scene
from .scoring import METHODS, METRICS, SHAPES, compare_cells, summarize

__all__ = ["condition_label", "condition_rows", "score_scene"]


def condition_label(condition: dict) -> str:
    """``contour=perim8 size=1024 noise_sigma=10 sobel_thinning=false``."""

    def text(value) -> str:
        if isinstance(value, bool):
            return str(value).lower()
        return f"{value:g}" if isinstance(value, float) else str(value)

    return " ".join(f"{key}={text(condition[key])}" for key in CONDITION_KEYS)


def score_scene(task) -> dict:
    """Sobel (each thinning) and Canny on one scene, scored against each contour.

    ``task`` = ``(shape, size, sigma, seed, contours, thinnings)``; returns
    ``{contour: {"sobel_thin=<bool>": [P, R], "canny": [P, R]}}``.
    """
    import baselines

    shape, size, sigma, seed, contours, thinnings = task
    image, truths = render_scene(shape, size, sigma, seed, contours)
    maps = {
        f"sobel_thin={t}": baselines.get("sobel", threshold="matlab", thinning=t).detect(image)
        for t in thinnings
    }
    maps["canny"] = baselines.get("canny", thresholds="matlab").detect(image)
    return {
        c: {name: pixel_pr(m, truth) for name, m in maps.items()} for c, truth in truths.items()
    }


def condition_rows(grid: Grid, scored: dict, target: dict) -> list[dict]:
    """One row per condition: the mean of each value over the seeds, and the fit."""
    rows = []
    for index, cond in enumerate(grid.conditions()):
        values = {}
        for shape in SHAPES:
            per_seed = [scored[(shape, cond["size"], cond["noise_sigma"], s)] for s in grid.seeds]
            sobel = f"sobel_thin={cond['sobel_thinning']}"
            values[shape] = {
                method: dict(
                    zip(
                        METRICS,
                        np.mean([r[cond["contour"]][key] for r in per_seed], axis=0).tolist(),
                        strict=True,
                    )
                )
                for method, key in (("sobel", sobel), ("canny", "canny"))
            }
        cells = compare_cells(values, target, METHODS, grid)
        row = {"index": index, **cond}
        row.update({f"{c['shape']}_{c['method']}_{c['metric']}": c["ours"] for c in cells})
        row.update(summarize(cells))
        rows.append({"row": row, "cells": cells, "condition": cond})
    return rows
