"""The optimiser comparison: GA, differential evolution and random search on one budget.

:func:`run_comparison` runs :func:`csm.optimize` once per (fitness, optimiser) of a
profile's ``[optimizers]`` section on the same synthetic scenes, seed and budget, and
writes ``optimizers.json`` (the report's optimiser section reads it):

``records``
    best fitness so far against evaluations, one record per history row of every run:
    ``{"optimizer", "fitness", "evaluations", "best"}``;
``final``
    ``final[fitness][optimizer]``, one entry per run: ``best`` (the fitness reached),
    ``evaluations``, ``elapsed_s``, the optimum (``configs``, ``threshold_mode``,
    ``seams``), ``cosine``, the mean cosine of its contour map with the image, beside
    ``default_cosine``, that of CSM's default setting (``baselines.get("csm")``),
    ``initial_cosine``, that of the best of the run's initial population (where the
    search started; None if the constraint rejected it all), and
    ``scores``, its mean precision, recall and F1 on the scenes: pixel-exact against
    the Canny reference of the paper's fitness (``reference``) and against the ground
    truth (``truth``), and with 1 px tolerance against the ground truth
    (``truth_tolerance_1px``, the truth fitness);
``settings``
    the section, the image size and the scenes, and ``key``, the hash of everything
    that determines the file: a rerun with the same key reuses it.

``csm-bench optimize --compare`` runs the same comparison on one image
(:func:`run_optimizers`, :func:`comparison_summary`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from bench_common.results.optimizers import OPTIMIZERS_FILE, read_optimizers, write_optimizers
from benchmarks.running.cache_key import cache_key, code_hash
from benchmarks.running.profiles import OptimizerSpec

__all__ = ["comparison_summary", "run_comparison", "run_optimizers"]


def run_optimizers(image, optimizers, settings: dict, *, progress: bool = True) -> list:
    """:func:`csm.optimize` of ``image`` with each optimiser and the same ``settings``.

    Returns the results in the order of ``optimizers``; with ``progress``, a progress
    bar per run that opens at its first generation (so argument errors print alone).
    """
    from tqdm.auto import tqdm

    import csm

    results = []
    for name in optimizers:
        bars = []

        def advance(_row, name=name, bars=bars):
            if not bars:
                total = settings.get("generations", 50)
                bars.append(tqdm(total=total, desc=f"optimize ({name})", unit="gen"))
            bars[0].update()

        try:
            results.append(
                csm.optimize(
                    image, optimizer=name, callback=advance if progress else None, **settings
                )
            )
        finally:
            for bar in bars:
                bar.close()
    return results


def _as_list(value) -> list:
    return list(value) if isinstance(value, list) else [value]


def _mean(scores: list[dict]) -> dict:
    return {k: float(np.mean([s[k] for s in scores])) for k in ("precision", "recall", "f1")}


def _run_entry(result, images, targets: dict, default_cosine: float) -> dict:
    """``final[fitness][optimizer]``: what the run reached and how its optimum scores."""
    import csm
    from benchmarks.metrics import cosine_similarity

    options = {"threshold_mode": result.threshold_mode, "seams": result.seams}

    def maps_of(configs) -> list:
        return [csm.combined_edges(image, configs, **options) for image in images]

    def mean_cosine(maps) -> float:
        return float(np.mean([cosine_similarity(e, i) for e, i in zip(maps, images)]))

    maps = maps_of(result.configs)
    initial = result.initial
    return {
        "best": result.fitness,
        "evaluations": result.evaluations,
        "elapsed_s": result.elapsed_s,
        "configs": [c.to_dict() for c in result.configs],
        "threshold_mode": result.threshold_mode,
        "seams": result.seams,
        "cosine": mean_cosine(maps),
        "default_cosine": default_cosine,
        # Where the search started: the best of its initial population.
        "initial_cosine": None if initial is None else mean_cosine(maps_of(initial["configs"])),
        "scores": {
            name: _mean([score(e, t) for e, t in zip(maps, found, strict=True)])
            for name, (found, score) in targets.items()
        },
    }


def comparison_summary(results, images, *, truths=None, references=None) -> dict:
    """``records`` and ``final`` of ``optimizers.json`` for :func:`csm.optimize` results.

    Parameters
    ----------
    results : list of csm.OptimizeResult
        Runs on ``images`` (one image or a list), at most one per (fitness, optimiser).
    images : array_like or list of array_like
        What they ran on.
    truths : array_like or list of array_like, optional
        Ground-truth contours of the images; without them ``scores`` holds only the
        scores against the reference.
    references : array_like or list of array_like, optional
        The reference contours of the paper's fitness; by default Canny's with MATLAB's
        thresholds, as :func:`csm.optimize` takes them.
    """
    import baselines
    import csm
    from benchmarks.metrics import boundary_scores, cosine_similarity, pixel_scores
    from csm.fitness import canny_reference

    images = _as_list(images)
    if references is None:
        references = [canny_reference(image) for image in images]
    targets = {"reference": (_as_list(references), pixel_scores)}
    if truths is not None:
        targets["truth"] = (_as_list(truths), pixel_scores)
        targets["truth_tolerance_1px"] = (
            _as_list(truths),
            lambda edges, truth: boundary_scores(edges, truth, max_dist=1.0),
        )
    default = baselines.get("csm")  # the setting the optimum is compared with
    default_cosine = float(np.mean([cosine_similarity(default.detect(i), i) for i in images]))
    final: dict = {}
    for r in results:
        entry = _run_entry(r, images, targets, default_cosine)
        final.setdefault(r.fitness_name, {})[r.optimizer] = entry
    records = [
        {**record, "fitness": r.fitness_name}
        for r in results
        for record in csm.convergence_records(r)
    ]
    return {"records": records, "final": final}


def _scenes(spec: OptimizerSpec, size) -> tuple[list, list]:
    import synthetic

    scenes = [
        synthetic.make_scene(shape, size=size, seed=seed)
        for shape in spec.shapes
        for seed in spec.scene_seeds
    ]
    return [s.image for s in scenes], [s.contour for s in scenes]


def _settings(spec: OptimizerSpec, size) -> dict:
    return {**spec.to_dict(), "size": list(size)}


def run_comparison(spec: OptimizerSpec, *, size, out, force: bool = False, progress=True) -> dict:
    """Run the comparison of ``spec`` on scenes of ``size`` into ``out/optimizers.json``.

    Returns
    -------
    dict
        ``{"path": Path, "computed": bool}``: ``computed`` is false when the file held
        the results of the same settings and code (and ``force`` was not given).
    """
    path = Path(out) / OPTIMIZERS_FILE
    settings = _settings(spec, size)
    key = cache_key(code=code_hash(), params=settings, model="", inputs={}, cpu="")
    if not force and _cached_key(path) == key:
        return {"path": path, "computed": False}
    import csm

    images, truths = _scenes(spec, tuple(size))
    results = []
    options = {
        "configs": spec.configs,
        "population": spec.population,
        "generations": spec.generations,
        "seed": spec.seed,
    }
    for fitness in spec.fitnesses:
        truth = truths if fitness == "truth" else None
        # Untimed: the first run in a process compiles the kernels; no optimiser pays for it.
        csm.optimize(
            images, fitness=fitness, truth=truth, configs=spec.configs, population=5, generations=1
        )
        results += run_optimizers(
            images,
            spec.optimizers,
            {**options, "fitness": fitness, "truth": truth},
            progress=progress,
        )
    data = {
        **comparison_summary(results, images, truths=truths),
        "settings": {**settings, "key": key},
    }
    write_optimizers(data, out)
    return {"path": path, "computed": True}


def _cached_key(path: Path) -> str | None:
    """The key recorded in an ``optimizers.json``, None if there is none to read."""
    try:
        return read_optimizers(path).get("settings", {}).get("key")
    except (OSError, ValueError):  # none, or not one to trust: computed again
        return None
