"""The paper's "rational values": CSM defaults chosen by the GA on synthetic tuning scenes.

Section 5 of the paper concludes that per-image optimisation is too slow for real use
and that "rational values" of the submatrix sizes and thresholds, found beforehand on
images typical of the task, should be used instead. This script does that with the
paper's genetic algorithm (:func:`csm.optimize`) and the ``"truth"`` fitness: one set
of two configurations maximising the mean 1 px tolerance F1 over synthetic scenes
whose true contour is known.

The tuning scenes are the three shapes of the paper (rectangle, triangle, circle) drawn
with seeds 1000+ -- never the evaluation seeds -- under Gaussian noise of several
levels. Candidate structures are searched separately: the paper's pairing of an m x n
block with an n x m block at one threshold, and two free configurations, each with
and without seams; the best mean F1 wins, checked afterwards with
``benchmarks.metrics.boundary_scores``.

Usage::

    python -m benchmarks.tune_defaults [--out baselines/presets/rational.json] [--quick]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

SHAPES = ("rectangle", "triangle", "circle")
SEEDS = (1000, 1001, 1002)
NOISE = (0, 10, 20, 30)  # Gaussian sigma, gray levels
SIZE = (256, 256)
POPULATION, GENERATIONS, SEED = 50, 50, 0
BOUNDS = {"size": (2, 32), "threshold": (1.0, 500.0)}
#: (name, configurations searched, symmetric, seams). Every variant yields two
#: configurations, and they must differ: a pairing with m == n would be one block twice.
VARIANTS = (
    ("paired", 1, True, False),
    ("paired+seams", 1, True, True),
    ("free", 2, False, False),
    ("free+seams", 2, False, True),
)
#: The paper's pairing is kept unless two free configurations beat it by this much.
FREE_MARGIN = 0.01
#: Not eligible (one configuration): the plain submatrix method, for the record.
REFERENCE_VARIANTS = (("single+seams", 1, False, True), ("single", 1, False, False))
DEFAULT_OUT = Path(__file__).resolve().parent.parent / "baselines" / "presets" / "rational.json"


def tuning_scenes(shapes=SHAPES, seeds=SEEDS, noise=NOISE, size=SIZE) -> list[dict]:
    """The scenes as ``{"shape", "seed", "sigma", "image", "contour"}``."""
    import synthetic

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


def score(configs, scenes, *, seams) -> dict:
    """Tolerance F1 of the configurations on every scene, with ``benchmarks.metrics``."""
    import csm
    from benchmarks.metrics import boundary_scores

    rows = []
    for s in scenes:
        edges = csm.combined_edges(s["image"], configs, threshold_mode="raw", seams=seams)
        f1 = boundary_scores(edges, s["contour"], max_dist=1.0)["f1"]
        rows.append({"shape": s["shape"], "seed": s["seed"], "sigma": s["sigma"], "tol_f1": f1})

    def mean_by(key):
        return {
            str(v): float(np.mean([r["tol_f1"] for r in rows if r[key] == v]))
            for v in dict.fromkeys(r[key] for r in rows)
        }

    return {
        "mean_tol_f1": float(np.mean([r["tol_f1"] for r in rows])),
        "by_shape": mean_by("shape"),
        "by_noise_sigma": mean_by("sigma"),
        "per_scene": rows,
    }


def _distinct(configs) -> bool:
    """The constraint of the eligible variants: no configuration twice."""
    return len(set(configs)) == len(configs)


def _choose(candidates) -> dict:
    """The paired variant with the best fitness, or a free one clearly better."""
    eligible = [c for c in candidates if c["eligible"]]
    paired = [c for c in eligible if c["symmetric"]]
    free = [c for c in eligible if not c["symmetric"]]
    best = max(paired or free, key=lambda c: c["fitness"])
    if free and paired:
        best_free = max(free, key=lambda c: c["fitness"])
        if best_free["fitness"] > best["fitness"] + FREE_MARGIN:
            best = best_free
    return best


def tune(
    *,
    population=POPULATION,
    generations=GENERATIONS,
    seeds=SEEDS,
    noise=NOISE,
    variants=VARIANTS,
    reference_variants=REFERENCE_VARIANTS,
    workers=None,
    progress=True,
) -> dict:
    """Run the GA for every variant and return the preset document (JSON-able).

    The preset is the best of ``variants`` (two distinct configurations each);
    ``reference_variants`` are run and recorded only.
    """
    from tqdm.auto import tqdm

    import csm

    scenes = tuning_scenes(seeds=seeds, noise=noise)
    images = [s["image"] for s in scenes]
    truths = [s["contour"] for s in scenes]
    candidates = []
    eligible = {v[0] for v in variants}
    for name, n_configs, symmetric, seams in (*variants, *reference_variants):
        with tqdm(total=generations, desc=f"tune {name}", unit="gen", disable=not progress) as bar:
            res = csm.optimize(
                images,
                truth=truths,
                fitness="truth",
                configs=n_configs,
                symmetric=symmetric,
                bounds=BOUNDS,
                population=population,
                generations=generations,
                seed=SEED,
                seams=seams,
                workers=workers,
                callback=lambda _row, bar=bar: bar.update(),
                constraint=_distinct if name in eligible else None,
            )
        candidates.append(
            {
                "variant": name,
                "symmetric": symmetric,
                "seams": seams,
                "eligible": name in eligible,
                "configs": [c.to_dict() for c in res.configs],
                "fitness": res.fitness,
                "evaluations": res.evaluations,
                "elapsed_s": round(res.elapsed_s, 2),
                "result": res,
            }
        )
    best = _choose(candidates)
    check = score(best["result"].configs, scenes, seams=best["seams"])
    if not np.isclose(check["mean_tol_f1"], best["fitness"], rtol=0, atol=1e-12):
        raise RuntimeError(
            f"GA fitness {best['fitness']} disagrees with benchmarks.metrics {check['mean_tol_f1']}"
        )
    for c in candidates:
        del c["result"]
    return {
        "configs": best["configs"],
        "threshold_mode": "raw",
        "seams": best["seams"],
        "note": "chosen by benchmarks/tune_defaults.py; see baselines/presets/README.md",
        "procedure": {
            "script": "benchmarks/tune_defaults.py",
            "optimizer": "ga (csm.optimize)",
            "fitness": "truth: mean tolerance F1 (1 px, one-to-one matching) over the scenes",
            "population": population,
            "generations": generations,
            "seed": SEED,
            "bounds": {k: list(v) for k, v in BOUNDS.items()},
            "variant": best["variant"],
            "rule": "the paper's pairing (m x n with n x m, one threshold, m != n) with the "
            "highest mean tolerance F1, unless two free distinct configurations beat it by "
            f"more than {FREE_MARGIN}; one-configuration variants are recorded for comparison",
        },
        "tuning_scenes": {
            "shapes": list(SHAPES),
            "seeds": list(seeds),
            "size": list(SIZE),
            "degradation": {"kind": "gaussian_noise", "levels": list(noise)},
            "count": len(scenes),
        },
        "fitness": best["fitness"],
        "scores": check,
        "candidates": candidates,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.tune_defaults", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, help="preset JSON to write")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="a small budget and one seed (a smoke run, not the preset)",
    )
    parser.add_argument("--workers", type=int, default=None, help="fitness worker processes")
    args = parser.parse_args(argv)
    from bench_common.atomic import atomic_write_json

    started = time.perf_counter()
    budget = (
        dict(population=8, generations=3, seeds=SEEDS[:1], noise=NOISE[:2]) if args.quick else {}
    )
    try:
        doc = tune(workers=args.workers, **budget)
    except ValueError as exc:
        print(f"tune_defaults: error: {exc}", file=sys.stderr)
        return 2
    doc["procedure"]["elapsed_s"] = round(time.perf_counter() - started, 1)
    atomic_write_json(args.out, doc)
    configs = ", ".join(f"{c['m']}x{c['n']}@{c['threshold']:.1f}" for c in doc["configs"])
    print(
        f"{doc['procedure']['variant']}: {configs}, seams={doc['seams']}, "
        f"mean tolerance F1 {doc['fitness']:.4f} -> {args.out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
