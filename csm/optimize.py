"""Optimisation of CSM's block sizes and thresholds (Poliarus & Poliakov 2026, section 5).

The paper tunes 3-4 configurations at once with a genetic algorithm: tournament
selection, two-point crossover over the gene vector (m, n, threshold of every
configuration), adaptive mutation, elitism, and a memory of the local maxima found so
far; the fitness is 0.7 x the cosine between the contour matrix and the image plus
0.3 x the F1 score against Canny's contours. It took minutes to 1.5 hours per image.

Here the same algorithm runs in seconds because a candidate's fitness costs one pass of
the compiled CSM kernel over each image and a few popcounts (see :mod:`csm.fitness`;
without the kernel, every block size's tile distances are computed once per image and
cached). For comparison with the same budget and fitness, random search and SciPy's
differential evolution are available (``optimizer=``).

This module holds :func:`optimize` itself: it checks the options (:mod:`csm.options`),
builds one fitness per image (:mod:`csm.fitness`) and an evaluator
(:mod:`csm.evaluator`), runs the optimiser chosen by name (:mod:`csm.optimizers`) and
returns an :class:`csm.OptimizeResult` (:mod:`csm.result`).

All random draws happen in the calling process from one ``np.random.default_rng(seed)``;
workers only evaluate fitness, so a seed gives the same result for any worker count.
"""

from __future__ import annotations

import multiprocessing
import time
from collections.abc import Callable, Mapping

import numpy as np

from .evaluator import Evaluator
from .fitness import ImageObjective, canny_reference
from .genes import search_space, to_configs
from .optimizers import RUNS
from .options import check_images, check_options
from .result import OptimizeResult

__all__ = ["optimize"]


def optimize(
    image,
    *,
    reference=None,
    truth=None,
    configs: int = 3,
    bounds: Mapping | None = None,
    population: int = 50,
    generations: int = 50,
    crossover: float = 0.8,
    mutation="adaptive",
    elite: int = 2,
    tournament: int = 3,
    fitness: str | Callable = "paper",
    optimizer: str = "ga",
    symmetric: bool = False,
    seed: int = 0,
    workers: int | None = None,
    executor=None,
    threshold_mode: str = "raw",
    seams: bool = False,
    constraint: Callable[[list], bool] | None = None,
    callback: Callable[[dict], None] | None = None,
    backend: str = "auto",
) -> OptimizeResult:
    """Search the block sizes and thresholds of CSM configurations (the paper's GA).

    Parameters
    ----------
    image : array_like or list of array_like
        The image (any input of :func:`csm.image.as_gray`). A list of images optimises
        the mean fitness over them (one set of configurations for all).
    reference : array_like of bool, optional
        Reference contour map for ``fitness="paper"``; by default the Canny edges of
        the image with MATLAB's automatic thresholds, as in the paper (see
        :func:`csm.fitness.canny_reference`). A list with a list of images. Contour
        maps are bool, or numbers that are all 0 or 1 (as for ``benchmarks.metrics``),
        of the image's (H, W).
    truth : array_like of bool, optional
        Ground-truth contour, required by ``fitness="truth"``. A list with a list of
        images.
    configs : int, optional
        Number of configurations optimised together (3-4 in the paper). This and the
        other integer options have the upper bounds of :data:`~csm.options.LIMITS`.
    bounds : mapping, optional
        ``{"m": (min, max), "n": (min, max), "threshold": (min, max)}``, or ``"size"``
        for both m and n; missing keys keep :data:`~csm.options.DEFAULT_BOUNDS` for the mode.
        Sizes are integers in [1, 2**31 - 1], thresholds numbers in [0, 3.4e38] (the
        largest float32: larger thresholds decide alike).
    population, generations : int, optional
        Budget: ``population * generations`` candidates are evaluated, whatever the
        optimiser. ``generations`` counts the initial population.
    crossover : float, optional
        Probability that a pair of parents is recombined (two-point crossover over the
        gene vector); for ``"de"`` SciPy's recombination constant.
    mutation : "adaptive", float or (initial, min, max), optional
        Per-gene mutation probability. ``"adaptive"`` starts at 0.1 within [0.02, 0.5]:
        the rate falls (x 0.7) after a generation that improves the best fitness, and
        rises (x 1.5) once the best has stalled for 2 generations or the population's
        diversity has collapsed. A single number is a fixed rate.
    elite : int, optional
        Best individuals copied unchanged into the next generation.
    tournament : int, optional
        Contestants per tournament selection.
    fitness : {"paper", "truth"} or callable, optional
        ``"paper"``: 0.7 x cosine(contour map, image) + 0.3 x pixel-exact F1 against
        ``reference``. ``"truth"``: F1 with 1 px tolerance and one-to-one matching
        against ``truth``. A callable ``fitness(edges) -> float`` gets the bool map.
    optimizer : {"ga", "random", "de"}, optional
        The genetic algorithm, uniform random search, or
        :func:`scipy.optimize.differential_evolution` (integer genes through its
        ``integrality`` option, started from the GA's initial population).
    symmetric : bool, optional
        Pair every configuration (m, n, t) with (n, m, t), the paper's structure; the
        result then holds ``2 * configs`` configurations.
    seed : int, optional
        Seed (>= 0) of the single generator behind every random draw.
    workers : int, optional
        Processes evaluating fitness. None or 1 evaluates in this process; more
        starts a ``ProcessPoolExecutor`` (unless ``executor`` is given).
    executor : object with ``map(fn, iterable)``, optional
        Runs the fitness evaluations (ordered map), e.g. a
        ``concurrent.futures.ProcessPoolExecutor``; it is not shut down here. The
        population is split into ``workers`` (default 2) chunks per generation.
    threshold_mode, seams
        As in :func:`csm.combined_edges`.
    constraint : callable, optional
        ``constraint(configs) -> bool`` on a candidate's list of :class:`Config`;
        candidates it rejects get fitness ``-inf`` without being evaluated (the GA's
        "death penalty"; differential evolution sees a large finite penalty). The
        history's ``mean`` is over the accepted candidates (None if there are none).
    callback : callable, optional
        Called with each generation's history record (e.g. to drive a progress bar).
    backend : {"auto", "numba", "numpy"}, optional
        How the fitness computes contour maps, as in :func:`csm.combined_edges`: by
        default the compiled kernel for uint8 images and cached numpy tile distances
        for the others. Every backend gives the same result.

    Returns
    -------
    OptimizeResult

    Raises
    ------
    ValueError
        On an invalid image, contour map, bound, budget or option; the message names
        the parameter and the value received.

    Notes
    -----
    Genes are (m, n, threshold) per configuration. Integer genes stay integers within
    their bounds under every operator. The cosine of a 0/1 contour matrix E with the
    gray image f is sum(f[E]) / (sqrt(|E|) ||f||). When the best fitness has not
    improved for 6 generations it is memorised as a local maximum (the paper's
    remedy against premature convergence): the earlier maxima and ``population // 5``
    random immigrants replace the last children. Results depend only on ``seed``:
    workers evaluate, the parent draws.

    References
    ----------
    .. [1] Poliarus, O. and Poliakov, Y. (2026). A method for determining obstacle contours
       using wearable video cameras for orienting blind and visually impaired people in
       urban environment. Smart Wearable Technology, section 5.

    Examples
    --------
    >>> import numpy as np
    >>> img = np.zeros((32, 32), dtype=np.uint8)
    >>> img[:, 16:] = 200
    >>> res = optimize(img, configs=1, population=8, generations=3, seed=0)
    >>> len(res.configs), res.evaluations
    (1, 24)
    """
    started = time.perf_counter()
    options = check_options(
        configs=configs,
        bounds=bounds,
        population=population,
        generations=generations,
        crossover=crossover,
        mutation=mutation,
        elite=elite,
        tournament=tournament,
        fitness=fitness,
        optimizer=optimizer,
        symmetric=symmetric,
        seed=seed,
        workers=workers,
        executor=executor,
        threshold_mode=threshold_mode,
        seams=seams,
        constraint=constraint,
        callback=callback,
        backend=backend,
    )
    images, refs, truths = check_images(image, reference=reference, truth=truth, fitness=fitness)
    objectives = _objectives(images, refs, truths, options)
    executor, own_pool = _executor(options)
    chunks = options.workers or getattr(executor, "workers", None) or 2
    # The GA records its own generations (with mutation rate and diversity).
    ev = Evaluator(
        objectives,
        options.symmetric,
        executor,
        chunks,
        None if options.optimizer == "ga" else options.callback,
        options.constraint,
    )
    rng = np.random.default_rng(options.seed)
    space = search_space(options.bounds, options.configs)
    try:
        history, archive = RUNS[options.optimizer](ev, rng, space, options)
    finally:
        if own_pool is not None:
            own_pool.shutdown()
    if ev.best_genes is None:
        raise ValueError("Invalid constraint: it rejected every candidate evaluated.")
    return _result(ev, history, archive or [(ev.best, ev.best_genes)], options, started)


def _objectives(images, refs, truths, options) -> list[ImageObjective]:
    """One fitness per image, against its truth, its reference or Canny's edges."""
    if options.fitness == "truth":
        targets = truths
    elif options.fitness == "paper":
        targets = [
            canny_reference(img) if ref is None else ref
            for img, ref in zip(images, refs, strict=True)
        ]
    else:
        targets = [None] * len(images)
    return [
        ImageObjective(
            img,
            kind=options.fitness,
            target=t,
            threshold_mode=options.threshold_mode,
            seams=options.seams,
            cache_bytes=(1 << 30) // len(images),
            backend=options.backend,
        )
        for img, t in zip(images, targets, strict=True)
    ]


def _executor(options):
    """``(executor, own_pool)``: the caller's executor, or a process pool started here
    (``own_pool``, to shut down) for ``workers > 1``, or None (evaluate in process)."""
    if options.executor is not None or options.workers is None or options.workers <= 1:
        return options.executor, None
    from concurrent.futures import ProcessPoolExecutor

    # A fork server, not fork: a worker forked from a process that has run OpenCV's
    # thread pool (the fitness's Canny reference) can hang in its first OpenCV call
    # (csm imports no other package here, so not benchmarks.running.executor.worker_context).
    methods = multiprocessing.get_all_start_methods()
    context = multiprocessing.get_context("forkserver" if "forkserver" in methods else None)
    pool = ProcessPoolExecutor(max_workers=options.workers, mp_context=context)
    return pool, pool


def _result(ev, history, archive, options, started) -> OptimizeResult:
    """The :class:`OptimizeResult` of a finished search."""
    symmetric = options.symmetric

    def described(fitness, genes) -> dict:
        return {"fitness": fitness, "configs": [c.to_dict() for c in to_configs(genes, symmetric)]}

    fitness = options.fitness
    return OptimizeResult(
        configs=to_configs(ev.best_genes, symmetric),
        fitness=ev.best,
        history=history,
        evaluations=ev.evaluations,
        elapsed_s=time.perf_counter() - started,
        local_maxima=[described(f, g) for f, g in archive],
        initial=None if ev.initial is None else described(*ev.initial),
        optimizer=options.optimizer,
        fitness_name=fitness
        if isinstance(fitness, str)
        else getattr(fitness, "__name__", "custom"),
        threshold_mode=options.threshold_mode,
        seams=options.seams,
        symmetric=symmetric,
        seed=int(options.seed),
        bounds={k: list(v) for k, v in options.bounds.items()},
    )
