"""Uniform random search: the baseline of the optimisers, with the GA's budget and fitness."""

from __future__ import annotations

from .. import genes as ops

__all__ = ["run"]


def run(ev, rng, space, options) -> tuple[list, list]:
    """Score ``options.generations`` batches of ``options.population`` uniform candidates.

    Parameters and returns are those of :func:`csm.optimizers.ga.run`; the history is
    the evaluator's (one record per batch) and the archive is empty.
    """
    low, high, integer = space
    for _ in range(options.generations):
        ev(ops.random_population(rng, options.population, low, high, integer))
    return ev.history, []
