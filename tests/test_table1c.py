"""Table 1 (c): the section reads fit-paper's files only and lists what no condition explains."""

from __future__ import annotations

import json

import pandas as pd

from reports.document import Bullets, Heading, Paragraph, Table
from reports.table1c import TITLE, table1c, unexplained_cells

SHAPES = ("rectangle", "triangle", "circle")
CELLS = [(s, m, k) for s in SHAPES for m in ("sobel", "canny") for k in ("precision", "recall")]


class _Ctx:
    """What the section needs of the report builder's context."""

    def __init__(self, folder):
        self.results_dir = folder
        self.tables = []

    def add_table(self, name, numbers, display, caption):
        self.tables.append(name)
        return Table(display, caption, csv=f"tables/{name}.csv")


def _write(folder, paper: dict, conditions: list[dict]) -> dict:
    """fit_paper.json and the conditions CSV for conditions given as {cell: value}."""
    rows = []
    for index, values in enumerate(conditions):
        within = sum(abs(values[c] - paper[c]) <= 0.01 for c in CELLS)
        error = sum(abs(values[c] - paper[c]) for c in CELLS)
        row = {"index": index, "contour": "perim8", "size": 256 * (index + 1)}
        row.update(noise_sigma=0.0, sobel_thinning=False)
        row.update({"_".join(c): values[c] for c in CELLS})
        rows.append({**row, "reproduced": within, "abs_error_sum": error})
    best = min(rows, key=lambda r: (-r["reproduced"], r["abs_error_sum"], r["index"]))
    cells = [
        {
            "shape": s,
            "method": m,
            "metric": k,
            "ours": best["_".join((s, m, k))],
            "paper": paper[(s, m, k)],
            "abs_error": abs(best["_".join((s, m, k))] - paper[(s, m, k)]),
            "within": abs(best["_".join((s, m, k))] - paper[(s, m, k)]) <= 0.01,
        }
        for s, m, k in CELLS
    ]
    fit = {
        "rule": "most within, then least error, then first",
        "tolerance": 0.01,
        "grid": {"seeds": [0], "contours": ["perim8"], "source": "test"},
        "best": {
            "conditions": {k: best[k] for k in ("contour", "size", "noise_sigma")},
            "label": f"contour=perim8 size={best['size']} noise_sigma=0 sobel_thinning=false",
            "reproduced": best["reproduced"],
            "cells_compared": 12,
            "abs_error_sum": best["abs_error_sum"],
            "cells": cells,
        },
        "csm": None,
    }
    (folder / "fit_paper.json").write_text(json.dumps(fit))
    pd.DataFrame(rows).to_csv(folder / "fit_paper_conditions.csv", index=False)
    return fit


def _paper():
    paper = {c: 0.5 for c in CELLS}
    paper[("circle", "sobel", "precision")] = 1.0
    paper[("triangle", "canny", "recall")] = 0.83
    return paper


def test_absent_files_say_how_to_produce_them(tmp_path):
    blocks = table1c(_Ctx(tmp_path))
    assert blocks[0] == Heading(TITLE)
    assert "`csm-bench fit-paper --out DIR`" in blocks[1].text


def test_best_cells_and_what_no_condition_explains(tmp_path):
    paper = _paper()
    good = {c: 0.5 for c in CELLS}  # all but the two odd cells
    odd = dict(good)  # reaches the circle's Sobel precision, loses the rest
    odd.update({c: 0.9 for c in CELLS})
    odd[("circle", "sobel", "precision")] = 0.995
    odd[("triangle", "canny", "recall")] = 0.6
    fit = _write(tmp_path, paper, [good, odd])
    ctx = _Ctx(tmp_path)
    blocks = table1c(ctx)
    assert (
        f"`{fit['best']['label']}`" in blocks[1].text and "10 of the paper's 12" in blocks[1].text
    )
    assert ctx.tables == ["table1c_best_conditions"]
    table = next(b for b in blocks if isinstance(b, Table))
    assert len(table.frame) == 12 and (table.frame["reproduced"] == "no").sum() == 2
    assert any("no CSM search" in b.text for b in blocks if isinstance(b, Paragraph))
    never, elsewhere = [b for b in blocks if isinstance(b, Bullets)]
    (why,) = never.items
    assert why.startswith("triangle Canny recall: the paper's 0.8300 lies above every tried")
    assert "at most 0.6000" in why and "No condition of the grid produces it" in why
    # The circle's Sobel precision is reached by the odd condition, which loses the rest.
    (why,) = elsewhere.items
    assert why.startswith(
        "circle Sobel precision (1.0000) is reproduced under 1 condition, the best"
    )
    assert "reproduces 1 of 12 values" in why
    assert "0.9000 on the rectangle (paper 0.5000) and 0.9000 on the triangle" in why


def test_values_below_the_tolerance_get_a_caveat(tmp_path):
    paper = _paper()
    paper[("rectangle", "canny", "precision")] = 0.0034
    values = {c: 0.5 for c in CELLS}
    values[("rectangle", "canny", "precision")] = 0.0068
    _write(tmp_path, paper, [values])
    text = " ".join(b.text for b in table1c(_Ctx(tmp_path)) if isinstance(b, Paragraph))
    assert "1 of the paper's values are smaller than the tolerance 0.01" in text
    assert "rectangle Canny precision 0.0068 against 0.0034" in text


def test_unexplained_cells_numbers(tmp_path):
    paper = _paper()
    a = {c: 0.5 for c in CELLS}
    b = dict(a)
    b[("circle", "sobel", "precision")] = 0.97
    b[("triangle", "canny", "recall")] = 0.6
    fit = _write(tmp_path, paper, [a, b])
    cells = unexplained_cells(fit, pd.read_csv(tmp_path / "fit_paper_conditions.csv"))
    by_name = {(c["shape"], c["method"], c["metric"]): c for c in cells}
    assert set(by_name) == {("circle", "sobel", "precision"), ("triangle", "canny", "recall")}
    circle = by_name[("circle", "sobel", "precision")]
    assert circle["closest"] == 0.97 and abs(circle["closest_error"] - 0.03) < 1e-12
    assert circle["closest_condition"].startswith("contour=perim8 size=512")
    assert circle["closest_reproduced"] == 10 and (circle["low"], circle["high"]) == (0.5, 0.97)
    assert circle["reproducing"] == 0 and not circle["explained"]
    assert circle["others"] == {"rectangle": (0.5, 0.5), "triangle": (0.5, 0.5)}
