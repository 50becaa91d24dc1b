"""Report section "Table 1 (c)": Table 1 under the conditions that best reproduce it.

Reads what ``csm-bench fit-paper --out DIR`` wrote into the results directory:
``fit_paper.json`` (the best condition, its cells against the paper's, the CSM fit) and
``fit_paper_conditions.csv`` (every condition tried), which must be the table the JSON
records (its row count and SHA-256), with every column the section reads. Runs nothing
and imports no package that computes results: the section is a function of those two
files (read through :mod:`bench_common.results.fit_paper`), or one paragraph saying what is
wrong with them.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from bench_common.results.fit_paper import (
    CONDITION_KEYS,
    CONDITIONS_CSV,
    FIT_JSON,
    read_conditions,
    read_fit,
)

from ..document import Bullets, Heading, Paragraph, fmt_number
from .table1c_fit import condition_label, missed_cells, row_fits, value_text

__all__ = ["TITLE", "table1c"]

TITLE = "Table 1 (c): under the conditions that best reproduce the paper"
_NAMES = {"sobel": "Sobel", "canny": "Canny", "csm": "CSM"}


def _values(values) -> str:
    return ", ".join(value_text(v) for v in values)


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


def _row_name(row: dict) -> str:
    return f"{row['shape']} {_NAMES.get(row['method'], row['method'])}"


def _admitted_text(values: list) -> str:
    if len(values) <= 4:
        return _values(values)
    return f"{value_text(values[0])} to {value_text(values[-1])} ({len(values)} values)"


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
            f"as the row fits on its own, the first `{condition_label(first.to_dict())}`: the paper's "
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
        label = condition_label(conditions.set_index("index").loc[index].to_dict())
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
                **{
                    f"admitted_{k}": " ".join(map(value_text, r["admitted"][k]))
                    for k in CONDITION_KEYS
                },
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
    caption)``, as :class:`reports.sections.context.Context` has.
    """
    folder = Path(ctx.results_dir)
    blocks = [Heading(TITLE)]
    path = folder / FIT_JSON
    if not path.is_file():
        return blocks + _missing_blocks()
    fit, problem = read_fit(path)
    if fit is None:
        return blocks + _refused(FIT_JSON, problem)
    conditions, problem = read_conditions(folder / CONDITIONS_CSV, fit)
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
