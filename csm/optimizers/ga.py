"""The paper's genetic algorithm (Poliarus & Poliakov 2026, section 5).

Tournament selection, two-point crossover over the gene vector, adaptive mutation,
elitism, and a memory of the local maxima met when the search stalls: those maxima and
random immigrants replace the last children, so the search can leave a local maximum
without losing what it found.
"""

from __future__ import annotations

import math

import numpy as np

from .. import genes as ops

__all__ = ["ADAPTIVE", "run"]

#: Adaptive mutation: (initial rate, lowest, highest).
ADAPTIVE = (0.1, 0.02, 0.5)
_RISE, _FALL = 1.5, 0.7  # rate factors when the best stalls / improves
_STALL_RISE = 2  # generations without improvement before the rate rises
_PATIENCE = 6  # ... before the best is memorised as a local maximum and immigrants enter
_DIVERSITY_FLOOR = 0.02  # below this relative gene spread the population has collapsed
_MEMORY = 5  # local maxima kept


def _archive_add(archive, fitness, genes):
    """Keep the ``_MEMORY`` best distinct individuals, best first."""
    if genes is None:  # nothing accepted yet
        return
    if any(np.array_equal(genes, g) for _, g in archive):
        return
    archive.append((float(fitness), genes.copy()))
    archive.sort(key=lambda item: -item[0])
    del archive[_MEMORY:]


def run(ev, rng, space, options) -> tuple[list, list]:
    """Run the GA on the evaluator ``ev`` within ``space`` (:func:`csm.genes.search_space`).

    Parameters
    ----------
    ev : csm.evaluator.Evaluator
        Scores every generation; the GA records its own history (with the mutation
        rate and the diversity), so ``ev`` should have no callback.
    rng : numpy.random.Generator
        Every random draw.
    space : (low, high, integer)
        The gene vector's bounds.
    options : csm.options.Options
        ``population``, ``generations``, ``crossover``, ``mutation`` (the checked
        (initial, min, max) rates), ``elite``, ``tournament`` and ``callback``.

    Returns
    -------
    history : list of dict
        One record per generation.
    archive : list of (float, ndarray)
        The local maxima memorised and the final best, best first.
    """
    population, generations = options.population, options.generations
    crossover, elite, tsize = options.crossover, options.elite, options.tournament
    mutation, callback = options.mutation, options.callback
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
