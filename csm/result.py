"""What the optimiser returns: :class:`OptimizeResult`, and its curves as tidy records.

:meth:`OptimizeResult.to_dict` writes the settings file that :func:`csm.load_configs`
reads back.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

__all__ = ["OptimizeResult", "convergence_records"]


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
        """JSON-able dict; :func:`csm.load_configs` reads its ``configs``/``threshold_mode``/``seams``."""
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
