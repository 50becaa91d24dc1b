"""Search for the conditions under which the paper's Table 1 comes out.

The paper does not say how its ground truth was drawn, how large its images were or
whether they were noisy. :func:`fit_paper` scores Sobel and Canny at MATLAB's defaults,
pixel for pixel, on the three shapes under every condition of a grid (ground-truth
contour definition x image size x Gaussian noise sigma x Sobel thinning), each value the
mean over the grid's seeds, and counts how many of the paper's 12 Sobel and Canny
precision and recall values each condition reproduces within the tolerance. Under the
best condition it then searches CSM's block sizes and threshold for the setting that
reproduces most of the paper's CSM values.

Ranking rule (conditions and CSM settings alike): most values within the tolerance,
then the smallest sum of absolute errors over the values compared, then the first in
grid order. Beside that count K, a stricter one is reported (not ranked on): the values
also within ``relative_tolerance`` of the paper's value, relative to it, since an
absolute tolerance says little about a paper value smaller than itself (the paper's
Canny precisions of 0.0034 to 0.0065).

The grid is a TOML file (:func:`load_grid`), shipped as ``benchmarks/grids/paper.toml``
(the default) and ``small.toml``::

    contours = ["inner4", "perim8", "outer", "band2"]   # synthetic.CONTOURS
    sizes = [256, 512, 1024]          # square images, side in pixels
    noise_sigmas = [0, 5, 10]         # Gaussian noise sigma, gray levels, in [0, 255]
    sobel_thinning = [true, false]
    seeds = [0, 1, 2]                 # scene seeds; the mean over them is compared
    tolerance = 0.01                  # in (0, 1): |ours - paper| <= tolerance is reproduced
    relative_tolerance = 0.25         # in (0, 1]: the strict count, also <= 0.25 x paper
    [csm]
    budget = 300                      # settings evaluated by the seeded random search
    configs = 2                       # (m, n, threshold) configurations per setting
    seed = 0

This module knows no report and no paper: the paper's values come in as ``target``.
"""

from __future__ import annotations

import functools
import os
import sys
import zlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

import numpy as np

from bench_common.checks import check_number
from bench_common.naming import unknown_name_error
from bench_common.results.fit_paper import CONDITION_KEYS
from csm.optimize import DEFAULT_BOUNDS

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

#: The shapes, detector rows and metrics of the paper's Table 1 that are compared.
SHAPES = ("rectangle", "triangle", "circle")
METHODS = ("sobel", "canny")
METRICS = ("precision", "recall")
NOISE = "gaussian_noise"

_TOP_KEYS = {
    "contours",
    "sizes",
    "noise_sigmas",
    "sobel_thinning",
    "seeds",
    "tolerance",
    "relative_tolerance",
    "csm",
}
_CSM_KEYS = {"budget", "configs", "seed"}
#: Largest image side of a grid: a 4096 x 4096 scene already takes seconds per detector.
MAX_SIDE = 4096
MAX_BUDGET = 100_000
#: Largest noise sigma of a grid, in gray levels: the whole range of an 8-bit image.
MAX_NOISE_SIGMA = 255


@dataclass(frozen=True)
class Grid:
    """A validated fit-paper grid (see the module docstring for the keys)."""

    contours: tuple[str, ...]
    sizes: tuple[int, ...]
    noise_sigmas: tuple[float, ...]
    sobel_thinning: tuple[bool, ...]
    seeds: tuple[int, ...]
    tolerance: float
    relative_tolerance: float
    csm_budget: int
    csm_configs: int
    csm_seed: int
    source: str

    def conditions(self) -> list[dict]:
        """Every condition, in grid order."""
        return [
            {"contour": c, "size": s, "noise_sigma": n, "sobel_thinning": t}
            for c in self.contours
            for s in self.sizes
            for n in self.noise_sigmas
            for t in self.sobel_thinning
        ]

    def to_dict(self) -> dict:
        return {
            "contours": list(self.contours),
            "sizes": list(self.sizes),
            "noise_sigmas": list(self.noise_sigmas),
            "sobel_thinning": list(self.sobel_thinning),
            "seeds": list(self.seeds),
            "tolerance": self.tolerance,
            "relative_tolerance": self.relative_tolerance,
            "csm": {"budget": self.csm_budget, "configs": self.csm_configs, "seed": self.csm_seed},
            "source": self.source,
        }


def grid_names() -> list[str]:
    """Names of the grids shipped with the package."""
    folder = resources.files("benchmarks") / "grids"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def _fail(source: str, message: str) -> ValueError:
    return ValueError(f"Invalid grid {source}: {message}")


def _list(data: dict, key: str, source: str, check) -> tuple:
    values = data.get(key)
    if not isinstance(values, list) or not values:
        raise _fail(source, f"{key!r} should be a non-empty list. Got: {values!r}")
    out = tuple(check(v) for v in values)
    if len(set(out)) != len(out):
        raise _fail(source, f"{key!r} has repeated values. Got: {values!r}")
    return out


def _int(value, key: str, source: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise _fail(source, f"{key!r} should hold integers in [{low}, {high}]. Got: {value!r}")
    return value


def _fraction(value, key: str, source: str, *, closed: bool) -> float:
    """A number in (0, 1), or (0, 1] with ``closed``."""
    try:
        number = float(check_number(value, name=key, positive=True))
    except ValueError:
        number = 0.0
    if not 0 < number < 1 and not (closed and number == 1):
        interval = "(0, 1]" if closed else "(0, 1)"
        raise _fail(source, f"{key!r} should be a number in {interval}. Got: {value!r}")
    return number


def _read(grid) -> tuple[str, str]:
    """``(source, text)`` of a grid. A shipped name is the shipped grid, whatever the
    working directory holds; the argument is a file when it has a path separator or
    ends in ``.toml``, or when it names no shipped grid and a file has that name."""
    grid = str(grid)
    names = grid_names()
    is_path = grid.endswith(".toml") or any(sep and sep in grid for sep in (os.sep, os.altsep))
    if is_path or (grid not in names and Path(grid).exists()):
        path = Path(grid)
        if path.is_dir():
            raise ValueError(f"Invalid grid: a directory, not a TOML file. Got: {grid!r}")
        if not path.is_file():
            raise ValueError(f"Invalid grid: no such file {grid!r}")
        try:
            return str(path), path.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            raise _fail(str(path), f"not UTF-8 text: {exc.reason} at byte {exc.start}") from None
    if grid not in names:
        raise unknown_name_error("grid", grid, names)
    text = (resources.files("benchmarks") / "grids" / f"{grid}.toml").read_text("utf-8")
    return f"'{grid}' (shipped)", text


def _check_keys(table: dict, allowed: set, where: str, source: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise _fail(
            source,
            f"unknown key {unknown[0]!r} in {where} (value {table[unknown[0]]!r}). "
            f"Allowed keys: {', '.join(sorted(allowed))}",
        )


def load_grid(grid="paper") -> Grid:
    """Load and validate a grid by shipped name (``paper``, ``small``) or TOML path.

    Raises
    ------
    ValueError
        For an unknown name, an unreadable or malformed file, or an unknown or invalid
        key, naming the key, the value and the file.
    """
    import synthetic

    source, text = _read(grid)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _fail(source, f"not valid TOML: {exc}") from None
    _check_keys(data, _TOP_KEYS, "the top level", source)

    def contour(value):
        if not isinstance(value, str) or value not in synthetic.CONTOURS:
            error = unknown_name_error("contour", value, synthetic.CONTOURS)
            raise _fail(source, f"'contours': {error}")
        return value

    def sigma(value):
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not 0 <= value <= MAX_NOISE_SIGMA
        ):
            raise _fail(
                source,
                f"'noise_sigmas' should hold numbers in [0, {MAX_NOISE_SIGMA}] (gray levels). "
                f"Got: {value!r}",
            )
        try:
            synthetic.degrade(np.zeros((8, 8), np.uint8), NOISE, value)
        except ValueError as exc:
            raise _fail(source, f"'noise_sigmas': {exc}") from None
        return float(value)

    def flag(value):
        if not isinstance(value, bool):
            raise _fail(source, f"'sobel_thinning' should hold true or false. Got: {value!r}")
        return value

    # An absolute tolerance of 1 or more reproduces every precision and recall.
    tolerance = _fraction(data.get("tolerance", 0.01), "tolerance", source, closed=False)
    relative = _fraction(
        data.get("relative_tolerance", 0.25), "relative_tolerance", source, closed=True
    )
    csm_table = data.get("csm", {})
    if not isinstance(csm_table, dict):
        raise _fail(source, f"'csm' should be a table. Got: {csm_table!r}")
    _check_keys(csm_table, _CSM_KEYS, "[csm]", source)
    return Grid(
        contours=_list(data, "contours", source, contour),
        sizes=_list(data, "sizes", source, lambda v: _int(v, "sizes", source, 8, MAX_SIDE)),
        noise_sigmas=_list(data, "noise_sigmas", source, sigma),
        sobel_thinning=_list(data, "sobel_thinning", source, flag),
        seeds=_list(data, "seeds", source, lambda v: _int(v, "seeds", source, 0, 2**32 - 1)),
        tolerance=tolerance,
        relative_tolerance=relative,
        csm_budget=_int(csm_table.get("budget", 300), "csm.budget", source, 1, MAX_BUDGET),
        csm_configs=_int(csm_table.get("configs", 2), "csm.configs", source, 1, 8),
        csm_seed=_int(csm_table.get("seed", 0), "csm.seed", source, 0, 2**32 - 1),
        source=source,
    )


def condition_label(condition: dict) -> str:
    """``contour=perim8 size=1024 noise_sigma=10 sobel_thinning=false``."""

    def text(value) -> str:
        if isinstance(value, bool):
            return str(value).lower()
        return f"{value:g}" if isinstance(value, float) else str(value)

    return " ".join(f"{key}={text(condition[key])}" for key in CONDITION_KEYS)


def rank_key(reproduced: int, abs_error_sum: float, index: int) -> tuple:
    """Sort key of the ranking rule: most reproduced, then least error, then grid order."""
    return (-reproduced, abs_error_sum, index)


# ---------------------------------------------------------------------------- scenes


def _noise_seed(seed: int, size: int, sigma: float, shape: str) -> int:
    """The noise's seed: a function of the scene and the level only, whoever computes it."""
    words = [seed, size, int(round(sigma * 1000)), zlib.crc32(shape.encode())]
    return int(np.random.SeedSequence(words).generate_state(1)[0])


def _scene(shape: str, size: int, sigma: float, seed: int, contours) -> tuple:
    """The (noisy) image of one scene and its truth under each contour definition.

    One render serves every definition: the three shapes are one region each, so the
    mask is their label map (:func:`synthetic.raster.contour_map`).
    """
    import synthetic
    from synthetic.raster import contour_map

    scene = synthetic.make_scene(shape, size=(size, size), seed=seed)
    labels = scene.mask.astype(np.int32)
    truths = {c: contour_map(labels, c) for c in contours}
    image = scene.image
    if sigma > 0:
        image = synthetic.degrade(image, NOISE, sigma, seed=_noise_seed(seed, size, sigma, shape))
    return image, truths


def _pr(pred, truth) -> list[float]:
    from benchmarks.metrics import pixel_scores

    scores = pixel_scores(pred, truth)
    return [scores["precision"], scores["recall"]]


def _score_scene(task) -> dict:
    """Sobel (each thinning) and Canny on one scene, scored against each contour.

    ``task`` = ``(shape, size, sigma, seed, contours, thinnings)``; returns
    ``{contour: {"sobel_thin=<bool>": [P, R], "canny": [P, R]}}``.
    """
    import baselines

    shape, size, sigma, seed, contours, thinnings = task
    image, truths = _scene(shape, size, sigma, seed, contours)
    maps = {
        f"sobel_thin={t}": baselines.get("sobel", threshold="matlab", thinning=t).detect(image)
        for t in thinnings
    }
    maps["canny"] = baselines.get("canny", thresholds="matlab").detect(image)
    return {c: {name: _pr(m, truth) for name, m in maps.items()} for c, truth in truths.items()}


# ---------------------------------------------------------------------------- scoring


def _cells(values: dict, target: dict, methods, grid: Grid) -> list[dict]:
    """Ours against the paper, one row per (shape, method, metric) of ``target``.

    ``within``: ``|ours - paper| <= grid.tolerance``; ``within_relative``: that and
    ``|ours - paper| <= grid.relative_tolerance * |paper|``.
    """
    cells = []
    for shape in SHAPES:
        for method in methods:
            for metric in METRICS:
                ours = values[shape][method][metric]
                paper = float(target[shape][method][metric])
                error = abs(ours - paper)
                cells.append(
                    {
                        "shape": shape,
                        "method": method,
                        "metric": metric,
                        "ours": ours,
                        "paper": paper,
                        "abs_error": error,
                        "within": bool(error <= grid.tolerance),
                        "within_relative": bool(
                            error <= grid.tolerance
                            and error <= grid.relative_tolerance * abs(paper)
                        ),
                    }
                )
    return cells


def _summary(cells: list[dict]) -> dict:
    """``reproduced`` (K), ``reproduced_strict`` (of those, also within the relative
    tolerance) and ``abs_error_sum`` of some cells."""
    return {
        "reproduced": sum(c["within"] for c in cells),
        "reproduced_strict": sum(c["within_relative"] for c in cells),
        "abs_error_sum": float(sum(c["abs_error"] for c in cells)),
    }


def _rank(summary: dict, index: int) -> tuple:
    return rank_key(summary["reproduced"], summary["abs_error_sum"], index)


def _check_target(target, methods) -> None:
    for shape in SHAPES:
        for method in methods:
            for metric in METRICS:
                try:
                    value = float(target[shape][method][metric])
                except (KeyError, TypeError, ValueError):
                    raise ValueError(
                        f"Invalid target. Should give {metric} of {method} on the {shape}. "
                        f"Got: {target!r}"
                    ) from None
                if not np.isfinite(value):
                    raise ValueError(f"Invalid target {shape}/{method}/{metric}. Got: {value!r}")


def _condition_rows(grid: Grid, scored: dict, target: dict) -> list[dict]:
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
        cells = _cells(values, target, METHODS, grid)
        row = {"index": index, **cond}
        row.update({f"{c['shape']}_{c['method']}_{c['metric']}": c["ours"] for c in cells})
        row.update(_summary(cells))
        rows.append({"row": row, "cells": cells, "condition": cond})
    return rows


# ---------------------------------------------------------------------------- CSM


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
                tried.append((_rank(_summary(cells), len(tried)), setting, cells))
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
            for image, truths in (_scene(shape, size, sigma, s, [contour]) for s in seeds)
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
        pr = np.mean([_pr(detector.detect(image), truth) for image, truth in pairs], axis=0)
        values[shape] = {"csm": dict(zip(METRICS, pr.tolist(), strict=True))}
    return values


def _fit_csm(grid: Grid, condition: dict, target: dict, executor, progress: bool) -> dict:

    where = (condition["size"], condition["noise_sigma"], condition["contour"], grid.seeds)

    def score(settings):
        values = executor.map(_score_csm, [(setting, *where) for setting in settings])
        return [_cells(v, target, ("csm",), grid) for v in values]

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
            **_summary(cells),
            "cells_compared": len(cells),
            "cells": cells,
        },
    }


# ---------------------------------------------------------------------------- the fit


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

    _check_target(target, METHODS)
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
        for i, result in executor.imap_unordered(_score_scene, tasks):
            shape, size, sigma, seed = tasks[i][:4]
            scored[(shape, size, sigma, seed)] = result
            bar.update(1)
    rows = _condition_rows(grid, scored, target)
    best = min(rows, key=lambda r: _rank(r["row"], r["row"]["index"]))
    has_csm = all("csm" in target.get(shape, {}) for shape in SHAPES)
    if has_csm:
        _check_target(target, ("csm",))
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
            **_summary(best["cells"]),
            "cells_compared": len(best["cells"]),
            "cells": best["cells"],
        },
        "csm": _fit_csm(grid, best["condition"], target, executor, progress) if has_csm else None,
    }
