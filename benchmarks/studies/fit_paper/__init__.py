"""Search for the conditions under which the paper's Table 1 comes out.

The paper does not say how its ground truth was drawn, how large its images were or
whether they were noisy. :func:`fit_paper` scores Sobel and Canny at MATLAB's defaults,
pixel for pixel, on the three shapes under every condition of a grid (ground-truth
contour definition x image size x Gaussian noise sigma x Sobel thinning), each value the
mean over the grid's seeds, and counts how many of the paper's 12 Sobel and Canny
precision and recall values each condition reproduces within the tolerance. Under the
best condition it then searches CSM's block sizes and threshold for the setting that
reproduces most of the paper's CSM values.

The modules, one job each:

:mod:`.grid`
    the grid, a TOML file (:func:`load_grid`; its keys in the module docstring),
    shipped as ``benchmarks/grids/paper.toml`` (the default) and ``small.toml``;
:mod:`.scenes`
    each shape rendered once with its truth under every contour definition, noised,
    and scored pixel for pixel;
:mod:`.scoring`
    ours against the paper cell by cell, the counts (K and the strict count) and the
    ranking rule of conditions and CSM settings alike;
:mod:`.conditions`
    Sobel and Canny on every scene, one row per condition;
:mod:`.csm_search`
    the seeded search for CSM's setting under the best condition;

and here :func:`fit_paper`, which drives them. This package knows no report and no
paper: the paper's values come in as ``target``.
"""

from __future__ import annotations

from .conditions import condition_label, condition_rows, score_scene
from .csm_search import fit_csm
from .grid import Grid, grid_names, load_grid
from .scoring import METHODS, METRICS, SHAPES, check_target, rank, rank_key, summarize

__all__ = [
    "METHODS",
    "METRICS",
    "SHAPES",
    "Grid",
    "condition_label",
    "fit_paper",
    "grid_names",
    "load_grid",
    "rank_key",
]


def fit_paper(grid: Grid, target: dict, *, executor=None, progress: bool = False) -> dict:
    """Score every condition of ``grid`` against ``target`` and fit CSM under the best.

    Parameters
    ----------
    grid : Grid
        From :func:`load_grid`.
    target : dict
        The values to reproduce: ``target[shape][method][metric]`` for every shape of
        :data:`SHAPES`, method ``"sobel"``, ``"canny"`` (and ``"csm"`` for the CSM fit,
        skipped without it) and metric of :data:`METRICS`.
    executor : benchmarks.running.executor.Executor, optional
        Where the scenes are scored (default: this process). Results do not depend on
        it: every task is a pure function of its inputs.
    progress : bool, optional
        Show tqdm progress bars.

    Returns
    -------
    dict
        ``rows`` (one per condition, in grid order: the condition, each compared value,
        ``reproduced``, ``reproduced_strict`` and ``abs_error_sum``), ``best`` (the
        condition ranked first, its cells of ours against the paper, ``reproduced`` and
        ``reproduced_strict`` of ``cells_compared``), ``rule``, ``tolerance``,
        ``relative_tolerance``, ``strict_rule``, ``grid`` and ``csm`` (the CSM fit under
        the best condition, with the same counts, its bounds, ``seams``,
        ``threshold_mode`` and image ``size``; or None).
    """
    from tqdm.auto import tqdm

    from benchmarks.running.executor import LocalExecutor

    check_target(target, METHODS)
    executor = LocalExecutor(workers=1) if executor is None else executor
    thinnings = list(grid.sobel_thinning)
    tasks = [
        (shape, size, sigma, seed, list(grid.contours), thinnings)
        for size in grid.sizes
        for sigma in grid.noise_sigmas
        for shape in SHAPES
        for seed in grid.seeds
    ]
    scored = {}
    with tqdm(total=len(tasks), desc="fit-paper scenes", unit="scene", disable=not progress) as bar:
        for i, result in executor.imap_unordered(score_scene, tasks):
            shape, size, sigma, seed = tasks[i][:4]
            scored[(shape, size, sigma, seed)] = result
            bar.update(1)
    rows = condition_rows(grid, scored, target)
    best = min(rows, key=lambda r: rank(r["row"], r["row"]["index"]))
    has_csm = all("csm" in target.get(shape, {}) for shape in SHAPES)
    if has_csm:
        check_target(target, ("csm",))
    return {
        "rule": "most values within the tolerance, then the smallest sum of absolute errors, "
        "then the first in grid order",
        "tolerance": grid.tolerance,
        "relative_tolerance": grid.relative_tolerance,
        "strict_rule": f"within {grid.tolerance:g} and within "
        f"{100 * grid.relative_tolerance:g}% of the paper's value",
        "grid": grid.to_dict(),
        "rows": [r["row"] for r in rows],
        "best": {
            "conditions": best["condition"],
            "label": condition_label(best["condition"]),
            **summarize(best["cells"]),
            "cells_compared": len(best["cells"]),
            "cells": best["cells"],
        },
        "csm": fit_csm(grid, best["condition"], target, executor, progress) if has_csm else None,
    }
