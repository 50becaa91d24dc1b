"""Report section "Table 1 (c)": Table 1 under the conditions that best reproduce it.

Reads what ``csm-bench fit-paper --out DIR`` wrote into the results directory:
``fit_paper.json`` (the best condition, its cells against the paper's, the CSM fit) and
``fit_paper_conditions.csv`` (every condition tried), which must be the table the JSON
records (its row count and SHA-256), with every column the section reads. Runs nothing
and imports no package that computes results: the section is a function of those two
files, or one paragraph saying what is wrong with them.
"""

from __future__ import annotations

import hashlib
import io
import json
from pathlib import Path

import numpy as np
import pandas as pd

from .document import Bullets, Heading, Paragraph, fmt_number

__all__ = [
    "CONDITIONS_CSV",
    "FIT_JSON",
    "TITLE",
    "missed_cells",
    "row_fits",
    "table1c",
    "unexplained_cells",
]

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


def _relative(fit: dict) -> str:
    """The strict count's relative tolerance as text: ``25%``."""
    return f"{100 * float(fit['relative_tolerance']):g}%"


def _cells_frame(cells: list[dict], relative: str) -> tuple[pd.DataFrame, pd.DataFrame]:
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
            f"also within {relative}": ["yes" if w else "no" for w in numbers["within_relative"]],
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
                "closest_condition": _label(closest),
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
                "condition": _label(top),
                "index": int(top["index"]),
                "matching": sorted(int(i) for i in matching["index"]),
                "admitted": {key: sorted(set(matching[key].tolist())) for key in CONDITION_KEYS},
            }
        )
    return out


def _row_name(row: dict) -> str:
    return f"{row['shape']} {_NAMES.get(row['method'], row['method'])}"


def _admitted_text(values: list) -> str:
    if len(values) <= 4:
        return _values(values)
    return f"{_text(values[0])} to {_text(values[-1])} ({len(values)} values)"


def _names(rows: list[dict]) -> str:
    names = [_row_name(r) for r in rows]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _set_ups(rows: list[dict], conditions: pd.DataFrame) -> str:
    """Whether one condition fits every row as well as the row fits alone, from the
    rows' matching conditions; if not, the condition keys that tell the rows apart."""
    common = set.intersection(*(set(r["matching"]) for r in rows))
    if common:
        first = conditions.set_index("index").loc[min(common)]
        return (
            f"{len(common)} condition{'s' if len(common) != 1 else ''} fit every row as well "
            f"as the row fits on its own, the first `{_label(first.to_dict())}`: the paper's "
            "rows are consistent with one set-up."
        )
    parts = []
    for key in CONDITION_KEYS:
        if set.intersection(*(set(r["admitted"][key]) for r in rows)):
            continue
        tried = sorted(set(conditions[key].tolist()))
        groups: dict[tuple, list[dict]] = {}
        for r in rows:
            if r["admitted"][key] != tried:
                groups.setdefault(tuple(r["admitted"][key]), []).append(r)
        groups_text = "; ".join(
            f"{_names(members)} only {_admitted_text(list(values))}"
            for values, members in groups.items()
        )
        parts.append(f"{key} ({groups_text})")
    split = (
        " They part on " + " and on ".join(parts) + "."
        if parts
        else " No one condition key tells them apart: the combination does."
    )
    # The condition that fits the most rows as well as each fits on its own.
    counts: dict[int, int] = {}
    for r in rows:
        for index in r["matching"]:
            counts[index] = counts.get(index, 0) + 1
    most = ""
    if counts:
        index = min(counts, key=lambda i: (-counts[i], i))
        others = [r for r in rows if index not in r["matching"]]
        label = _label(conditions.set_index("index").loc[index].to_dict())
        most = (
            f" The condition `{label}` fits {counts[index]} of the {len(rows)} rows as well "
            f"as each fits on its own; {_names(others)} "
            f"need{'s' if len(others) == 1 else ''} another."
        )
    return (
        "No condition fits every row as well as the row fits on its own: the paper's rows "
        f"look like different set-ups.{most}{split}"
    )


def _row_blocks(ctx, fit: dict, conditions: pd.DataFrame) -> list:
    rows = row_fits(fit, conditions)
    tolerance = float(fit["tolerance"])
    numbers = pd.DataFrame(
        [
            {
                **{k: r[k] for k in ("shape", "method", "reproduced", "compared")},
                "abs_error_sum": r["abs_error_sum"],
                "condition": r["condition"],
                "matching": len(r["matching"]),
                **{f"admitted_{k}": " ".join(map(_text, r["admitted"][k])) for k in CONDITION_KEYS},
            }
            for r in rows
        ]
    )
    display = pd.DataFrame(
        {
            "row": [_row_name(r) for r in rows],
            "reproduced": [f"{r['reproduced']}/{r['compared']}" for r in rows],
            "|Δ| sum": [f"{r['abs_error_sum']:.4f}" for r in rows],
            "best condition for the row": [f"`{r['condition']}`" for r in rows],
            "conditions as good": [str(len(r["matching"])) for r in rows],
            **{
                f"their {key}": [_admitted_text(r["admitted"][key]) for r in rows]
                for key in CONDITION_KEYS
            },
        }
    )
    return [
        Paragraph(
            "Each of the paper's rows on its own: the condition that fits that row's "
            f"precision and recall best (most within {tolerance:g}, then the smallest sum of "
            "absolute errors), how many conditions reproduce as many of its values, and the "
            "values of each condition key among them. " + _set_ups(rows, conditions)
        ),
        ctx.add_table(
            "table1c_row_fits",
            numbers,
            display,
            "Each paper row's best condition on its own, and the conditions as good for it",
        ),
    ]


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
        f"{cells_compared} values ({cell['closest_reproduced_strict']} by the strict count)"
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


#: What the section reads of ``fit_paper.json``: top-level keys, and keys of ``best``,
#: of each of its cells and of ``conditions_csv`` (the record of the conditions table).
_FIT_KEYS = ("best", "tolerance", "relative_tolerance", "rule", "strict_rule", "conditions_csv")
_BEST_KEYS = ("label", "reproduced", "reproduced_strict", "cells_compared", "cells")
_CELL_KEYS = ("shape", "method", "metric", "ours", "paper", "within", "within_relative")
_CSV_KEYS = ("rows", "sha256")
#: Columns of ``fit_paper_conditions.csv`` besides one per cell of the fit (numbers).
_NUMBER_COLUMNS = (
    "index",
    "size",
    "noise_sigma",
    "reproduced",
    "reproduced_strict",
    "abs_error_sum",
)
_CONDITION_COLUMNS = ("index", *CONDITION_KEYS, *_NUMBER_COLUMNS[1:])


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _read_fit(path: Path) -> tuple[dict | None, str]:
    """``fit_paper.json``, or None and what is wrong with it (a file of an older
    csm-bench, or not one of ``fit-paper``'s)."""
    try:
        fit = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        return None, f"not JSON ({exc})"
    missing = [k for k in _FIT_KEYS if not isinstance(fit, dict) or k not in fit]
    if not missing:
        missing = [f"best.{k}" for k in _BEST_KEYS if k not in (fit["best"] or {})]
    if not missing:
        record = fit["conditions_csv"] if isinstance(fit["conditions_csv"], dict) else {}
        missing = [f"conditions_csv.{k}" for k in _CSV_KEYS if k not in record]
    if missing:
        return None, f"no {', '.join(missing)} (written by an older csm-bench?)"
    for key in ("tolerance", "relative_tolerance"):
        if not _is_number(fit[key]):
            return None, f"{key} should be a number. Got: {fit[key]!r}"
    cells = fit["best"]["cells"]
    if not isinstance(cells, list) or not cells:
        return None, f"best.cells should be a non-empty list. Got: {cells!r}"
    for i, cell in enumerate(cells):
        if (
            not isinstance(cell, dict)
            or any(k not in cell for k in _CELL_KEYS)
            or not all(isinstance(cell[k], str) for k in ("shape", "method", "metric"))
        ):
            return (
                None,
                f"best.cells[{i}] should have the keys {', '.join(_CELL_KEYS)}. Got: {cell!r}",
            )
    record = fit["conditions_csv"]
    if isinstance(record["rows"], bool) or not isinstance(record["rows"], int):
        return None, f"conditions_csv.rows should be an integer. Got: {record['rows']!r}"
    return fit, ""


def _read_conditions(path: Path, fit: dict) -> tuple[pd.DataFrame | None, str]:
    """``fit_paper_conditions.csv``, or None and what is wrong with it: missing, not a CSV
    table, without a column the section reads, a cell not a finite number, or not the
    table ``fit_paper.json`` records (``conditions_csv``: its row count and SHA-256)."""
    record = fit["conditions_csv"]
    try:
        data = path.read_bytes()
    except OSError as exc:
        return None, "it is missing" if isinstance(exc, FileNotFoundError) else str(exc)
    try:
        conditions = pd.read_csv(io.BytesIO(data))
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        return None, f"not a CSV table ({exc})"
    cells = fit["best"]["cells"]
    values = list(dict.fromkeys("_".join((c["shape"], c["method"], c["metric"])) for c in cells))
    missing = [c for c in (*_CONDITION_COLUMNS, *values) if c not in conditions.columns]
    if missing:
        return None, f"no column {', '.join(map(repr, missing))}"
    if conditions.empty:
        return None, "no rows"
    if len(conditions) != record["rows"]:
        return None, (
            f"{len(conditions)} rows, but {FIT_JSON} records {record['rows']} "
            "(conditions_csv.rows): the table is truncated, edited or from another fit"
        )
    for column in (*values, *_NUMBER_COLUMNS):
        numbers = pd.to_numeric(conditions[column], errors="coerce")
        bad = ~np.isfinite(numbers.to_numpy(dtype=float))
        if bad.any():
            row = int(np.flatnonzero(bad)[0])
            return None, (
                f"column {column!r} should hold finite numbers. Got: "
                f"{conditions[column].tolist()[row]!r} (row {row + 1})"
            )
    digest = hashlib.sha256(data).hexdigest()
    if digest != record["sha256"]:
        return None, (
            f"its SHA-256 is {digest}, but {FIT_JSON} records {record['sha256']!r} "
            "(conditions_csv.sha256): the table was edited or comes from another fit"
        )
    return conditions, ""


def _refused(name: str, problem: str) -> list:
    return [
        Paragraph(
            f"{name} in this results directory cannot be read: {problem}. Produce "
            f"{FIT_JSON} and {CONDITIONS_CSV} again with `csm-bench fit-paper --out DIR`, DIR "
            "being this results directory, and rebuild the report."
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
    fit, problem = _read_fit(path)
    if fit is None:
        return blocks + _refused(FIT_JSON, problem)
    conditions, problem = _read_conditions(folder / CONDITIONS_CSV, fit)
    if conditions is None:
        return blocks + _refused(CONDITIONS_CSV, problem)
    best, tolerance = fit["best"], float(fit["tolerance"])
    grid = fit.get("grid", {})
    blocks.append(
        Paragraph(
            "The paper does not say how its ground truth was drawn, how large its images "
            "were, or whether they were noisy. `csm-bench fit-paper` scored Sobel and Canny "
            "at MATLAB's default thresholds (Sobel with and without thinning, a key of the "
            "grid), pixel-exact, on the three shapes (the mean over scene "
            f"seeds {_values(grid.get('seeds', []))}) under every condition of the grid "
            f"{grid.get('source', '')}: ground-truth definitions "
            f"{_values(grid.get('contours', []))}; image sides {_values(grid.get('sizes', []))}; "
            f"Gaussian noise sigma {_values(grid.get('noise_sigmas', []))}; Sobel thinning "
            f"{_values(grid.get('sobel_thinning', []))}."
            f" Ranking: {fit['rule']}. The best condition is `{best['label']}`; it reproduces "
            f"{best['reproduced']} of the paper's {best['cells_compared']} Sobel and Canny "
            f"precision and recall values within {tolerance:g} "
            f"({best['reproduced_strict']} of {best['cells_compared']} by the stricter count, "
            f"{fit['strict_rule']})."
        )
    )
    numbers, display = _cells_frame(best["cells"], _relative(fit))
    blocks.append(
        ctx.add_table(
            "table1c_best_conditions",
            numbers,
            display,
            f"Sobel and Canny under `{best['label']}`: ours against the paper's",
        )
    )
    blocks += _small_values(best["cells"], tolerance)
    blocks += _missed_blocks(ctx, fit, conditions)
    blocks += _csm_blocks(ctx, fit, tolerance)
    return blocks


def _csm_blocks(ctx, fit: dict, tolerance: float) -> list:
    csm = fit.get("csm")
    if not csm:
        return [Paragraph("The fit has no CSM search (the target had no CSM rows).")]
    best, bounds = csm["best"], csm["bounds"]
    numbers, display = _cells_frame(best["cells"], _relative(fit))
    return [
        Paragraph(
            f"Under the same condition (image side {csm['size']}), CSM's block sizes and "
            f"thresholds were searched with seams {'on' if csm['seams'] else 'off'}, "
            f"{csm['threshold_mode']} thresholds, m from {bounds['m'][0]} to {bounds['m'][1]}, "
            f"n from {bounds['n'][0]} to {bounds['n'][1]} and thresholds from "
            f"{bounds['threshold'][0]:g} to {bounds['threshold'][1]:g}: {csm['budget']} "
            f"settings of {csm['configs_per_setting']} configurations each, seed "
            f"{csm['seed']}, by a {csm['search']}. The setting kept is the one with the most "
            f"of the paper's {best['cells_compared']} CSM values within {tolerance:g}, ties "
            "broken by the smallest sum of absolute errors (not the setting of least error): "
            f"configurations (m, n, threshold) {best['configs']}, {best['reproduced']} of "
            f"{best['cells_compared']} values within {tolerance:g} "
            f"({best['reproduced_strict']} also within {_relative(fit)}), sum of absolute "
            f"errors {best['abs_error_sum']:.4f}."
        ),
        ctx.add_table(
            "table1c_csm",
            numbers,
            display,
            "CSM at the setting with the most values within "
            f"{tolerance:g} (sum of absolute errors {best['abs_error_sum']:.4f}): ours against "
            "the paper's",
        ),
    ]


def _missed_blocks(ctx, fit: dict, conditions: pd.DataFrame) -> list:
    cells = missed_cells(fit, conditions)
    tolerance, compared = float(fit["tolerance"]), fit["best"]["cells_compared"]
    blocks = []
    for explained, intro in (
        (False, f"Values that no tried condition reproduces within {tolerance:g}:"),
        (True, "Values that other conditions reproduce, at the cost of the rest:"),
    ):
        items = tuple(_why(c, compared) for c in cells if c["explained"] == explained)
        if items:
            blocks += [Paragraph(intro), Bullets(items)]
    return blocks + _row_blocks(ctx, fit, conditions)
