"""The CSM setting search, under the best condition: the settings that reproduce most
of the paper's CSM values, by the ranking rule of :mod:`.scoring`.
"""

from __future__ import annotations

import functools

import numpy as np

from csm.options import DEFAULT_BOUNDS

from .grid import Grid
from .scenes import pixel_pr, render_scene
from .scoring import METRICS, SHAPES, compare_cells, rank, summarize

__all__ = ["fit_csm"]


#: The CSM search: half the budget random settings, the rest in rounds of ROUND
#: perturbations of the PARENTS best so far. A perturbation changes one gene of one
#: configuration: a block side by +-1 to +-STEP, or the threshold by a factor
#: exp(N(0, SPREAD)); CSM's scores jump with its block grid, so smaller steps than a
#: whole new setting are what refines. Rounds are drawn from the one seeded generator
#: after the previous round is scored, so the search is the same for any worker count.
ROUND, PARENTS, STEP, SPREAD = 20, 5, 2, 0.1


def _random_setting(rng, configs: int) -> list[tuple[int, int, float]]:
    bounds = DEFAULT_BOUNDS["raw"]
    return [
        (
            int(rng.integers(bounds["m"][0], bounds["m"][1] + 1)),
            int(rng.integers(bounds["n"][0], bounds["n"][1] + 1)),
            round(float(rng.uniform(*bounds["threshold"])), 3),
        )
        for _ in range(configs)
    ]


def _perturbed(rng, setting) -> list[tuple[int, int, float]]:
    bounds = DEFAULT_BOUNDS["raw"]
    setting = [list(config) for config in setting]
    config, gene = int(rng.integers(len(setting))), int(rng.integers(3))
    value = setting[config][gene]
    if gene == 2:
        value = value * float(np.exp(rng.normal(0, SPREAD)))
        setting[config][2] = round(float(np.clip(value, *bounds["threshold"])), 3)
    else:
        step = int(rng.integers(1, STEP + 1)) * (1 if rng.random() < 0.5 else -1)
        setting[config][gene] = int(np.clip(value + step, *bounds["mn"[gene]]))
    return [tuple(config) for config in setting]


def _csm_search(grid: Grid, score, progress: bool) -> list[tuple]:
    """Every setting tried, in order, with its rank key: ``[(key, setting, cells), ...]``.

    ``score`` maps a list of settings to their cells against the target.
    """
    from tqdm.auto import tqdm

    rng = np.random.default_rng(grid.csm_seed)
    tried: list[tuple] = []
    batch = [_random_setting(rng, grid.csm_configs) for _ in range(max(1, grid.csm_budget // 2))]
    with tqdm(
        total=grid.csm_budget, desc="fit-paper csm", unit="setting", disable=not progress
    ) as bar:
        while batch:
            for setting, cells in zip(batch, score(batch), strict=True):
                tried.append((rank(summarize(cells), len(tried)), setting, cells))
            bar.update(len(batch))
            parents = [t[1] for t in sorted(tried, key=lambda t: t[0])[:PARENTS]]
            count = min(ROUND, grid.csm_budget - len(tried))
            batch = [_perturbed(rng, parents[i % len(parents)]) for i in range(count)]
    return tried


@functools.lru_cache(maxsize=2)
def _csm_scenes(size: int, sigma: float, contour: str, seeds: tuple) -> dict:
    """Each shape's (image, truth) pairs, built once per process and condition."""
    return {
        shape: [
            (image, truths[contour])
            for image, truths in (render_scene(shape, size, sigma, s, [contour]) for s in seeds)
        ]
        for shape in SHAPES
    }


def _score_csm(task) -> dict:
    """Mean CSM precision and recall per shape of one setting.

    ``task`` = ``(setting, size, sigma, contour, seeds)``: the scenes are rebuilt in the
    worker (and cached there) rather than shipped with every task.
    """
    import baselines

    setting, *condition = task
    detector = baselines.get("csm", configs=[list(c) for c in setting])
    values = {}
    for shape, pairs in _csm_scenes(*condition).items():
        pr = np.mean([pixel_pr(detector.detect(image), truth) for image, truth in pairs], axis=0)
        values[shape] = {"csm": dict(zip(METRICS, pr.tolist(), strict=True))}
    return values


def fit_csm(grid: Grid, condition: dict, target: dict, executor, progress: bool) -> dict:
    """The CSM setting ranked first under ``condition``, and how it was searched for
    (the ``csm`` entry of :func:`benchmarks.studies.fit_paper.fit_paper`'s result)."""

    where = (condition["size"], condition["noise_sigma"], condition["contour"], grid.seeds)

    def score(settings):
        values = executor.map(_score_csm, [(setting, *where) for setting in settings])
        return [compare_cells(v, target, ("csm",), grid) for v in values]

    import baselines

    _, setting, cells = min(_csm_search(grid, score, progress), key=lambda t: t[0])
    params = baselines.get("csm", configs=[list(c) for c in setting]).params
    return {
        "search": f"seeded search over csm.optimize.DEFAULT_BOUNDS['raw'] (the GA's ranges): "
        f"half the budget random settings, then rounds of {ROUND} perturbations of the "
        f"{PARENTS} best, each of one gene (a side +-1 to +-{STEP}, or the threshold "
        f"x exp(N(0, {SPREAD})))",
        "bounds": {k: list(v) for k, v in DEFAULT_BOUNDS["raw"].items()},
        "threshold_mode": params["threshold_mode"],
        "seams": params["seams"],
        "size": condition["size"],
        "rule": "most values within the tolerance, then the smallest sum of absolute "
        "errors, then the first tried",
        "budget": grid.csm_budget,
        "configs_per_setting": grid.csm_configs,
        "seed": grid.csm_seed,
        "best": {
            "configs": [list(c) for c in setting],
            **summarize(cells),
            "cells_compared": len(cells),
            "cells": cells,
        },
    }
