"""What Table 1 (c) finds in the fit-paper files: the cells the best condition misses, the
detector rows some condition reproduces, and the cells no condition explains.

Pure functions of ``fit_paper.json`` and its conditions table
(:mod:`bench_common.results.fit_paper`); :mod:`reports.sections.table1c` renders them.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from bench_common.results.fit_paper import CONDITION_KEYS

__all__ = ["condition_label", "missed_cells", "row_fits", "unexplained_cells", "value_text"]


def value_text(value) -> str:
    """A condition's value as the text writes it (``true``, ``0.5``, ``inner4``)."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value)).lower()
    if isinstance(value, (float, np.floating)):
        return f"{float(value):g}"
    return str(value)


def condition_label(row) -> str:
    """A condition as ``key=value`` pairs over :data:`CONDITION_KEYS`."""
    return " ".join(f"{key}={value_text(row[key])}" for key in CONDITION_KEYS)


def missed_cells(fit: dict, conditions: pd.DataFrame) -> list[dict]:
    """The paper's cells that the best condition does not reproduce, and the closest any
    condition came.

    Parameters
    ----------
    fit : dict
        ``fit_paper.json``.
    conditions : pandas.DataFrame
        ``fit_paper_conditions.csv``: one row per condition tried.

    Returns
    -------
    list of dict
        Per missed cell: ``shape``, ``method``, ``metric``, ``paper``; ``closest`` (the
        value nearest the paper's over every condition), ``closest_error``,
        ``closest_condition``, ``closest_reproduced`` (how many of the values that
        condition reproduces; for a cell some condition reproduces, that one of them which
        reproduces most) and ``closest_reproduced_strict`` (how many by the strict count);
        ``reproducing`` (how many conditions reproduce it); ``low`` and ``high`` (the range
        over every condition);
        ``explained`` (some condition reproduces it within the tolerance) and ``others``
        (the same method and metric on the other shapes under the closest condition:
        ``{shape: (ours, paper)}``).
    """
    tolerance = float(fit["tolerance"])
    paper = {(c["shape"], c["method"], c["metric"]): c["paper"] for c in fit["best"]["cells"]}
    out = []
    for cell in fit["best"]["cells"]:
        if cell["within"]:
            continue
        key = (cell["shape"], cell["method"], cell["metric"])
        errors = (conditions["_".join(key)] - cell["paper"]).abs()
        within = conditions[errors <= tolerance]
        if within.empty:
            closest = conditions.loc[errors.idxmin()]
        else:  # of the conditions reproducing it, the one reproducing most in all
            order = ["reproduced", "abs_error_sum", "index"]
            closest = within.sort_values(order, ascending=[False, True, True]).iloc[0]
        others = {
            shape: (float(closest["_".join((shape, *key[1:]))]), paper[(shape, *key[1:])])
            for shape in dict.fromkeys(c["shape"] for c in fit["best"]["cells"])
            if shape != cell["shape"]
        }
        out.append(
            {
                **{k: cell[k] for k in ("shape", "method", "metric", "paper")},
                "closest": float(closest["_".join(key)]),
                "closest_error": float(abs(closest["_".join(key)] - cell["paper"])),
                "reproducing": len(within),
                "closest_condition": condition_label(closest),
                "closest_reproduced": int(closest["reproduced"]),
                "closest_reproduced_strict": int(closest["reproduced_strict"]),
                "low": float(conditions["_".join(key)].min()),
                "high": float(conditions["_".join(key)].max()),
                "explained": bool(errors.min() <= tolerance),
                "others": others,
            }
        )
    return out


def row_fits(fit: dict, conditions: pd.DataFrame) -> list[dict]:
    """Each of the paper's rows (a method on a shape) on its own: the conditions that fit it.

    A row's fit under a condition is ranked by the fit's own rule, over the row's values
    only: most within the tolerance, then the smallest sum of absolute errors, then grid
    order.

    Parameters
    ----------
    fit : dict
        ``fit_paper.json``.
    conditions : pandas.DataFrame
        ``fit_paper_conditions.csv``: one row per condition tried.

    Returns
    -------
    list of dict
        Per row, in the order of the fit's cells: ``shape``, ``method``, ``compared``
        (its values), ``reproduced`` (the most of them any condition reproduces),
        ``abs_error_sum`` and ``condition`` (the label of the condition ranked first),
        ``index`` (its grid index), ``matching`` (the grid indices of every condition
        reproducing ``reproduced`` values) and ``admitted`` (per condition key, the
        sorted values among those conditions).
    """
    tolerance = float(fit["tolerance"])
    rows: dict[tuple, list[dict]] = {}
    for cell in fit["best"]["cells"]:
        rows.setdefault((cell["shape"], cell["method"]), []).append(cell)
    out = []
    for (shape, method), cells in rows.items():
        errors = [
            (conditions["_".join((shape, method, c["metric"]))] - c["paper"]).abs() for c in cells
        ]
        within = sum((e <= tolerance).astype(int) for e in errors)
        error = sum(errors)
        ranked = conditions.assign(_within=within, _error=error).sort_values(
            ["_within", "_error", "index"], ascending=[False, True, True]
        )
        top = ranked.iloc[0]
        matching = ranked[ranked["_within"] == top["_within"]]
        out.append(
            {
                "shape": shape,
                "method": method,
                "compared": len(cells),
                "reproduced": int(top["_within"]),
                "abs_error_sum": float(top["_error"]),
                "condition": condition_label(top),
                "index": int(top["index"]),
                "matching": sorted(int(i) for i in matching["index"]),
                "admitted": {key: sorted(set(matching[key].tolist())) for key in CONDITION_KEYS},
            }
        )
    return out


def unexplained_cells(fit: dict, conditions: pd.DataFrame) -> list[dict]:
    """The cells of :func:`missed_cells` that no tried condition reproduces."""
    return [cell for cell in missed_cells(fit, conditions) if not cell["explained"]]
