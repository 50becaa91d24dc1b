"""Report section "Table 1 (c)": Table 1 under the conditions that best reproduce it.

Reads what ``csm-bench fit-paper --out DIR`` wrote into the results directory:
``fit_paper.json`` (the best condition, its cells against the paper's, the CSM fit) and
``fit_paper_conditions.csv`` (every condition tried). Runs nothing and imports no
package that computes results: the section is a function of those two files.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from .document import Bullets, Heading, Paragraph, fmt_number

__all__ = ["CONDITIONS_CSV", "FIT_JSON", "TITLE", "missed_cells", "table1c", "unexplained_cells"]

FIT_JSON = "fit_paper.json"
CONDITIONS_CSV = "fit_paper_conditions.csv"
TITLE = "Table 1 (c): under the conditions that best reproduce the paper"
CONDITION_KEYS = ("contour", "size", "noise_sigma", "sobel_thinning")
_NAMES = {"sobel": "Sobel", "canny": "Canny", "csm": "CSM"}


def _text(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value)).lower()
    if isinstance(value, (float, np.floating)):
        return f"{float(value):g}"
    return str(value)


def _label(row) -> str:
    return " ".join(f"{key}={_text(row[key])}" for key in CONDITION_KEYS)


def _values(values) -> str:
    return ", ".join(_text(v) for v in values)


def _cell_name(cell: dict) -> str:
    return f"{cell['shape']} {_NAMES.get(cell['method'], cell['method'])} {cell['metric']}"


def _cells_frame(cells: list[dict]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(numbers, display) of ours against the paper, one row per cell."""
    numbers = pd.DataFrame(cells)
    numbers["difference"] = numbers["ours"] - numbers["paper"]
    display = pd.DataFrame(
        {
            "shape": numbers["shape"],
            "method": [_NAMES.get(m, m) for m in numbers["method"]],
            "metric": numbers["metric"],
            "ours": [fmt_number(v) for v in numbers["ours"]],
            "paper": [fmt_number(v) for v in numbers["paper"]],
            "\u0394": [f"{v:+.4f}" for v in numbers["difference"]],
            "reproduced": ["yes" if w else "no" for w in numbers["within"]],
        }
    )
    return numbers, display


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
        ``closest_condition`` and ``closest_reproduced`` (how many of the values that
        condition reproduces; for a cell some condition reproduces, that one of them which
        reproduces most); ``reproducing`` (how many conditions reproduce it); ``low`` and ``high`` (the range over every condition);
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
                "closest_condition": _label(closest),
                "closest_reproduced": int(closest["reproduced"]),
                "low": float(conditions["_".join(key)].min()),
                "high": float(conditions["_".join(key)].max()),
                "explained": bool(errors.min() <= tolerance),
                "others": others,
            }
        )
    return out


def unexplained_cells(fit: dict, conditions: pd.DataFrame) -> list[dict]:
    """The cells of :func:`missed_cells` that no tried condition reproduces."""
    return [cell for cell in missed_cells(fit, conditions) if not cell["explained"]]


def _others_text(cell: dict) -> str:
    parts = [
        f"{fmt_number(ours)} on the {shape} (paper {fmt_number(paper)})"
        for shape, (ours, paper) in cell["others"].items()
    ]
    name = _NAMES.get(cell["method"], cell["method"])
    return f"there {name}'s {cell['metric']} is " + " and ".join(parts)


def _why(cell: dict, cells_compared: int) -> str:
    """One sentence per missed cell, from its numbers."""
    paper, low, high = cell["paper"], cell["low"], cell["high"]
    closest = (
        f"`{cell['closest_condition']}` ({fmt_number(cell['closest'])}, |\u0394| "
        f"{cell['closest_error']:.4f}), which reproduces {cell['closest_reproduced']} of "
        f"{cells_compared} values"
    )
    if cell["explained"]:
        return (
            f"{_cell_name(cell)} ({fmt_number(paper)}) is reproduced under "
            f"{cell['reproducing']} condition{'s' if cell['reproducing'] != 1 else ''}, the "
            f"best of them {closest}; "
            f"{_others_text(cell)}."
        )
    if paper > high or paper < low:
        side = "above" if paper > high else "below"
        bound = f"at most {fmt_number(high)}" if paper > high else f"at least {fmt_number(low)}"
        return (
            f"{_cell_name(cell)}: the paper's {fmt_number(paper)} lies {side} every tried "
            f"condition's ({bound}); the closest is {closest}. No condition of the grid "
            "produces it."
        )
    return (
        f"{_cell_name(cell)}: the paper's {fmt_number(paper)} lies inside the range tried "
        f"({fmt_number(low)} to {fmt_number(high)}), but no condition comes within the "
        f"tolerance; the closest is {closest}; {_others_text(cell)}."
    )


def _small_values(cells: list[dict], tolerance: float) -> list:
    """A caveat for paper values below the tolerance itself: "within" says little there."""
    small = [c for c in cells if c["paper"] < tolerance]
    if not small:
        return []
    ratios = ", ".join(
        f"{_cell_name(c)} {fmt_number(c['ours'])} against {fmt_number(c['paper'])}" for c in small
    )
    return [
        Paragraph(
            f"{len(small)} of the paper's values are smaller than the tolerance {tolerance:g}, "
            "so any value up to the paper's plus the tolerance counts as reproduced for them; "
            f"compare them as ratios instead: {ratios}."
        )
    ]


def _missing_blocks() -> list:
    return [
        Paragraph(
            f"Not in this results directory: {FIT_JSON}. Produce it with "
            "`csm-bench fit-paper --out DIR`, DIR being this results directory, and rebuild "
            "the report."
        )
    ]


def table1c(ctx) -> list:
    """The section's blocks, from ``ctx.results_dir`` (the builder's context).

    ``ctx`` needs ``results_dir`` (a Path) and ``add_table(name, numbers, display,
    caption)``, as :class:`reports.build._Context` has.
    """
    folder = Path(ctx.results_dir)
    blocks = [Heading(TITLE)]
    path = folder / FIT_JSON
    if not path.is_file():
        return blocks + _missing_blocks()
    fit = json.loads(path.read_text(encoding="utf-8"))
    best, tolerance = fit["best"], float(fit["tolerance"])
    grid = fit.get("grid", {})
    blocks.append(
        Paragraph(
            "The paper does not say how its ground truth was drawn, how large its images "
            "were, or whether they were noisy. `csm-bench fit-paper` scored Sobel and Canny "
            "at MATLAB's defaults, pixel-exact, on the three shapes (the mean over scene "
            f"seeds {_values(grid.get('seeds', []))}) under every condition of the grid "
            f"{grid.get('source', '')}: ground-truth definitions "
            f"{_values(grid.get('contours', []))}; image sides {_values(grid.get('sizes', []))}; "
            f"Gaussian noise sigma {_values(grid.get('noise_sigmas', []))}; Sobel thinning "
            f"{_values(grid.get('sobel_thinning', []))}."
            f" Ranking: {fit['rule']}. The best condition is `{best['label']}`; it reproduces "
            f"{best['reproduced']} of the paper's {best['cells_compared']} Sobel and Canny "
            f"precision and recall values within {tolerance:g}."
        )
    )
    numbers, display = _cells_frame(best["cells"])
    blocks.append(
        ctx.add_table(
            "table1c_best_conditions",
            numbers,
            display,
            f"Sobel and Canny under `{best['label']}`: ours against the paper's",
        )
    )
    blocks += _small_values(best["cells"], tolerance)
    blocks += _missed_blocks(folder, fit)
    blocks += _csm_blocks(ctx, fit.get("csm"), tolerance)
    return blocks


def _csm_blocks(ctx, csm: dict | None, tolerance: float) -> list:
    if not csm:
        return [Paragraph("The fit has no CSM search (the target had no CSM rows).")]
    best = csm["best"]
    numbers, display = _cells_frame(best["cells"])
    return [
        Paragraph(
            "Under the same condition, CSM's block sizes and thresholds were searched for "
            f"the setting closest to the paper's CSM rows: {csm['budget']} settings of "
            f"{csm['configs_per_setting']} configurations each, seed {csm['seed']}, by a "
            f"{csm['search']}, ranked by the same rule. The best, configurations "
            f"(m, n, threshold) {best['configs']}, reproduces "
            f"{best['reproduced']} of {best['cells_compared']} values within {tolerance:g} "
            f"(sum of absolute errors {best['abs_error_sum']:.4f})."
        ),
        ctx.add_table(
            "table1c_csm", numbers, display, "CSM at the closest setting: ours against the paper's"
        ),
    ]


def _missed_blocks(folder: Path, fit: dict) -> list:
    path = folder / CONDITIONS_CSV
    if not path.is_file():
        return [Paragraph(f"Not in this results directory: {CONDITIONS_CSV}.")]
    cells = missed_cells(fit, pd.read_csv(path))
    tolerance, compared = float(fit["tolerance"]), fit["best"]["cells_compared"]
    if not cells:
        return []
    blocks = []
    for explained, intro in (
        (False, f"Values that no tried condition reproduces within {tolerance:g}:"),
        (True, "Values that other conditions reproduce, at the cost of the rest:"),
    ):
        items = tuple(_why(c, compared) for c in cells if c["explained"] == explained)
        if items:
            blocks += [Paragraph(intro), Bullets(items)]
    return blocks
