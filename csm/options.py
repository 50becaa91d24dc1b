"""The options of :func:`csm.optimize` and their checks: one job, what a search may be given.

:func:`check_options` checks every option and returns them as one :class:`Options`;
:func:`check_images` checks the images and their contour maps. Each error names the
parameter and the value received.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from .backends import BACKENDS
from .configs import FLOAT32_MAX, MAX_BLOCK, check_mode
from .image import as_gray, check_image
from .optimizers import OPTIMIZERS
from .optimizers.ga import ADAPTIVE

__all__ = [
    "DEFAULT_BOUNDS",
    "FITNESSES",
    "LIMITS",
    "OPTIMIZERS",
    "Options",
    "check_images",
    "check_options",
]

#: The fitnesses by name (a callable is accepted too).
FITNESSES = ("paper", "truth")

#: Search ranges by threshold mode. Raw distances of an n-pixel line grow like
#: contrast x sqrt(n), rms ones are in gray levels.
DEFAULT_BOUNDS = {
    "raw": {"m": (2, 32), "n": (2, 32), "threshold": (1.0, 500.0)},
    "rms": {"m": (2, 32), "n": (2, 32), "threshold": (1.0, 100.0)},
}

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


@dataclass(frozen=True)
class Options:
    """The checked options of one :func:`csm.optimize` call (see there for each).

    ``configs`` is the number of configurations, ``bounds`` the full
    ``{"m", "n", "threshold"}`` mapping of (min, max) pairs, ``mutation`` the
    (initial, min, max) rates.
    """

    configs: int
    bounds: dict
    population: int
    generations: int
    crossover: float
    mutation: tuple
    elite: int
    tournament: int
    fitness: str | Callable
    optimizer: str
    symmetric: bool
    seed: int
    workers: int | None
    executor: object
    threshold_mode: str
    seams: bool
    constraint: Callable | None
    callback: Callable | None
    backend: str


def check_options(
    *,
    configs,
    bounds,
    population,
    generations,
    crossover,
    mutation,
    elite,
    tournament,
    fitness,
    optimizer,
    symmetric,
    seed,
    workers,
    executor,
    threshold_mode,
    seams,
    constraint,
    callback,
    backend,
) -> Options:
    """Check the options of :func:`csm.optimize` (which documents each).

    Returns
    -------
    Options

    Raises
    ------
    ValueError
        On the first invalid option; the message names it and the value received.
    """
    threshold_mode = check_mode(threshold_mode)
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
    return Options(
        configs=n_configs,
        bounds=box,
        population=population,
        generations=generations,
        crossover=crossover,
        mutation=mutation,
        elite=elite,
        tournament=tsize,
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


def check_images(image, *, reference, truth, fitness) -> tuple[list, list, list]:
    """Check the images of :func:`csm.optimize` and their contour maps.

    Parameters
    ----------
    image : array_like or list of array_like
        One image, or a non-empty list of them.
    reference, truth : array_like, list of array_like or None
        One contour map per image (or None): bool, or numbers all 0 or 1, of the
        image's (H, W). Both are checked whenever given.
    fitness : str or callable
        The checked fitness: ``"truth"`` requires every ``truth`` map.

    Returns
    -------
    images : list of ndarray
        The checked images (:func:`csm.image.check_image`).
    references, truths : list of (ndarray of bool or None)
        One map per image.

    Raises
    ------
    ValueError
        On an invalid image or contour map, naming it (``image[1]``, ``truth[0]``).
    """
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
    if fitness == "truth" and any(t is None for t in truths):
        raise ValueError("Invalid truth. fitness='truth' needs a ground-truth contour map.")
    return images, refs, truths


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
    kind = f"integers in [1, {MAX_BLOCK}]" if integer else f"numbers in [0, {FLOAT32_MAX:.7g}]"
    for v in (low, high):
        ok = (
            _is_int(v) and 1 <= v <= MAX_BLOCK
            if integer
            else (
                isinstance(v, numbers.Real)
                and not isinstance(v, (bool, np.bool_))
                and 0 <= v <= FLOAT32_MAX  # NaN, inf and ints beyond float fail it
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
        return ADAPTIVE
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
