"""The flood rule: a map that takes too much of the walkable ground for contour finds no part.

A map whose false contour rate on the walkable ground
(:func:`benchmarks.metrics.parts.false_contour_rate`) exceeds :data:`FLOODED_GROUND` marks
nearly everything: it "finds" every critical part and tells a walker nothing. The results'
obstacle columns stay as measured (a part is found by its matched fraction); the report, the
claims and the walking sequences' flood-aware columns apply this one rule, map by map.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FLOODED_GROUND", "flooded", "unflooded"]

#: The share of the walkable ground above which a map floods (its ``ground_false_rate``).
FLOODED_GROUND = 0.2


def flooded(ground_false_rate) -> np.ndarray:
    """Whether each map floods the ground: its rate above :data:`FLOODED_GROUND` (NaN, a
    scene without ground, never floods).

    Examples
    --------
    >>> flooded([0.05, 0.25, float("nan")]).tolist()
    [False, True, False]
    """
    rate = np.asarray(ground_false_rate, dtype=float)
    with np.errstate(invalid="ignore"):
        return rate > FLOODED_GROUND


def unflooded(values, ground_false_rate) -> np.ndarray:
    """``values`` (a part score or found flag per map) with every flooded map's set to 0
    (its parts not found); NaN (does not apply) stays NaN.

    Examples
    --------
    >>> unflooded([1.0, 1.0, float("nan")], [0.05, 0.5, 0.5]).tolist()
    [1.0, 0.0, nan]
    """
    values = np.asarray(values, dtype=float)
    return np.where(flooded(ground_false_rate) & ~np.isnan(values), 0.0, values)
