"""Genetic operators on a population of gene vectors (one row per individual).

A gene vector holds (m, n, threshold) for each configuration. Integer genes (block
sizes) are stored as whole floats and stay whole; every random draw comes from the
``numpy.random.Generator`` passed in, so the optimiser is reproducible.
"""

from __future__ import annotations

import numpy as np

__all__ = ["diversity", "mutate", "random_population", "tournament", "two_point_crossover"]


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
