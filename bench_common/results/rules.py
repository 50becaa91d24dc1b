"""The rules by which the obstacle columns of a results table are read, shared by writer and reader.

They live in the results layer, not in :mod:`benchmarks.metrics`, because they say what the
columns *mean*: the runner scores with them and the report states and applies them, and the
report must read a results directory without importing the package that wrote it.

* a part is **found** when at least :data:`FOUND_FRACTION` of its contour pixels are
  matched (the runner also records it in ``metadata.json``, ``parts.found_fraction``);
* **the flood rule**: a map whose false contour rate on the walkable ground
  (``ground_false_rate``) exceeds :data:`FLOODED_GROUND` marks nearly everything: it
  "finds" every critical part and tells a walker nothing. The results' obstacle columns
  stay as measured; the report, the claims and the walking sequences' flood-aware columns
  apply this one rule, map by map.
"""

from __future__ import annotations

import numpy as np

__all__ = ["FLOODED_GROUND", "FOUND_FRACTION", "flooded", "unflooded"]

#: Share of a part's contour pixels that must be matched for the part to be found.
FOUND_FRACTION = 0.5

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
