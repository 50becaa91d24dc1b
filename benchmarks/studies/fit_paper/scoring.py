"""Ours against the paper: the cells compared, their counts and the ranking rule.

Ranking rule (conditions and CSM settings alike): most values within the tolerance,
then the smallest sum of absolute errors over the values compared, then the first in
grid order. Beside that count K, a stricter one is reported (not ranked on): the values
also within ``relative_tolerance`` of the paper's value, relative to it, since an
absolute tolerance says little about a paper value smaller than itself (the paper's
Canny precisions of 0.0034 to 0.0065).
"""

from __future__ import annotations

import numpy as np

from .grid import Grid

__all__ = [
    "METHODS",
    "METRICS",
    "SHAPES",
    "check_target",
    "compare_cells",
    "rank",
    "rank_key",
    "summarize",
]

#: The shapes, detector rows and metrics of the paper's Table 1 that are compared.
SHAPES = ("rectangle", "triangle", "circle")
METHODS = ("sobel", "canny")
METRICS = ("precision", "recall")


def rank_key(reproduced: int, abs_error_sum: float, index: int) -> tuple:
    """Sort key of the ranking rule: most reproduced, then least error, then grid order."""
    return (-reproduced, abs_error_sum, index)


def compare_cells(values: dict, target: dict, methods, grid: Grid) -> list[dict]:
    """Ours against the paper, one row per (shape, method, metric) of ``target``.

    ``within``: ``|ours - paper| <= grid.tolerance``; ``within_relative``: that and
    ``|ours - paper| <= grid.relative_tolerance * |paper|``.
    """
    cells = []
    for shape in SHAPES:
        for method in methods:
            for metric in METRICS:
                ours = values[shape][method][metric]
                paper = float(target[shape][method][metric])
                error = abs(ours - paper)
                cells.append(
                    {
                        "shape": shape,
                        "method": method,
                        "metric": metric,
                        "ours": ours,
                        "paper": paper,
                        "abs_error": error,
                        "within": bool(error <= grid.tolerance),
                        "within_relative": bool(
                            error <= grid.tolerance
                            and error <= grid.relative_tolerance * abs(paper)
                        ),
                    }
                )
    return cells


def summarize(cells: list[dict]) -> dict:
    """``reproduced`` (K), ``reproduced_strict`` (of those, also within the relative
    tolerance) and ``abs_error_sum`` of some cells."""
    return {
        "reproduced": sum(c["within"] for c in cells),
        "reproduced_strict": sum(c["within_relative"] for c in cells),
        "abs_error_sum": float(sum(c["abs_error"] for c in cells)),
    }


def rank(summary: dict, index: int) -> tuple:
    """:func:`rank_key` of a :func:`summarize` of the ``index``-th condition or setting."""
    return rank_key(summary["reproduced"], summary["abs_error_sum"], index)


def check_target(target, methods) -> None:
    """Raise ValueError unless ``target`` gives a finite value for every shape of
    :data:`SHAPES`, method of ``methods`` and metric of :data:`METRICS`."""
    for shape in SHAPES:
        for method in methods:
            for metric in METRICS:
                try:
                    value = float(target[shape][method][metric])
                except (KeyError, TypeError, ValueError):
                    raise ValueError(
                        f"Invalid target. Should give {metric} of {method} on the {shape}. "
                        f"Got: {target!r}"
                    ) from None
                if not np.isfinite(value):
                    raise ValueError(f"Invalid target {shape}/{method}/{metric}. Got: {value!r}")
