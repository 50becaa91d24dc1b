"""The paper's "rational values": CSM defaults chosen by its GA and fitness, without ground truth.

Section 5 of the paper concludes that per-image optimisation is too slow for real use
and that "rational values" of the submatrix sizes and thresholds, obtained beforehand
from images characteristic of the navigation conditions of a blind person, should be
used instead. This script makes that choice with the paper's own procedure: its genetic
algorithm (:func:`csm.optimize`) and its fitness, 0.7 x the cosine between the contour
map and the image plus 0.3 x the pixel F1 against the image's Canny contours (MATLAB's
automatic thresholds), averaged over tuning images. One set of configurations is chosen
for all of them.

The tuning images are synthetic scenes that no profile evaluates: the paper's three
shapes (rectangle, triangle, circle) and the navigation scenes (staircase, door; the
paper's figures are stairs), drawn with seeds 1000+ (the profiles' evaluation and tuning
seeds are below), clean (:data:`NOISE`). Candidate structures are
searched separately: the paper's pairing of an m x n block with an n x m block at one
threshold, and two free configurations, each with and without seams; the rule below
picks one by paper fitness.

No ground truth enters the choice: the GA and the rule see the images only. The true
contours of the tuning scenes are read afterwards, to record each candidate's tolerance
F1 as information (``information_tol_f1``), never to choose.

Usage::

    csm-bench tune-defaults [--out baselines/presets/paper-ga.json] [--quick]
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

SHAPES = ("rectangle", "triangle", "circle", "staircase", "door")
SEEDS = (1000, 1001, 1002)
#: Tuning seeds start here: every seed of the shipped profiles is below.
MIN_SEED = 1000
#: Clean images: the paper ran its GA on clean test images, and under noise its fitness
#: rewards maps that flag every pixel (see baselines/presets/README.md).
NOISE = (0,)  # Gaussian sigma, gray levels
SIZE = (256, 256)
POPULATION, GENERATIONS, SEED = 50, 50, 0
BOUNDS = {"size": (2, 32), "threshold": (1.0, 500.0)}
PAPER_FITNESS = (
    "paper: 0.7 x cosine(contour map, image) + 0.3 x pixel F1 against the image's Canny "
    "contours (MATLAB's automatic thresholds), mean over the tuning images"
)
#: The paper's pairing is kept unless two free configurations beat it by this much.
FREE_MARGIN = 0.01
DEFAULT_OUT = Path(__file__).resolve().parents[2] / "baselines" / "presets" / "paper-ga.json"


class Variant(NamedTuple):
    """A structure the GA searches.

    ``configs`` configurations are searched (each paired with its transpose when
    ``symmetric``); only ``eligible`` variants can become the preset, the others are
    recorded for comparison.
    """

    name: str
    configs: int
    symmetric: bool
    seams: bool
    eligible: bool


#: Structure name -> (configurations searched, symmetric, eligible). Every eligible
#: structure yields two configurations, and they must differ: a pairing with m == n
#: would be one block twice. ``single`` is the plain submatrix method, for the record.
STRUCTURES = {"paired": (1, True, True), "free": (2, False, True), "single": (1, False, False)}


def build_variants(structures=tuple(STRUCTURES)) -> list[Variant]:
    """Every structure of ``structures`` without and with seams."""
    unknown = [s for s in structures if s not in STRUCTURES]
    if unknown:
        raise ValueError(f"Invalid structures. Should be among {tuple(STRUCTURES)}. Got: {unknown}")
    found = []
    for name in structures:
        configs, symmetric, eligible = STRUCTURES[name]
        for seams in (False, True):
            label = name + ("+seams" if seams else "")
            found.append(Variant(label, configs, symmetric, seams, eligible))
    return found


#: paired, paired+seams, free, free+seams, single, single+seams.
VARIANTS = tuple(build_variants())


def tuning_scenes(shapes=SHAPES, seeds=SEEDS, noise=NOISE, size=SIZE) -> list[dict]:
    """The scenes as ``{"shape", "seed", "sigma", "image", "contour"}``.

    Raises
    ------
    ValueError
        If a seed is below :data:`MIN_SEED` (those are the profiles' scenes).
    """
    import synthetic

    low = [s for s in seeds if s < MIN_SEED]
    if low:
        raise ValueError(
            f"Invalid seeds. Should be >= {MIN_SEED} (lower seeds are the profiles' "
            f"scenes). Got: {low}"
        )
    scenes = []
    for shape in shapes:
        for seed in seeds:
            scene = synthetic.make_scene(shape, size=size, seed=seed)
            for sigma in noise:
                image = synthetic.degrade(scene.image, "gaussian_noise", sigma, seed=seed)
                scenes.append(
                    {
                        "shape": shape,
                        "seed": seed,
                        "sigma": sigma,
                        "image": image,
                        "contour": scene.contour,
                    }
                )
    return scenes


def _distinct(configs) -> bool:
    """The constraint of the eligible variants: no configuration twice."""
    return len(set(configs)) == len(configs)


def optimize_options(variant: Variant, *, population, generations, workers=None) -> dict:
    """Keyword arguments of :func:`csm.optimize` for ``variant``: the paper's fitness.

    Neither ``truth`` nor anything derived from it is among them.
    """
    return {
        "fitness": "paper",
        "configs": variant.configs,
        "symmetric": variant.symmetric,
        "seams": variant.seams,
        "threshold_mode": "raw",
        "bounds": BOUNDS,
        "population": population,
        "generations": generations,
        "seed": SEED,
        "workers": workers,
        "constraint": _distinct if variant.eligible else None,
    }


def choose(candidates) -> dict:
    """The rule: the paired variant with the best fitness, or a free one clearly better.

    ``candidates`` are dicts with ``eligible``, ``symmetric`` and ``fitness``; ties go
    to the first.
    """
    eligible = [c for c in candidates if c["eligible"]]
    if not eligible:
        raise ValueError("Invalid candidates. Should hold at least one eligible variant. Got: none")
    paired = [c for c in eligible if c["symmetric"]]
    free = [c for c in eligible if not c["symmetric"]]
    best = max(paired or free, key=lambda c: c["fitness"])
    if free and paired:
        best_free = max(free, key=lambda c: c["fitness"])
        if best_free["fitness"] > best["fitness"] + FREE_MARGIN:
            best = best_free
    return best


def _means(rows, value, key) -> dict:
    """Mean of ``row[value]`` for each value of ``row[key]``, in order of appearance."""
    return {
        str(v): float(np.mean([r[value] for r in rows if r[key] == v]))
        for v in dict.fromkeys(r[key] for r in rows)
    }


def paper_scores(configs, scenes, references, *, seams) -> dict:
    """The paper's fitness of ``configs`` on every scene, with ``benchmarks.metrics``.

    Reads each scene's image only (and its Canny reference); ``density`` is the
    fraction of the pixels the map flags.
    """
    import csm
    from benchmarks.metrics import cosine_similarity, pixel_scores

    rows = []
    for s, reference in zip(scenes, references, strict=True):
        edges = csm.combined_edges(s["image"], configs, threshold_mode="raw", seams=seams)
        cosine = cosine_similarity(edges, s["image"])
        canny_f1 = pixel_scores(edges, reference)["f1"]
        rows.append(
            {
                "shape": s["shape"],
                "seed": s["seed"],
                "sigma": s["sigma"],
                "fitness": 0.7 * cosine + 0.3 * canny_f1,
                "cosine": cosine,
                "canny_f1": canny_f1,
                "density": float(np.count_nonzero(edges) / edges.size),
            }
        )
    return {
        "fitness": float(np.mean([r["fitness"] for r in rows])),
        "cosine": float(np.mean([r["cosine"] for r in rows])),
        "canny_f1": float(np.mean([r["canny_f1"] for r in rows])),
        "density": float(np.mean([r["density"] for r in rows])),
        "by_shape": _means(rows, "fitness", "shape"),
        "by_noise_sigma": _means(rows, "fitness", "sigma"),
        "per_scene": rows,
    }


def information_tol_f1(configs, scenes, *, seams) -> dict:
    """Tolerance F1 (1 px) against the true contours: information, never a choice."""
    import csm
    from benchmarks.metrics import boundary_scores

    rows = []
    for s in scenes:
        edges = csm.combined_edges(s["image"], configs, threshold_mode="raw", seams=seams)
        f1 = boundary_scores(edges, s["contour"], max_dist=1.0)["f1"]
        rows.append({"shape": s["shape"], "sigma": s["sigma"], "tol_f1": f1})
    return {
        "mean_tol_f1": float(np.mean([r["tol_f1"] for r in rows])),
        "by_shape": _means(rows, "tol_f1", "shape"),
        "by_noise_sigma": _means(rows, "tol_f1", "sigma"),
    }


def search(images, references, *, variants, population, generations, workers=None, progress=True):
    """Run the GA for every variant on the images: one candidate dict per variant.

    Sees the images and their Canny references, nothing else.
    """
    from tqdm.auto import tqdm

    import csm

    candidates = []
    for variant in variants:
        options = optimize_options(
            variant, population=population, generations=generations, workers=workers
        )
        with tqdm(
            total=generations, desc=f"tune {variant.name}", unit="gen", disable=not progress
        ) as bar:
            res = csm.optimize(
                images, reference=references, callback=lambda _row, bar=bar: bar.update(), **options
            )
        candidates.append(
            {
                "variant": variant.name,
                "symmetric": variant.symmetric,
                "seams": variant.seams,
                "eligible": variant.eligible,
                "configs": [c.to_dict() for c in res.configs],
                "fitness": res.fitness,
                "evaluations": res.evaluations,
                "elapsed_s": round(res.elapsed_s, 2),
            }
        )
    return candidates


def _describe(scenes) -> dict:
    """What the tuning scenes are, read from the scenes themselves."""
    return {
        "shapes": list(dict.fromkeys(s["shape"] for s in scenes)),
        "seeds": list(dict.fromkeys(s["seed"] for s in scenes)),
        "size": list(scenes[0]["image"].shape[:2]),
        "degradation": {
            "kind": "gaussian_noise",
            "levels": list(dict.fromkeys(s["sigma"] for s in scenes)),
        },
        "count": len(scenes),
    }


def tune(
    scenes=None,
    *,
    population=POPULATION,
    generations=GENERATIONS,
    variants=VARIANTS,
    workers=None,
    progress=True,
) -> dict:
    """Run the GA for every variant, apply the rule and return the preset document.

    Parameters
    ----------
    scenes : list of dict, optional
        Tuning scenes as :func:`tuning_scenes` returns them (default: those). The choice
        reads their ``"image"`` only; their ``"contour"`` feeds the information fields.
    population, generations : int, optional
        The GA's budget per variant.
    variants : sequence of Variant, optional
        The structures searched (:func:`build_variants`).
    workers : int, optional
        Fitness worker processes of :func:`csm.optimize`.
    progress : bool, optional
        Show a progress bar per variant.

    Returns
    -------
    dict
        JSON-able: ``configs``, ``threshold_mode`` and ``seams`` (the preset), the
        procedure, the scenes, the paper fitness of the choice and of every candidate,
        and, labelled as such, their tolerance F1 against the true contours.
    """
    from csm.fitness import canny_reference

    scenes = tuning_scenes() if scenes is None else scenes
    if not scenes:
        raise ValueError("Invalid scenes. Should hold at least one scene. Got: []")
    images = [s["image"] for s in scenes]
    references = [canny_reference(image) for image in images]
    candidates = search(
        images,
        references,
        variants=variants,
        population=population,
        generations=generations,
        workers=workers,
        progress=progress,
    )
    best = choose(candidates)
    check = paper_scores(best["configs"], scenes, references, seams=best["seams"])
    if not np.isclose(check["fitness"], best["fitness"], rtol=0, atol=1e-9):
        raise RuntimeError(
            f"GA fitness {best['fitness']} disagrees with benchmarks.metrics {check['fitness']}"
        )
    # Recorded after the choice is made, and only as information.
    for c in candidates:
        c["density"] = paper_scores(c["configs"], scenes, references, seams=c["seams"])["density"]
        c["information_tol_f1"] = information_tol_f1(c["configs"], scenes, seams=c["seams"])[
            "mean_tol_f1"
        ]
    return {
        "configs": best["configs"],
        "threshold_mode": "raw",
        "seams": best["seams"],
        "note": "chosen without ground truth by benchmarks/studies/tune_defaults.py; "
        "see baselines/presets/README.md",
        "procedure": {
            "script": "benchmarks/studies/tune_defaults.py",
            "optimizer": "ga (csm.optimize)",
            "fitness": PAPER_FITNESS,
            "ground_truth": "not used for the choice",
            "population": population,
            "generations": generations,
            "seed": SEED,
            "bounds": {k: list(v) for k, v in BOUNDS.items()},
            "variant": best["variant"],
            "rule": "the paper's pairing (m x n with n x m, one threshold, m != n) with the "
            "highest paper fitness, unless two free distinct configurations beat it by more "
            f"than {FREE_MARGIN}; one-configuration variants are recorded for comparison",
        },
        "tuning_scenes": _describe(scenes),
        "fitness": best["fitness"],
        "scores": check,
        "information": {
            "note": "tolerance F1 (1 px) against the tuning scenes' true contours: "
            "recorded after the choice, not used for it",
            **information_tol_f1(best["configs"], scenes, seams=best["seams"]),
        },
        "candidates": candidates,
    }
