"""SciPy's differential evolution on CSM's genes, with the GA's budget, fitness and start.

Integer genes go through SciPy's ``integrality`` option; the initial population is the
GA's first draw, and SciPy's own generator is seeded from the optimiser's.
"""

from __future__ import annotations

import numpy as np

from .. import genes as ops

__all__ = ["run"]

_DE_PENALTY = 1e12  # energy of candidates the constraint rejects


def run(ev, rng, space, options) -> tuple[list, list]:
    """Run :func:`scipy.optimize.differential_evolution` on the evaluator ``ev``.

    Parameters and returns are those of :func:`csm.optimizers.ga.run` (``population``,
    ``generations`` and ``crossover``, SciPy's recombination constant, are read); the
    history is the evaluator's and the archive is empty.
    """
    population, generations, crossover = options.population, options.generations, options.crossover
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
    return ev.history, []
