"""Table 1 (c): the section reads fit-paper's files only and lists what no condition explains."""

from __future__ import annotations

import hashlib
import json

import pandas as pd
import pytest

from bench_common.results.fit_paper import FIT_JSON
from reports.document import Bullets, Heading, Paragraph, Table
from reports.sections.table1c import TITLE, table1c
from reports.sections.table1c_fit import row_fits, unexplained_cells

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


def _strict(ours: float, paper: float) -> bool:
    return abs(ours - paper) <= 0.01 and abs(ours - paper) <= 0.25 * paper


def _write(folder, paper: dict, conditions: list[dict], setups=None) -> dict:
    """fit_paper.json and the conditions CSV for conditions given as {cell: value};
    ``setups`` gives each condition's (contour, sobel_thinning) (default perim8, false)."""
    rows = []
    for index, values in enumerate(conditions):
        within = sum(abs(values[c] - paper[c]) <= 0.01 for c in CELLS)
        strict = sum(_strict(values[c], paper[c]) for c in CELLS)
        error = sum(abs(values[c] - paper[c]) for c in CELLS)
        contour, thinning = ("perim8", False) if setups is None else setups[index]
        row = {"index": index, "contour": contour, "size": 256 * (index + 1)}
        row.update(noise_sigma=0.0, sobel_thinning=thinning)
        row.update({"_".join(c): values[c] for c in CELLS})
        rows.append({**row, "reproduced": within, "reproduced_strict": strict})
        rows[-1]["abs_error_sum"] = error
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
            "within_relative": _strict(best["_".join((s, m, k))], paper[(s, m, k)]),
        }
        for s, m, k in CELLS
    ]
    fit = {
        "rule": "most within, then least error, then first",
        "tolerance": 0.01,
        "relative_tolerance": 0.25,
        "strict_rule": "within 0.01 and within 25% of the paper's value",
        "grid": {"seeds": [0], "contours": ["perim8"], "source": "test"},
        "best": {
            "conditions": {k: best[k] for k in ("contour", "size", "noise_sigma")},
            "label": f"contour=perim8 size={best['size']} noise_sigma=0 sobel_thinning=false",
            "reproduced": best["reproduced"],
            "reproduced_strict": best["reproduced_strict"],
            "cells_compared": 12,
            "abs_error_sum": best["abs_error_sum"],
            "cells": cells,
        },
        "csm": None,
    }
    table = pd.DataFrame(rows).to_csv(index=False).encode()
    (folder / "fit_paper_conditions.csv").write_bytes(table)
    fit["conditions_csv"] = {"rows": len(rows), "sha256": hashlib.sha256(table).hexdigest()}
    (folder / "fit_paper.json").write_text(json.dumps(fit))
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
    assert (
        "(10 of 12 by the stricter count, within 0.01 and within 25% of the paper's value)"
        in blocks[1].text
    )
    assert ctx.tables == ["table1c_best_conditions", "table1c_row_fits"]
    table = next(b for b in blocks if isinstance(b, Table))
    assert len(table.frame) == 12 and (table.frame["reproduced"] == "no").sum() == 2
    assert (table.frame["also within 25%"] == "no").sum() == 2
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
    assert "reproduces 1 of 12 values (1 by the strict count)" in why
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
    assert circle["closest_reproduced_strict"] == 10
    assert circle["reproducing"] == 0 and not circle["explained"]
    assert circle["others"] == {"rectangle": (0.5, 0.5), "triangle": (0.5, 0.5)}


def _row(rows, shape, method):
    (row,) = [r for r in rows if (r["shape"], r["method"]) == (shape, method)]
    return row


def test_rows_that_fit_different_conditions_are_called_different_set_ups(tmp_path):
    paper = _paper()
    paper[("circle", "sobel", "precision")] = 0.9
    # perim8 without thinning: every row but the circle's Sobel; band2 with thinning: that
    # row alone; a third condition fits nothing.
    most = {c: 0.5 for c in CELLS}
    most[("circle", "sobel", "precision")] = 0.7
    circle = {c: 0.3 for c in CELLS}
    circle[("circle", "sobel", "precision")] = 0.9
    circle[("circle", "sobel", "recall")] = 0.5
    nothing = {c: 0.1 for c in CELLS}
    setups = [("perim8", False), ("band2", True), ("inner4", False)]
    fit = _write(tmp_path, paper, [most, circle, nothing], setups)
    conditions = pd.read_csv(tmp_path / "fit_paper_conditions.csv")
    rows = row_fits(fit, conditions)
    assert len(rows) == 6 and all(r["compared"] == 2 for r in rows)
    rectangle = _row(rows, "rectangle", "sobel")
    assert rectangle["reproduced"] == 2 and rectangle["matching"] == [0]
    assert rectangle["condition"].startswith("contour=perim8 size=256")
    assert rectangle["admitted"]["contour"] == ["perim8"]
    odd = _row(rows, "circle", "sobel")
    assert odd["reproduced"] == 2 and odd["matching"] == [1] and odd["abs_error_sum"] == 0
    assert odd["admitted"] == {
        "contour": ["band2"],
        "size": [512],
        "noise_sigma": [0.0],
        "sobel_thinning": [True],
    }
    ctx = _Ctx(tmp_path)
    text = " ".join(b.text for b in table1c(ctx) if isinstance(b, Paragraph))
    assert "the paper's rows look like different set-ups" in text
    assert "circle Sobel only band2" in text and "circle Sobel only true" in text
    assert "rectangle Sobel, rectangle Canny, triangle Sobel" in text
    assert "table1c_row_fits" in ctx.tables


def test_rows_one_condition_fits_are_one_set_up(tmp_path):
    paper = _paper()
    good = {c: 0.5 for c in CELLS}
    good[("circle", "sobel", "precision")] = 1.0
    good[("triangle", "canny", "recall")] = 0.83
    _write(tmp_path, paper, [{c: 0.2 for c in CELLS}, good], [("inner4", True), ("outer", False)])
    conditions = pd.read_csv(tmp_path / "fit_paper_conditions.csv")
    text = " ".join(b.text for b in table1c(_Ctx(tmp_path)) if isinstance(b, Paragraph))
    assert "1 condition fit every row as well as the row fits on its own" in text
    assert "`contour=outer size=512" in text and "consistent with one set-up" in text
    assert "different set-ups" not in text
    assert {
        r["index"]
        for r in row_fits(json.loads((tmp_path / "fit_paper.json").read_text()), conditions)
    } == {1}


def test_csm_search_is_described_as_it_ran(tmp_path):
    paper = _paper()
    fit = _write(tmp_path, paper, [{c: 0.5 for c in CELLS}])
    cells = [
        {
            "shape": s,
            "method": "csm",
            "metric": k,
            "ours": 0.5,
            "paper": 0.52,
            "abs_error": 0.02,
            "within": False,
            "within_relative": False,
        }
        for s in SHAPES
        for k in ("precision", "recall")
    ]
    cells[0].update(ours=0.515, abs_error=0.005, within=True, within_relative=True)
    fit["csm"] = {
        "search": "seeded search",
        "bounds": {"m": [3, 30], "n": [2, 31], "threshold": [1.0, 500.0]},
        "threshold_mode": "raw",
        "seams": False,
        "size": 768,
        "budget": 10,
        "configs_per_setting": 2,
        "seed": 0,
        "best": {
            "configs": [[4, 5, 100.0]],
            "reproduced": 1,
            "reproduced_strict": 1,
            "cells_compared": 6,
            "abs_error_sum": 0.105,
            "cells": cells,
        },
    }
    (tmp_path / "fit_paper.json").write_text(json.dumps(fit))
    ctx = _Ctx(tmp_path)
    text = " ".join(b.text for b in table1c(ctx) if isinstance(b, Paragraph))
    assert "(image side 768)" in text and "seams off" in text
    assert "m from 3 to 30, n from 2 to 31 and thresholds from 1 to 500" in text
    assert "ties broken by the smallest sum of absolute errors" in text
    assert "1 of 6 values within 0.01 (1 also within 25%), sum of absolute errors 0.1050" in text
    assert "closest" not in text.split("CSM's block sizes")[1]
    assert ctx.tables[-1] == "table1c_csm"


@pytest.mark.parametrize(
    "content, problem",
    [
        ("{not json", "not JSON"),
        ('{"best": {"label": "x"}, "tolerance": 0.01}', "no relative_tolerance, rule"),
        ("[1, 2]", "no best, tolerance"),
    ],
)
def test_unreadable_or_older_fit_files_say_so(tmp_path, content, problem):
    (tmp_path / FIT_JSON).write_text(content, encoding="utf-8")
    text = " ".join(b.text for b in table1c(_Ctx(tmp_path)) if isinstance(b, Paragraph))
    assert f"{FIT_JSON} in this results directory cannot be read: {problem}" in text
    assert "csm-bench fit-paper --out DIR" in text


def _two_conditions(folder) -> dict:
    paper = _paper()
    return _write(folder, paper, [{c: 0.5 for c in CELLS}, {c: 0.6 for c in CELLS}])


def _refusal(folder) -> str:
    blocks = table1c(_Ctx(folder))
    assert blocks[0] == Heading(TITLE) and len(blocks) == 2  # one paragraph, no table
    return blocks[1].text


def _rewrite(folder, text: str, *, record: bool) -> None:
    """The conditions CSV replaced by ``text``; with ``record``, fit_paper.json records
    its row count and hash as if fit-paper had written it."""
    path = folder / "fit_paper_conditions.csv"
    path.write_text(text)
    if record:
        fit = json.loads((folder / FIT_JSON).read_text())
        rows = len(text.splitlines()) - 1
        digest = hashlib.sha256(path.read_bytes()).hexdigest()
        fit["conditions_csv"] = {"rows": rows, "sha256": digest}
        (folder / FIT_JSON).write_text(json.dumps(fit))


def _csv(folder) -> str:
    return (folder / "fit_paper_conditions.csv").read_text()


def test_the_conditions_table_is_the_one_the_fit_recorded(tmp_path):
    _two_conditions(tmp_path)
    assert any(isinstance(b, Table) for b in table1c(_Ctx(tmp_path)))
    head, first, second = _csv(tmp_path).splitlines()
    # Cut to one of its two rows: the recorded row count says so.
    _rewrite(tmp_path, f"{head}\n{first}\n", record=False)
    text = _refusal(tmp_path)
    assert text.startswith("fit_paper_conditions.csv in this results directory cannot be read")
    assert "1 rows, but fit_paper.json records 2 (conditions_csv.rows)" in text
    assert "csm-bench fit-paper --out DIR" in text
    # The same number of rows, one value edited: the hash says so.
    _rewrite(tmp_path, f"{head}\n{first}\n{second.replace('0.6', '0.7', 1)}\n", record=False)
    assert "(conditions_csv.sha256): the table was edited" in _refusal(tmp_path)


@pytest.mark.parametrize(
    ("edit", "problem"),
    [
        (lambda head, rows: "", "not a CSV table (No columns to parse from file)"),
        (lambda head, rows: head + "\n", "no rows"),
        (
            lambda head, rows: "\n".join(
                [",".join(c for c in head.split(",") if c != "circle_canny_recall")]
                + [",".join(v for i, v in enumerate(r.split(",")) if i != 16) for r in rows]
            ),
            "no column 'circle_canny_recall'",
        ),
        (
            lambda head, rows: "\n".join([head, rows[0].replace(",0.5,", ",abc,", 1), *rows[1:]]),
            "column 'rectangle_sobel_precision' should hold finite numbers. Got: 'abc' (row 1)",
        ),
        (
            lambda head, rows: "\n".join([head, rows[0], rows[1].replace(",0.6,", ",nan,", 1)]),
            "column 'rectangle_sobel_precision' should hold finite numbers. Got: nan (row 2)",
        ),
    ],
    ids=["empty", "header-only", "missing-column", "text-cell", "nan-cell"],
)
def test_a_broken_conditions_table_is_refused_by_name(tmp_path, edit, problem):
    # Recorded as if fit-paper had written it: the table's own checks still refuse it.
    _two_conditions(tmp_path)
    head, *rows = _csv(tmp_path).splitlines()
    assert head.split(",")[16] == "circle_canny_recall"
    _rewrite(tmp_path, edit(head, rows), record=True)
    assert f"fit_paper_conditions.csv in this results directory cannot be read: {problem}" in (
        _refusal(tmp_path)
    )


def test_a_missing_conditions_table_or_record_is_refused(tmp_path):
    _two_conditions(tmp_path)
    (tmp_path / "fit_paper_conditions.csv").unlink()
    assert "fit_paper_conditions.csv in this results directory cannot be read: it is missing" in (
        _refusal(tmp_path)
    )
    _two_conditions(tmp_path)
    fit = json.loads((tmp_path / FIT_JSON).read_text())
    del fit["conditions_csv"]["sha256"]
    (tmp_path / FIT_JSON).write_text(json.dumps(fit))
    assert f"{FIT_JSON} in this results directory cannot be read: no conditions_csv.sha256" in (
        _refusal(tmp_path)
    )
    fit["conditions_csv"] = {"rows": "2", "sha256": "0"}
    (tmp_path / FIT_JSON).write_text(json.dumps(fit))
    assert "conditions_csv.rows should be an integer. Got: '2'" in _refusal(tmp_path)
    fit["tolerance"] = "0.01"
    (tmp_path / FIT_JSON).write_text(json.dumps(fit))
    assert "tolerance should be a number. Got: '0.01'" in _refusal(tmp_path)
