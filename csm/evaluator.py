"""The optimiser's evaluator: fitness of batches of gene vectors, memoised, in parallel.

Every optimiser hands its candidates to one :class:`Evaluator`, which decodes them
(:mod:`csm.genes`), applies the constraint, looks up repeated candidates, scores the
others in this process or on an executor (:func:`_score_chunk` is what workers run)
and keeps the best so far and one history record per batch.
"""

from __future__ import annotations

import math

import numpy as np

from .genes import decode, to_configs

__all__ = ["Evaluator"]


def _score_chunk(task) -> list[float]:
    """Worker entry point: mean fitness over the images of each gene vector."""
    objectives, symmetric, genes = task
    scores = []
    for row in genes:
        configs = decode(row, symmetric)
        scores.append(float(np.mean([obj(configs) for obj in objectives])))
    return scores


class Evaluator:
    """Evaluates batches of gene vectors, in process or on an executor, with a memo.

    Parameters
    ----------
    objectives : sequence of callable
        One fitness per image (:class:`csm.fitness.ImageObjective`); a candidate scores
        their mean.
    symmetric : bool
        How gene vectors decode (:func:`csm.genes.decode`).
    executor : object with ``map(fn, iterable)`` or None
        Runs the scoring of chunks of a batch; None scores in this process.
    chunks : int
        Chunks a batch is split into on the executor.
    callback : callable, optional
        Called with each batch's history record.
    constraint : callable, optional
        ``constraint(configs) -> bool``; rejected candidates score ``-inf`` unevaluated.

    Attributes
    ----------
    evaluations : int
        Candidates evaluated so far, repeats included.
    best, best_genes : float, ndarray or None
        The best fitness so far and its genes (None until a candidate is accepted).
    initial : (float, ndarray) or None
        The best of the first batch.
    history : list of dict
        One record per batch (see :class:`csm.OptimizeResult`).
    """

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
            feasible = [k for k in todo if self.constraint(to_configs(k, self.symmetric))]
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
