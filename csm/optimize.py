"""Optimisation of CSM's block sizes and thresholds (Poliarus & Poliakov 2026, section 5).

The paper tunes 3-4 configurations at once with a genetic algorithm: tournament
selection, two-point crossover over the gene vector (m, n, threshold of every
configuration), adaptive mutation, elitism, and a memory of the local maxima found so
far; the fitness is 0.7 x the cosine between the contour matrix and the image plus
0.3 x the F1 score against Canny's contours. It took minutes to 1.5 hours per image.

Here the same algorithm runs in seconds because a candidate's fitness costs one pass of
the compiled CSM kernel over each image and a few popcounts (see :mod:`csm._fitness`;
without the kernel, every block size's tile distances are computed once per image and
cached). For comparison with the same budget and fitness, random search and SciPy's
differential evolution are available (``optimizer=``).

All random draws happen in the calling process from one ``np.random.default_rng(seed)``;
workers only evaluate fitness, so a seed gives the same result for any worker count.
"""

from __future__ import annotations

import json
import math
import multiprocessing
import numbers
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import _operators as ops
from ._fitness import ImageObjective, canny_reference
from .image import as_gray, check_image
from .submatrix import _FLOAT32_MAX, BACKENDS, MAX_BLOCK, Config, _check_mode

__all__ = [
    "DEFAULT_BOUNDS",
    "FITNESSES",
    "LIMITS",
    "OPTIMIZERS",
    "OptimizeResult",
    "convergence_records",
    "load_configs",
    "optimize",
]

OPTIMIZERS = ("ga", "random", "de")
FITNESSES = ("paper", "truth")

#: Search ranges by threshold mode. Raw distances of an n-pixel line grow like
#: contrast x sqrt(n), rms ones are in gray levels.
DEFAULT_BOUNDS = {
    "raw": {"m": (2, 32), "n": (2, 32), "threshold": (1.0, 500.0)},
    "rms": {"m": (2, 32), "n": (2, 32), "threshold": (1.0, 100.0)},
}

#: Adaptive mutation: (initial rate, lowest, highest).
_ADAPTIVE = (0.1, 0.02, 0.5)
_RISE, _FALL = 1.5, 0.7  # rate factors when the best stalls / improves
_STALL_RISE = 2  # generations without improvement before the rate rises
_PATIENCE = 6  # ... before the best is memorised as a local maximum and immigrants enter
_DIVERSITY_FLOOR = 0.02  # below this relative gene spread the population has collapsed
_MEMORY = 5  # local maxima kept
_DE_PENALTY = 1e12  # energy of candidates the constraint rejects

#: Largest values of the integer options: far above any useful search, low enough that
#: a typo (10**9) fails at once rather than exhausting memory or forking thousands of
#: processes, and that numpy and multiprocessing never get an integer they can't convert.
LIMITS = {
    "configs": 100,
    "population": 100_000,
    "generations": 1_000_000,
    "tournament": 1000,
    "workers": 1024,
}


# --------------------------------------------------------------------------- results


@dataclass(frozen=True)
class OptimizeResult:
    """Outcome of :func:`optimize`.

    Attributes
    ----------
    configs : list of Config
        The best configurations (2 x ``configs`` of them with ``symmetric=True``).
    fitness : float
        Their fitness.
    history : list of dict
        One record per generation (per batch of ``population`` candidates for
        ``"random"`` and ``"de"``): ``generation``, ``evaluations`` (cumulative),
        ``best`` (best so far), ``mean`` (mean fitness of the generation),
        ``mutation`` (GA's mutation rate, else None) and ``diversity`` (GA only).
    evaluations : int
        Candidates evaluated (the budget; repeated candidates are looked up, not
        recomputed, but still counted).
    elapsed_s : float
        Wall time of the optimisation, reference included.
    local_maxima : list of dict
        The GA's memory: distinct best individuals met when the search stalled, and
        the final best; ``{"fitness": float, "configs": [dict, ...]}``, best first.
    initial : dict or None
        The best of the first batch (the initial population), before any search step:
        ``{"fitness": float, "configs": [dict, ...]}``; what the optimisation started
        from. None when the constraint rejected the whole batch.
    optimizer, fitness_name, threshold_mode, seams, symmetric, seed, bounds
        The settings that produced the result.
    """

    configs: list
    fitness: float
    history: list
    evaluations: int
    elapsed_s: float
    local_maxima: list = field(default_factory=list)
    initial: dict | None = None
    optimizer: str = "ga"
    fitness_name: str = "paper"
    threshold_mode: str = "raw"
    seams: bool = False
    symmetric: bool = False
    seed: int = 0
    bounds: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """JSON-able dict; :func:`load_configs` reads its ``configs``/``threshold_mode``/``seams``."""
        return {
            "configs": [c.to_dict() for c in self.configs],
            "threshold_mode": self.threshold_mode,
            "seams": self.seams,
            "fitness": self.fitness,
            "fitness_name": self.fitness_name,
            "optimizer": self.optimizer,
            "symmetric": self.symmetric,
            "seed": self.seed,
            "bounds": self.bounds,
            "evaluations": self.evaluations,
            "elapsed_s": self.elapsed_s,
            "local_maxima": self.local_maxima,
            "history": self.history,
        }

    def to_json(self, *, indent: int = 2) -> str:
        """:meth:`to_dict` as JSON text (write it with ``bench_common.atomic``)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False) + "\n"


def load_configs(source) -> dict:
    """CSM settings from a JSON file, JSON text or dict written by :meth:`OptimizeResult.to_dict`.

    Parameters
    ----------
    source : str, os.PathLike or mapping
        A path to a JSON file, or an already parsed mapping with a ``configs`` list of
        ``{"m", "n", "threshold"}`` and optionally ``threshold_mode`` and ``seams``.

    Returns
    -------
    dict
        ``{"configs": [Config, ...], "threshold_mode": str, "seams": bool}``, so that
        ``csm.combined_edges(image, **csm.load_configs(path))`` applies them.

    Examples
    --------
    >>> load_configs({"configs": [{"m": 4, "n": 8, "threshold": 30.0}]})["configs"]
    [Config(m=4, n=8, threshold=30.0)]
    """
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ValueError(f"Invalid configs file {str(path)!r}: not JSON ({exc})") from None
    elif isinstance(source, Mapping):
        data = source
    else:
        raise ValueError(
            f"Invalid source. Should be a path or a mapping. Got: {type(source).__name__}"
        )
    if not isinstance(data, Mapping) or not isinstance(data.get("configs"), list):
        raise ValueError("Invalid configs: expected a JSON object with a 'configs' list.")
    if not data["configs"]:
        raise ValueError("Invalid configs. Should hold at least one configuration. Got: []")
    seams = data.get("seams", False)
    if not isinstance(seams, bool):
        raise ValueError(f"Invalid seams. Should be true or false. Got: {seams!r}")
    return {
        "configs": [Config.coerce(c) for c in data["configs"]],
        "threshold_mode": _check_mode(data.get("threshold_mode", "raw")),
        "seams": seams,
    }


def convergence_records(*results: OptimizeResult) -> list[dict]:
    """Best fitness against evaluations for each result, as tidy records.

    Returns
    -------
    list of dict
        ``{"optimizer", "evaluations", "best"}`` per history row of every result, for
        plotting the optimisers' curves on one figure.
    """
    return [
        {"optimizer": r.optimizer, "evaluations": row["evaluations"], "best": row["best"]}
        for r in results
        for row in r.history
    ]


# --------------------------------------------------------------------------- validation


def _is_int(value) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def _check_int(name, value, minimum, maximum=None):
    if not _is_int(value) or value < minimum or (maximum is not None and value > maximum):
        rule = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"Invalid {name}. Should be an integer {rule}. Got: {value!r}")
    return int(value)


def _check_probability(name, value):
    if (
        isinstance(value, (bool, np.bool_))
        or not isinstance(value, numbers.Real)
        or not 0 <= value <= 1
    ):
        raise ValueError(f"Invalid {name}. Should be a number in [0, 1]. Got: {value!r}")
    return float(value)


def _check_range(key, value, *, integer):
    try:
        low, high = value
    except (TypeError, ValueError):
        raise ValueError(
            f"Invalid bounds[{key!r}]. Should be a (min, max) pair. Got: {value!r}"
        ) from None
    # Thresholds above the largest float32 all decide alike (they saturate there).
    kind = f"integers in [1, {MAX_BLOCK}]" if integer else f"numbers in [0, {_FLOAT32_MAX:.7g}]"
    for v in (low, high):
        ok = (
            _is_int(v) and 1 <= v <= MAX_BLOCK
            if integer
            else (
                isinstance(v, numbers.Real)
                and not isinstance(v, (bool, np.bool_))
                and 0 <= v <= _FLOAT32_MAX  # NaN, inf and ints beyond float fail it
            )
        )
        if not ok:
            raise ValueError(f"Invalid bounds[{key!r}]. Should be {kind}. Got: {value!r}")
    if low > high:
        raise ValueError(f"Invalid bounds[{key!r}]. Should have min <= max. Got: {value!r}")
    return (int(low), int(high)) if integer else (float(low), float(high))


def _check_bounds(bounds, threshold_mode) -> dict:
    """``{"m": (lo, hi), "n": (lo, hi), "threshold": (lo, hi)}``; ``"size"`` sets m and n."""
    out = dict(DEFAULT_BOUNDS[threshold_mode])
    if bounds is None:
        return out
    if not isinstance(bounds, Mapping):
        raise ValueError(
            "Invalid bounds. Should be a mapping with keys among 'size', 'm', 'n', "
            f"'threshold'. Got: {bounds!r}"
        )
    unknown = set(bounds) - {"size", "m", "n", "threshold"}
    if unknown:
        raise ValueError(
            f"Invalid bounds: unknown keys {sorted(unknown)}; expected 'size', 'm', 'n', "
            f"'threshold'. Got: {bounds!r}"
        )
    if "size" in bounds:
        if "m" in bounds or "n" in bounds:
            raise ValueError("Invalid bounds: give 'size' or 'm'/'n', not both.")
        out["m"] = out["n"] = _check_range("size", bounds["size"], integer=True)
    for key in ("m", "n"):
        if key in bounds:
            out[key] = _check_range(key, bounds[key], integer=True)
    if "threshold" in bounds:
        out["threshold"] = _check_range("threshold", bounds["threshold"], integer=False)
    return out


def _check_mutation(mutation):
    """(initial, lowest, highest) rate; a single number is a fixed rate."""
    if isinstance(mutation, str):
        if mutation != "adaptive":
            raise ValueError(
                "Invalid mutation. Should be 'adaptive', a rate in [0, 1] or an "
                f"(initial, min, max) triple. Got: {mutation!r}"
            )
        return _ADAPTIVE
    if isinstance(mutation, numbers.Real) and not isinstance(mutation, (bool, np.bool_)):
        rate = _check_probability("mutation", mutation)
        return (rate, rate, rate)
    try:
        rates = list(mutation)
    except TypeError:
        rates = None
    if rates is None or len(rates) != 3:
        raise ValueError(
            "Invalid mutation. Should be 'adaptive', a rate in [0, 1] or an "
            f"(initial, min, max) triple. Got: {mutation!r}"
        )
    initial, low, high = (_check_probability("mutation", v) for v in rates)
    if not low <= initial <= high:
        raise ValueError(f"Invalid mutation. Should have min <= initial <= max. Got: {mutation!r}")
    return (initial, low, high)


def _check_target(name, target, shape, index=None):
    """A contour map as bool: bool, or numbers that are all 0 or 1 (the metrics' rule)."""
    where = name if index is None else f"{name}[{index}]"
    try:
        arr = np.asarray(target)
    except ValueError:  # a ragged nested list
        raise ValueError(f"Invalid {where}. Should be a 2-D contour map. Got: {target!r}") from None
    if arr.ndim != 2 or arr.shape != shape:
        raise ValueError(
            f"Invalid {where}. Should be a 2-D contour map of the image's shape {shape}. "
            f"Got: shape {arr.shape}"
        )
    if arr.dtype == np.bool_:
        return arr
    if arr.dtype.kind not in "iuf":
        raise ValueError(f"Invalid {where} dtype. Should be bool or numeric 0/1. Got: {arr.dtype}")
    # Anything else (255 for an edge, NaN) would silently count as an edge under astype(bool).
    bad = ~((arr == 0) | (arr == 1))
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise ValueError(
            f"Invalid {where}. Should hold only 0 and 1 (or be bool). "
            f"Got: {arr[row, col].item()!r} at row {row}, column {col}"
        )
    return arr == 1


def _check_targets(name, value, shapes) -> list:
    """One checked contour map (or None) per image, of the image's shape."""
    maps = _as_list(value, len(shapes), name)
    index = range(len(shapes)) if len(shapes) > 1 else [None]
    return [
        None if t is None else _check_target(name, t, shape, i)
        for t, shape, i in zip(maps, shapes, index, strict=True)
    ]


def _as_list(value, count, name):
    if value is None:
        return [None] * count
    if count == 1 and not isinstance(value, (list, tuple)):
        return [value]
    if not isinstance(value, (list, tuple)) or len(value) != count:
        raise ValueError(
            f"Invalid {name}. Should be a list of {count} contour maps, one per image. "
            f"Got: {type(value).__name__}"
        )
    return list(value)


# --------------------------------------------------------------------------- evaluation


def _decode(genes, symmetric) -> list[tuple[int, int, float]]:
    triples = []
    for k in range(0, len(genes), 3):
        m, n, t = int(genes[k]), int(genes[k + 1]), float(genes[k + 2])
        triples.append((m, n, t))
        if symmetric:
            triples.append((n, m, t))
    return triples


def _configs(genes, symmetric) -> list[Config]:
    return [Config(m, n, t) for m, n, t in _decode(genes, symmetric)]


def _score_chunk(task) -> list[float]:
    """Worker entry point: mean fitness over the images of each gene vector."""
    objectives, symmetric, genes = task
    scores = []
    for row in genes:
        configs = _decode(row, symmetric)
        scores.append(float(np.mean([obj(configs) for obj in objectives])))
    return scores


class _Evaluator:
    """Evaluates batches of gene vectors, in process or on an executor, with a memo."""

    def __init__(self, objectives, symmetric, executor, chunks, callback=None, constraint=None):
        self.objectives = tuple(objectives)
        self.callback = callback
        self.constraint = constraint
        self.symmetric = symmetric
        self.executor = executor
        self.chunks = chunks
        self.memo: dict[tuple, float] = {}
        self.evaluations = 0
        self.best = -math.inf
        self.best_genes = None
        self.initial = None  # (fitness, genes): the best of the first batch
        self.history: list[dict] = []  # one record per batch

    def __call__(self, pop: np.ndarray) -> np.ndarray:
        keys = [tuple(row.tolist()) for row in pop]
        todo = list(dict.fromkeys(k for k in keys if k not in self.memo))
        if self.constraint is not None:
            feasible = [k for k in todo if self.constraint(_configs(k, self.symmetric))]
            self.memo.update((k, -math.inf) for k in set(todo) - set(feasible))
            todo = feasible
        if todo:
            genes = np.array(todo)
            if self.executor is None or self.chunks <= 1 or len(todo) == 1:
                scores = _score_chunk((self.objectives, self.symmetric, genes))
            else:
                parts = np.array_split(genes, min(self.chunks, len(todo)))
                tasks = [(self.objectives, self.symmetric, p) for p in parts]
                scores = [s for part in self.executor.map(_score_chunk, tasks) for s in part]
            self.memo.update(zip(todo, scores, strict=True))
        fitness = np.array([self.memo[k] for k in keys])
        self.evaluations += len(keys)
        i = int(np.argmax(fitness))
        if fitness[i] > self.best:
            self.best, self.best_genes = float(fitness[i]), pop[i].copy()
        if not self.history and self.best_genes is not None:
            self.initial = (self.best, self.best_genes)
        accepted = fitness[np.isfinite(fitness)]
        self.history.append(
            {
                "generation": len(self.history),
                "evaluations": self.evaluations,
                "best": self.best,
                "mean": float(accepted.mean()) if accepted.size else None,
                "mutation": None,
                "diversity": None,
            }
        )
        if self.callback is not None:
            self.callback(self.history[-1])
        return fitness


# --------------------------------------------------------------------------- optimisers


def _archive_add(archive, fitness, genes):
    """Keep the ``_MEMORY`` best distinct individuals, best first."""
    if genes is None:  # nothing accepted yet
        return
    if any(np.array_equal(genes, g) for _, g in archive):
        return
    archive.append((float(fitness), genes.copy()))
    archive.sort(key=lambda item: -item[0])
    del archive[_MEMORY:]


def _run_ga(ev, rng, space, population, generations, crossover, mutation, elite, tsize, callback):
    low, high, integer = space
    initial, rate_min, rate_max = mutation
    rate = initial
    length = low.size
    pop = ops.random_population(rng, population, low, high, integer)
    fit = ev(pop)
    archive: list = []
    history = []
    best, stall = -math.inf, 0
    for generation in range(generations):
        div = ops.diversity(pop, low, high)
        history.append(
            {
                "generation": generation,
                "evaluations": ev.evaluations,
                "best": ev.best,
                "mean": ev.history[-1]["mean"],
                "mutation": rate,
                "diversity": div,
            }
        )
        if callback is not None:
            callback(history[-1])
        if generation == generations - 1:
            break
        # Adapt the mutation rate: exploit while improving, explore when stuck.
        if ev.best > best:
            best, stall = ev.best, 0
            rate = max(rate_min, rate * _FALL)
        else:
            stall += 1
        if stall >= _STALL_RISE or div < _DIVERSITY_FLOOR:
            rate = min(rate_max, rate * _RISE)
        order = np.argsort(-fit, kind="stable")
        elites = pop[order[:elite]]
        n_children = population - elite
        parents = pop[ops.tournament(rng, fit, n_children + n_children % 2, tsize)]
        children = []
        for a, b in zip(parents[0::2], parents[1::2], strict=True):
            if rng.random() < crossover:
                start, stop = np.sort(rng.choice(length + 1, size=2, replace=False))
                a, b = ops.two_point_crossover(a, b, start, stop)
            children.extend((a, b))
        children = ops.mutate(rng, np.array(children[:n_children]), rate, low, high, integer)
        if stall >= _PATIENCE:
            # A local maximum: memorise it, then bring back the earlier maxima and fresh
            # random immigrants in place of the last children, so the search can leave it
            # without losing what it found.
            _archive_add(archive, ev.best, ev.best_genes)
            memory = np.array([g for _, g in archive[1:]]).reshape(-1, length)
            n_new = max(1, population // 5)
            immigrants = ops.random_population(rng, n_new, low, high, integer)
            inject = np.concatenate([memory, immigrants])[: children.shape[0]]
            children[children.shape[0] - inject.shape[0] :] = inject
            stall = 0
        pop = np.concatenate([elites, children])
        fit = ev(pop)
    _archive_add(archive, ev.best, ev.best_genes)
    return history, archive


def _run_random(ev, rng, space, population, generations):
    low, high, integer = space
    for _ in range(generations):
        ev(ops.random_population(rng, population, low, high, integer))
    return ev.history


def _run_de(ev, rng, space, population, generations, crossover):
    from scipy.optimize import differential_evolution

    low, high, integer = space
    # The GA's initial population, so the three optimisers start from the same draw.
    init = ops.random_population(rng, population, low, high, integer)
    # Integer genes on a degenerate range break SciPy's integrality rounding; widen by 0.
    de_bounds = [(lo, hi if hi > lo else lo + 1e-9) for lo, hi in zip(low, high, strict=True)]

    def objective(x):
        x = np.atleast_2d(np.asarray(x).T)  # vectorised: (genes, candidates) in
        x = np.clip(x, low, high)
        x[:, integer] = np.rint(x[:, integer])
        # SciPy minimises; rejected candidates (-inf) get a large finite energy.
        return np.where(np.isfinite(fitness := ev(x)), -fitness, _DE_PENALTY)

    differential_evolution(
        objective,
        de_bounds,
        init=init,
        maxiter=generations - 1,  # + the initial population = the GA's budget
        recombination=crossover,
        integrality=integer,
        vectorized=True,
        updating="deferred",
        polish=False,
        tol=0.0,
        atol=0.0,
        rng=np.random.default_rng(rng.integers(2**63)),
    )
    return ev.history


# --------------------------------------------------------------------------- entry point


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
        :func:`csm._fitness.canny_reference`). A list with a list of images. Contour
        maps are bool, or numbers that are all 0 or 1 (as for ``benchmarks.metrics``),
        of the image's (H, W).
    truth : array_like of bool, optional
        Ground-truth contour, required by ``fitness="truth"``. A list with a list of
        images.
    configs : int, optional
        Number of configurations optimised together (3-4 in the paper). This and the
        other integer options have the upper bounds of :data:`LIMITS`.
    bounds : mapping, optional
        ``{"m": (min, max), "n": (min, max), "threshold": (min, max)}``, or ``"size"``
        for both m and n; missing keys keep :data:`DEFAULT_BOUNDS` for the mode.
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
    threshold_mode = _check_mode(threshold_mode)
    if not isinstance(seams, bool):
        raise ValueError(f"Invalid seams. Should be True or False. Got: {seams!r}")
    if not isinstance(symmetric, bool):
        raise ValueError(f"Invalid symmetric. Should be True or False. Got: {symmetric!r}")
    if not isinstance(optimizer, str) or optimizer not in OPTIMIZERS:
        raise ValueError(f"Invalid optimizer. Should be one of {OPTIMIZERS}. Got: {optimizer!r}")
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ValueError(f"Invalid backend. Should be one of {BACKENDS}. Got: {backend!r}")
    if not callable(fitness) and not (isinstance(fitness, str) and fitness in FITNESSES):
        raise ValueError(
            f"Invalid fitness. Should be one of {FITNESSES} or a callable. Got: {fitness!r}"
        )
    n_configs = _check_int("configs", configs, 1, LIMITS["configs"])
    population = _check_int("population", population, 2, LIMITS["population"])
    generations = _check_int("generations", generations, 1, LIMITS["generations"])
    if optimizer == "de" and population < 5:
        raise ValueError(f"Invalid population. Should be >= 5 for 'de'. Got: {population!r}")
    elite = _check_int("elite", elite, 0)
    if elite >= population:
        raise ValueError(f"Invalid elite. Should be < population ({population}). Got: {elite!r}")
    tsize = _check_int("tournament", tournament, 1, LIMITS["tournament"])
    crossover = _check_probability("crossover", crossover)
    mutation = _check_mutation(mutation)
    seed = _check_int("seed", seed, 0)
    if workers is not None:
        workers = _check_int("workers", workers, 1, LIMITS["workers"])
    for name, value in (("constraint", constraint), ("callback", callback)):
        if value is not None and not callable(value):
            raise ValueError(f"Invalid {name}. Should be a callable. Got: {value!r}")
    if executor is not None and not callable(getattr(executor, "map", None)):
        raise ValueError(
            f"Invalid executor. Should have a map(fn, iterable) method. Got: {executor!r}"
        )
    box = _check_bounds(bounds, threshold_mode)

    images = list(image) if isinstance(image, (list, tuple)) else [image]
    if not images:
        raise ValueError("Invalid image. Should be an image or a non-empty list. Got: []")
    images = [
        check_image(img, name="image" if len(images) == 1 else f"image[{i}]")
        for i, img in enumerate(images)
    ]
    shapes = [as_gray(img).shape for img in images]
    # Both maps are checked whenever given, even if the fitness does not read them.
    truths = _check_targets("truth", truth, shapes)
    refs = _check_targets("reference", reference, shapes)
    if fitness == "truth":
        if any(t is None for t in truths):
            raise ValueError("Invalid truth. fitness='truth' needs a ground-truth contour map.")
        targets = truths
    elif fitness == "paper":
        targets = [
            canny_reference(img) if ref is None else ref
            for img, ref in zip(images, refs, strict=True)
        ]
    else:
        targets = [None] * len(images)
    objectives = [
        ImageObjective(
            img,
            kind=fitness,
            target=t,
            threshold_mode=threshold_mode,
            seams=seams,
            cache_bytes=(1 << 30) // len(images),
            backend=backend,
        )
        for img, t in zip(images, targets, strict=True)
    ]

    low = np.array([box["m"][0], box["n"][0], box["threshold"][0]] * n_configs, dtype=float)
    high = np.array([box["m"][1], box["n"][1], box["threshold"][1]] * n_configs, dtype=float)
    integer = np.array([True, True, False] * n_configs)
    space = (low, high, integer)

    own_pool = None
    if executor is None and workers is not None and workers > 1:
        from concurrent.futures import ProcessPoolExecutor

        # A fork server, not fork: a worker forked from a process that has run OpenCV's
        # thread pool (the fitness's Canny reference) can hang in its first OpenCV call
        # (csm imports no other package here, so not benchmarks.executor.worker_context).
        methods = multiprocessing.get_all_start_methods()
        context = multiprocessing.get_context("forkserver" if "forkserver" in methods else None)
        executor = own_pool = ProcessPoolExecutor(max_workers=workers, mp_context=context)
    chunks = workers or getattr(executor, "workers", None) or 2
    # The GA records its own generations (with mutation rate and diversity).
    ev = _Evaluator(
        objectives, symmetric, executor, chunks, None if optimizer == "ga" else callback, constraint
    )
    rng = np.random.default_rng(seed)
    try:
        archive = []
        if optimizer == "ga":
            history, archive = _run_ga(
                ev,
                rng,
                space,
                population,
                generations,
                crossover,
                mutation,
                elite,
                tsize,
                callback,
            )
        elif optimizer == "random":
            history = _run_random(ev, rng, space, population, generations)
        else:
            history = _run_de(ev, rng, space, population, generations, crossover)
    finally:
        if own_pool is not None:
            own_pool.shutdown()
    if ev.best_genes is None:
        raise ValueError("Invalid constraint: it rejected every candidate evaluated.")
    if not archive:
        _archive_add(archive, ev.best, ev.best_genes)

    return OptimizeResult(
        configs=_configs(ev.best_genes, symmetric),
        fitness=ev.best,
        history=history,
        evaluations=ev.evaluations,
        elapsed_s=time.perf_counter() - started,
        local_maxima=[
            {"fitness": f, "configs": [c.to_dict() for c in _configs(g, symmetric)]}
            for f, g in archive
        ],
        initial=None
        if ev.initial is None
        else {
            "fitness": ev.initial[0],
            "configs": [c.to_dict() for c in _configs(ev.initial[1], symmetric)],
        },
        optimizer=optimizer,
        fitness_name=fitness
        if isinstance(fitness, str)
        else getattr(fitness, "__name__", "custom"),
        threshold_mode=threshold_mode,
        seams=seams,
        symmetric=symmetric,
        seed=int(seed),
        bounds={k: list(v) for k, v in box.items()},
    )
