"""The optimisers of :func:`csm.optimize`, one module each, and the table of their names.

- :mod:`csm.optimizers.ga`: the paper's genetic algorithm;
- :mod:`csm.optimizers.random_search`: uniform random search;
- :mod:`csm.optimizers.de`: SciPy's differential evolution.

Each module's ``run(ev, rng, space, options) -> (history, archive)`` spends the budget
``options.population * options.generations`` on the evaluator ``ev``
(:class:`csm.evaluator.Evaluator`), drawing from ``rng`` only.
"""

from __future__ import annotations

from . import de, ga, random_search

__all__ = ["OPTIMIZERS", "RUNS"]

#: Each optimiser's ``run``, by the name :func:`csm.optimize` takes.
RUNS = {"ga": ga.run, "random": random_search.run, "de": de.run}

#: The names of the optimisers.
OPTIMIZERS = tuple(RUNS)
