"""The optimiser's gene vectors: their layout, decoding and genetic operators.

A gene vector holds (m, n, threshold) for each configuration; a population is an
array of them, one row per individual. Integer genes (block sizes) are stored as whole
floats and stay whole under every operator; every random draw comes from the
``numpy.random.Generator`` passed in, so the optimiser is reproducible.
"""

from __future__ import annotations

import numpy as np

from .configs import Config

__all__ = [
    "decode",
    "diversity",
    "mutate",
    "random_population",
    "search_space",
    "to_configs",
    "tournament",
    "two_point_crossover",
]


def search_space(bounds, count) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The gene vector's bounds for ``count`` configurations.

    Parameters
    ----------
    bounds : mapping
        ``{"m": (lo, hi), "n": (lo, hi), "threshold": (lo, hi)}``, checked.
    count : int
        Configurations per gene vector.

    Returns
    -------
    low, high : ndarray of float, shape (3 * count,)
        Each gene's bounds.
    integer : ndarray of bool, shape (3 * count,)
        True for the integer genes (m and n).
    """
    low = np.array([bounds["m"][0], bounds["n"][0], bounds["threshold"][0]] * count, dtype=float)
    high = np.array([bounds["m"][1], bounds["n"][1], bounds["threshold"][1]] * count, dtype=float)
    integer = np.array([True, True, False] * count)
    return low, high, integer


def decode(genes, symmetric) -> list[tuple[int, int, float]]:
    """The ``(m, n, threshold)`` triples of a gene vector.

    Parameters
    ----------
    genes : sequence of float
        ``(m, n, threshold)`` per configuration, flat.
    symmetric : bool
        Follow each triple (m, n, t) with (n, m, t), the paper's structure.

    Returns
    -------
    list of (int, int, float)

    Examples
    --------
    >>> decode([4.0, 8.0, 30.0], True)
    [(4, 8, 30.0), (8, 4, 30.0)]
    """
    triples = []
    for k in range(0, len(genes), 3):
        m, n, t = int(genes[k]), int(genes[k + 1]), float(genes[k + 2])
        triples.append((m, n, t))
        if symmetric:
            triples.append((n, m, t))
    return triples


def to_configs(genes, symmetric) -> list[Config]:
    """:func:`decode` as checked :class:`csm.Config` objects."""
    return [Config(m, n, t) for m, n, t in decode(genes, symmetric)]


def random_population(rng, size, low, high, integer) -> np.ndarray:
    """``size`` vectors uniform within [low, high]; integer genes uniform on the integers."""
    pop = rng.uniform(low, high, size=(size, low.size))
    ints = rng.integers(
        low[integer].astype(np.int64),
        high[integer].astype(np.int64) + 1,
        size=(size, int(np.count_nonzero(integer))),
    )
    pop[:, integer] = ints
    return pop


def tournament(rng, fitness, count, size) -> np.ndarray:
    """Indices of ``count`` winners of tournaments among ``size`` random contestants.

    Contestants are drawn with replacement; the fittest wins, the first drawn on ties.
    """
    fitness = np.asarray(fitness)
    contestants = rng.integers(0, fitness.size, size=(count, size))
    best = np.argmax(fitness[contestants], axis=1)
    return contestants[np.arange(count), best]


def two_point_crossover(a, b, start, stop) -> tuple[np.ndarray, np.ndarray]:
    """Children of ``a`` and ``b`` with genes ``start:stop`` swapped."""
    child_a, child_b = a.copy(), b.copy()
    child_a[start:stop], child_b[start:stop] = b[start:stop], a[start:stop]
    return child_a, child_b


def mutate(rng, pop, rate, low, high, integer, *, scale=0.1) -> np.ndarray:
    """Gaussian mutation of each gene with probability ``rate``, kept within bounds.

    The step's standard deviation is ``scale`` times the gene's range; integer genes
    round it and move by at least one, so a mutation always changes them (unless the
    range is a single value).
    """
    pop = pop.copy()
    span = high - low
    hit = rng.random(pop.shape) < rate
    step = rng.normal(0.0, 1.0, size=pop.shape) * (scale * span)
    int_step = np.where(step[:, integer] >= 0, 1.0, -1.0) * np.maximum(
        1.0, np.abs(np.rint(step[:, integer]))
    )
    step[:, integer] = int_step
    pop = np.where(hit, pop + step, pop)
    # Reflect at the bounds so the edges of the range are not over-sampled.
    over, under = pop > high, pop < low
    pop = np.where(over, 2 * high - pop, pop)
    pop = np.where(under, 2 * low - pop, pop)
    pop = np.clip(pop, low, high)
    pop[:, integer] = np.rint(pop[:, integer])
    return pop


def diversity(pop, low, high) -> float:
    """Mean standard deviation of the genes, each relative to its range (0 = clones)."""
    span = np.where(high > low, high - low, 1.0)
    return float(np.mean(np.std(pop, axis=0) / span))
