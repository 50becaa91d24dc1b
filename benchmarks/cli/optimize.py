"""``csm-bench optimize``: the paper's genetic algorithm (section 5) on one image.

Writes, atomically, into ``--out``:

* ``best_configs.json`` -- the optimum, loadable by :func:`csm.load_configs` (hence by
  ``csm.combined_edges(image, **csm.load_configs(path))``) and by the runner as a CSM
  preset (``baselines.csm_detector.load_preset``);
* ``history.json`` -- best and mean fitness and mutation rate per generation;
* ``convergence.png`` -- Figure 8: best and mean fitness per generation;
* ``contours.png`` -- Figure 7: image, reference, each configuration and their union;
* ``scores.json`` and ``scores.png`` -- Figure 9: precision, recall, F1 and accuracy of
  the optimum against the reference (and against the truth when given);
* with ``--compare``: ``optimizers.json`` (the format of
  :mod:`benchmarks.studies.optimizer_comparison`, which the report reads) and ``optimizers.png``,
  best fitness against evaluations for the GA, random search and differential evolution
  on the same budget.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from bench_common.atomic import atomic_save_figure
from benchmarks.cli import CliError
from benchmarks.cli.common import check_out_dir
from benchmarks.running.executor import LocalExecutor

HELP = "Tune CSM's block sizes and thresholds on an image with the paper's genetic algorithm."


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("optimize", help=HELP, description=HELP)
    p.add_argument("image", type=Path, help="the image to tune on")
    p.add_argument("--out", required=True, type=Path, help="output directory")
    p.add_argument(
        "--reference",
        default="canny",
        metavar="canny|PATH",
        help="reference contours of the 'paper' fitness: Canny with MATLAB's automatic "
        "thresholds (default), or an edge-map image (pixels > 127 are edges)",
    )
    p.add_argument("--truth", type=Path, default=None, help="ground-truth contour image")
    p.add_argument(
        "--fitness",
        choices=["paper", "truth"],
        default=None,
        help="'paper' (0.7 cosine + 0.3 F1 vs the reference) or 'truth' (1 px tolerance F1); "
        "default 'truth' when --truth is given, else 'paper'",
    )
    p.add_argument("--optimizer", choices=["ga", "random", "de"], default="ga")
    p.add_argument("--configs", type=int, default=3, help="configurations optimised together")
    p.add_argument("--population", type=int, default=50)
    p.add_argument("--generations", type=int, default=50)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--size-bounds",
        type=int,
        nargs=2,
        default=None,
        metavar=("MIN", "MAX"),
        help="range of the block sizes m and n (default 2 32)",
    )
    p.add_argument(
        "--threshold-bounds",
        type=float,
        nargs=2,
        default=None,
        metavar=("MIN", "MAX"),
        help="range of the thresholds",
    )
    p.add_argument("--threshold-mode", choices=["raw", "rms"], default="raw")
    p.add_argument("--seams", action="store_true", help="also compare pairs across tiles")
    p.add_argument(
        "--symmetric",
        action="store_true",
        help="pair each m x n configuration with n x m (the paper's structure)",
    )
    p.add_argument(
        "--workers",
        type=int,
        default=None,
        help="fitness worker processes (default: in this process, the fastest for one image)",
    )
    p.add_argument(
        "--compare",
        action="store_true",
        help="also run random search and differential evolution on the same budget",
    )
    p.set_defaults(func=run)


def _read_edge_map(path: Path, shape, what: str) -> np.ndarray:
    from benchmarks.files.imageio import read_image
    from csm import as_gray

    edges = as_gray(read_image(path)) > 127
    if edges.shape != shape:
        raise CliError(
            f"Invalid --{what} {str(path)!r}: shape {edges.shape} differs from the image's {shape}"
        )
    return edges


def _pyplot():
    """matplotlib's pyplot on the Agg backend (no display), imported on first use."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _plot_convergence(history, path) -> None:
    plt = _pyplot()

    gens = [h["generation"] for h in history]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(gens, [h["best"] for h in history], label="best fitness", color="tab:blue")
    ax.plot(gens, [h["mean"] for h in history], label="mean fitness", color="tab:orange")
    ax.set_xlabel("generation")
    ax.set_ylabel("fitness")
    rates = [h["mutation"] for h in history]
    if all(r is not None for r in rates):
        twin = ax.twinx()
        twin.plot(gens, rates, color="tab:gray", linestyle=":", label="mutation rate")
        twin.set_ylabel("mutation rate")
        twin.legend(loc="lower right")
    ax.legend(loc="center right")
    ax.set_title("Convergence of the optimiser (cf. Figure 8)")
    fig.tight_layout()
    atomic_save_figure(fig, path)


def _plot_contours(gray, reference, ref_title, configs, options, path) -> None:
    import csm

    plt = _pyplot()

    panels = [(gray, "image"), (reference, ref_title)]
    diffs = csm.PairDifferences(gray)
    for c in configs:
        edges = csm.combined_edges(gray, [c], differences=diffs, **options)
        panels.append((edges, f"{c.m}x{c.n}, t={c.threshold:.1f}"))
    panels.append((csm.combined_edges(gray, configs, differences=diffs, **options), "CSM"))
    cols = min(3, len(panels))
    rows = -(-len(panels) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.2 * rows), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, (img, title) in zip(axes.ravel(), panels, strict=False):
        ax.imshow(img, cmap="gray", vmin=0, vmax=255 if img.dtype != bool else 1)
        ax.set_title(title, fontsize=9)
    fig.suptitle("Contours at the optimum (cf. Figure 7)")
    fig.tight_layout()
    atomic_save_figure(fig, path)


def _plot_scores(scores, path) -> None:
    plt = _pyplot()

    names = ["precision", "recall", "f1", "accuracy"]
    fig, ax = plt.subplots(figsize=(6, 4))
    width = 0.8 / len(scores)
    for k, (against, values) in enumerate(scores.items()):
        xs = np.arange(len(names)) + k * width
        ax.bar(xs, [values[n] for n in names], width=width, label=f"vs {against}")
    ax.set_xticks(np.arange(len(names)) + width * (len(scores) - 1) / 2, names)
    ax.set_ylim(0, 1.05)
    ax.legend()
    ax.set_title("Scores at the optimum (cf. Figure 9)")
    fig.tight_layout()
    atomic_save_figure(fig, path)


def _plot_optimizers(records, path) -> None:
    plt = _pyplot()

    fig, ax = plt.subplots(figsize=(6, 4))
    for name in dict.fromkeys(r["optimizer"] for r in records):
        rows = [r for r in records if r["optimizer"] == name]
        ax.step(
            [r["evaluations"] for r in rows], [r["best"] for r in rows], where="post", label=name
        )
    ax.set_xlabel("fitness evaluations")
    ax.set_ylabel("best fitness")
    ax.legend()
    ax.set_title("Optimisers on the same budget and fitness")
    fig.tight_layout()
    atomic_save_figure(fig, path)


def run(args) -> int:
    import csm
    from bench_common.atomic import atomic_write_json
    from bench_common.naming import display_name
    from bench_common.results.optimizers import write_optimizers
    from benchmarks.files.imageio import read_image
    from benchmarks.metrics import boundary_scores, pixel_scores
    from benchmarks.studies.optimizer_comparison import comparison_summary, run_optimizers
    from csm.fitness import canny_reference
    from csm.options import OPTIMIZERS

    check_out_dir(args.out)
    fitness = args.fitness or ("truth" if args.truth is not None else "paper")
    if fitness == "truth" and args.truth is None:
        raise CliError("--fitness truth needs --truth PATH (a ground-truth contour image)")
    image = read_image(args.image)
    gray = csm.as_gray(image)
    if args.reference == "canny":
        reference, ref_title = canny_reference(image), "reference (Canny)"
    else:
        reference = _read_edge_map(Path(args.reference), gray.shape, "reference")
        ref_title = "reference"
    truth = _read_edge_map(args.truth, gray.shape, "truth") if args.truth is not None else None
    bounds = {}
    if args.size_bounds is not None:
        bounds["size"] = tuple(args.size_bounds)
    if args.threshold_bounds is not None:
        bounds["threshold"] = tuple(args.threshold_bounds)
    options = {"threshold_mode": args.threshold_mode, "seams": args.seams}
    settings = dict(
        reference=reference,
        truth=truth,
        configs=args.configs,
        bounds=bounds or None,
        population=args.population,
        generations=args.generations,
        fitness=fitness,
        symmetric=args.symmetric,
        seed=args.seed,
        workers=args.workers,
        **options,
    )
    optimizers = [args.optimizer]
    if args.compare:
        optimizers += [o for o in OPTIMIZERS if o != args.optimizer]
    # Worker processes come from the suite's executor, whose workers die with this
    # process (kill -9 included) and leave Ctrl-C and SIGTERM to it; the fitness is
    # chunked by the worker count either way, so the result is the same.
    with LocalExecutor(workers=args.workers or 1) as pool:
        runs = run_optimizers(image, optimizers, {**settings, "executor": pool})
    result = runs[0]

    out = args.out
    summary = result.to_dict()
    history = summary.pop("history")
    summary["image"] = str(args.image)
    summary["reference"] = args.reference if args.reference == "canny" else str(args.reference)
    summary["evaluations_per_s"] = result.evaluations / result.elapsed_s
    atomic_write_json(out / "best_configs.json", summary)
    atomic_write_json(out / "history.json", history)
    _plot_convergence(history, out / "convergence.png")
    _plot_contours(
        gray if gray.dtype == np.uint8 else np.clip(np.rint(gray), 0, 255).astype(np.uint8),
        reference if fitness == "paper" else truth,
        ref_title if fitness == "paper" else "truth",
        result.configs,
        options,
        out / "contours.png",
    )
    edges = csm.combined_edges(image, result.configs, **options)
    scores = {"reference": pixel_scores(edges, reference)}
    if truth is not None:
        scores["truth"] = pixel_scores(edges, truth)
        scores["truth_tolerance_1px"] = boundary_scores(edges, truth, max_dist=1.0)
    atomic_write_json(out / "scores.json", scores)
    _plot_scores({k: v for k, v in scores.items() if "accuracy" in v}, out / "scores.png")
    if args.compare:
        comparison = comparison_summary(runs, image, truths=truth, references=reference)
        comparison["settings"] = {
            "optimizers": optimizers,
            "fitnesses": [fitness],
            "population": args.population,
            "generations": args.generations,
            "configs": args.configs,
            "seed": args.seed,
            "size": list(gray.shape),
            "image": display_name(args.image),
        }
        write_optimizers(comparison, out)
        _plot_optimizers(comparison["records"], out / "optimizers.png")
    configs = ", ".join(f"{c.m}x{c.n}@{c.threshold:.1f}" for c in result.configs)
    print(
        f"best {fitness} fitness {result.fitness:.4f} with {configs}: "
        f"{result.evaluations} evaluations in {result.elapsed_s:.2f} s "
        f"({summary['evaluations_per_s']:.0f}/s) -> {display_name(out)}"
    )
    print(json.dumps({k: round(v, 4) for k, v in scores["reference"].items()}))
    return 0
