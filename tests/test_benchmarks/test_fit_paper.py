"""fit-paper: every condition scored, the best found by the stated rule, K counted right."""

from __future__ import annotations

import dataclasses
import hashlib
import json

import numpy as np
import pandas as pd
import pytest
from cli_helpers import files, one_line_error, run_cli

import synthetic
from bench_common.results.fit_paper import CONDITION_KEYS
from benchmarks.running.executor import LocalExecutor
from benchmarks.studies import fit_paper as fp
from benchmarks.studies.fit_paper import csm_search, scenes, scoring

TINY = """
contours = ["inner4", "perim8"]
sizes = [40]
noise_sigmas = [0, 6]
sobel_thinning = [true, false]
seeds = [0, 1]
tolerance = 0.01
[csm]
budget = 4
configs = 1
seed = 3
"""


def _grid(tmp_path, text=TINY):
    path = tmp_path / "grid.toml"
    path.write_text(text)
    return str(path)


def _target(value: float, methods=fp.METHODS) -> dict:
    return {s: {m: {k: value for k in fp.METRICS} for m in methods} for s in fp.SHAPES}


def _values(row: dict, methods=fp.METHODS) -> dict:
    """The target that a row of the table reproduces exactly."""
    return {
        s: {m: {k: row[f"{s}_{m}_{k}"] for k in fp.METRICS} for m in methods} for s in fp.SHAPES
    }


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    grid = fp.load_grid(_grid(tmp_path_factory.mktemp("grid")))
    return grid, fp.fit_paper(grid, _target(0.5))


def test_every_condition_in_grid_order(tiny):
    grid, fit = tiny
    rows = fit["rows"]
    assert len(rows) == 2 * 1 * 2 * 2 == len(grid.conditions())
    assert [{k: r[k] for k in CONDITION_KEYS} for r in rows] == grid.conditions()
    assert fit["csm"] is None  # no CSM rows in the target: no CSM fit


def test_best_is_first_by_the_rule(tiny):
    _, fit = tiny
    rows = fit["rows"]
    ranked = sorted(rows, key=lambda r: (-r["reproduced"], r["abs_error_sum"], r["index"]))
    best = fit["best"]
    assert best["conditions"] == {k: ranked[0][k] for k in CONDITION_KEYS}
    assert best["reproduced"] == ranked[0]["reproduced"]
    assert best["cells_compared"] == 12 == len(best["cells"])


def test_a_condition_given_as_the_target_is_found_with_12_of_12(tiny):
    grid, fit = tiny
    chosen = fit["rows"][5]
    others = [r for r in fit["rows"] if r is not chosen]
    assert all(_values(r) != _values(chosen) for r in others)  # the answer is unique
    found = fp.fit_paper(grid, _values(chosen))
    assert found["best"]["conditions"] == {k: chosen[k] for k in CONDITION_KEYS}
    assert found["best"]["reproduced"] == 12 and found["best"]["abs_error_sum"] == 0
    assert all(c["within"] and c["ours"] == c["paper"] for c in found["best"]["cells"])


def test_reproduced_counts_values_within_the_tolerance(tiny):
    grid, fit = tiny
    chosen = fit["rows"][2]
    target = _values(chosen)
    target["rectangle"]["sobel"]["precision"] += 0.02  # out
    target["circle"]["canny"]["recall"] -= 0.011  # out
    target["triangle"]["canny"]["precision"] += 0.009  # in
    again = fp.fit_paper(grid, target)
    row = again["rows"][2]
    assert row["reproduced"] == 10
    assert row["abs_error_sum"] == pytest.approx(0.02 + 0.011 + 0.009)
    # The strict count: of those 10, the ones also within 25% of the paper's value.
    assert row["reproduced_strict"] == 10
    assert (
        sum(c["within_relative"] for c in again["best"]["cells"])
        == (again["best"]["reproduced_strict"])
    )
    # Within 1% instead: 0.009 off a value near 0.5 is out, the exact nine are in.
    assert 0.009 > 0.01 * target["triangle"]["canny"]["precision"]
    strict = fp.fit_paper(dataclasses.replace(grid, relative_tolerance=0.01), target)
    assert strict["rows"][2]["reproduced"] == 10 and strict["rows"][2]["reproduced_strict"] == 9
    assert strict["strict_rule"] == "within 0.01 and within 1% of the paper's value"


def test_strict_count_for_paper_values_below_the_tolerance(tiny):
    grid, _ = tiny
    ours, paper = _target(0.5), _target(0.5)
    # The paper's 0.0034 against ours 0.0059: within 0.01, but 74% off.
    ours["rectangle"]["canny"]["precision"] = 0.0059
    paper["rectangle"]["canny"]["precision"] = 0.0034
    # 0.1 off 0.5 fails both; 0.009 off 0.5 passes both.
    ours["circle"]["sobel"]["recall"] = 0.6
    ours["triangle"]["sobel"]["recall"] = 0.509
    cells = scoring.compare_cells(ours, paper, fp.METHODS, grid)
    assert scoring.summarize(cells)["reproduced"] == 11
    assert scoring.summarize(cells)["reproduced_strict"] == 10
    (odd,) = [c for c in cells if c["within"] and not c["within_relative"]]
    assert (odd["shape"], odd["method"], odd["metric"]) == ("rectangle", "canny", "precision")


def test_the_same_for_any_worker_count(tiny):
    grid, fit = tiny
    target = _target(0.5)
    for shape in fp.SHAPES:
        target[shape]["csm"] = {"precision": 0.3, "recall": 0.2}
    alone = fp.fit_paper(grid, target)
    with LocalExecutor(workers=2) as executor:
        again = fp.fit_paper(grid, target, executor=executor)
    assert again["rows"] == alone["rows"] == fit["rows"]
    assert again["csm"] == alone["csm"]


def test_csm_fit_finds_a_setting_given_as_the_target(tiny):
    grid, fit = tiny
    condition = fit["best"]["conditions"]
    # The search's first setting is the seeded generator's first draw.
    first = csm_search._random_setting(np.random.default_rng(grid.csm_seed), grid.csm_configs)
    where = (condition["size"], condition["noise_sigma"], condition["contour"], grid.seeds)
    values = csm_search._score_csm((first, *where))
    target = _target(0.5)
    for shape in fp.SHAPES:
        target[shape]["csm"] = values[shape]["csm"]
    csm = fp.fit_paper(grid, target)["csm"]
    assert csm["budget"] == 4 and csm["best"]["configs"] == [list(c) for c in first]
    assert csm["best"]["reproduced"] == 6 == csm["best"]["cells_compared"]
    assert csm["best"]["abs_error_sum"] == 0


def test_csm_search_spends_its_budget_and_refines_the_best():
    grid = fp.load_grid("small")
    seen = []

    def score(settings):  # closeness to a known setting: the search should home in
        seen.append(len(settings))
        return [
            [
                {
                    "within": False,
                    "within_relative": False,
                    "abs_error": abs(c[0][0] - 20) + abs(c[0][2] - 100) / 100,
                }
            ]
            for c in settings
        ]

    tried = csm_search._csm_search(
        dataclasses.replace(grid, csm_budget=60, csm_configs=1), score, False
    )
    assert len(tried) == 60 and seen == [30, 20, 10]
    errors = [t[2][0]["abs_error"] for t in tried]
    assert min(errors[30:]) < min(errors[:30])  # the perturbations improved on random


@pytest.mark.parametrize("shape", fp.SHAPES)
def test_one_render_gives_every_definition(shape):
    contours = list(synthetic.CONTOURS)
    image, truths = scenes.render_scene(shape, 48, 0.0, 7, contours)
    for contour in contours:
        scene = synthetic.make_scene(shape, size=(48, 48), seed=7, contour=contour)
        np.testing.assert_array_equal(truths[contour], scene.contour)
        np.testing.assert_array_equal(image, scene.image)
    noisy, _ = scenes.render_scene(shape, 48, 5.0, 7, contours)
    again, _ = scenes.render_scene(shape, 48, 5.0, 7, contours)
    assert (noisy != image).any() and (noisy == again).all()


def test_shipped_grids():
    assert fp.grid_names() == ["paper", "small"]
    paper = fp.load_grid("paper")
    assert set(paper.contours) == {"inner4", "perim8", "outer", "band2"}
    assert min(paper.sizes) == 256 and max(paper.sizes) >= 1024
    assert min(paper.noise_sigmas) == 0 and max(paper.noise_sigmas) >= 10
    assert set(paper.sobel_thinning) == {True, False}
    fp.load_grid("small")


def test_label():
    condition = {"contour": "perim8", "size": 1024, "noise_sigma": 10.0, "sobel_thinning": False}
    assert fp.condition_label(condition) == (
        "contour=perim8 size=1024 noise_sigma=10 sobel_thinning=false"
    )


class TestCli:
    def test_writes_both_files_and_ends_with_the_best_line(self, tmp_path, capsys):
        out = tmp_path / "fit"
        code, stdout, _ = run_cli(
            ["fit-paper", "--grid", _grid(tmp_path), "--out", out, "--no-progress"], capsys
        )
        assert code == 0
        assert files(out) == ["fit_paper.json", "fit_paper_conditions.csv"]
        table = pd.read_csv(out / "fit_paper_conditions.csv")
        assert len(table) == 8 and {"reproduced", "abs_error_sum", "contour"} <= set(table)
        fit = json.loads((out / "fit_paper.json").read_text())
        best = fit["best"]
        *_, summary, last = stdout.strip().splitlines()
        assert last == f"best: {best['label']} reproduced={best['reproduced']}/12 within 0.01"
        assert summary == (
            f"best condition: reproduced={best['reproduced']}/12 within 0.01 "
            f"({best['reproduced_strict']}/12 also within 25% of the paper's value)"
        )
        assert best["reproduced"] == table["reproduced"].max()
        assert (table["reproduced_strict"] <= table["reproduced"]).all()
        assert fit["relative_tolerance"] == 0.25
        # The conditions table is recorded, by which the report knows it is this one, whole.
        data = (out / "fit_paper_conditions.csv").read_bytes()
        assert fit["conditions_csv"] == {
            "file": "fit_paper_conditions.csv",
            "rows": 8,
            "sha256": hashlib.sha256(data).hexdigest(),
        }
        provenance = fit["provenance"]
        assert len(provenance["git"]["commit"]) == 40 and provenance["date"].startswith("20")
        assert provenance["packages"]["numpy"] == np.__version__
        assert stdout.splitlines()[0] == f"grid: {tmp_path / 'grid.toml'}"
        # The CSM search's own conditions are recorded: seams off, the GA's block sizes.
        assert fit["csm"]["seams"] is False and fit["csm"]["bounds"]["m"] == [2, 32]
        assert fit["csm"]["size"] == best["conditions"]["size"]
        # The paper's CSM rows are in the target: the CSM fit ran on the grid's budget.
        assert fit["csm"]["budget"] == 4 and fit["csm"]["best"]["cells_compared"] == 6

    @pytest.mark.parametrize(
        "line, needles",
        [
            ("sizez = [64]", ["unknown key 'sizez'", "[64]", "Allowed keys"]),
            ('contours = ["perim9"]', ["'contours'", "Unknown contour 'perim9'", "'perim8'"]),
            ("sizes = [64, 64]", ["'sizes' has repeated values"]),
            ("sizes = [5000]", ["'sizes' should hold integers in [8, 4096]. Got: 5000"]),
            ("noise_sigmas = [-1]", ["'noise_sigmas' should hold numbers in [0, 255]", "-1"]),
            ("noise_sigmas = [256]", ["'noise_sigmas' should hold numbers in [0, 255]", "256"]),
            ("noise_sigmas = [1e300]", ["'noise_sigmas'", "[0, 255]", "Got: 1e+300"]),
            ("noise_sigmas = [nan]", ["'noise_sigmas'", "[0, 255]", "Got: nan"]),
            ("sobel_thinning = [1]", ["'sobel_thinning' should hold true or false. Got: 1"]),
            ("tolerance = 0", ["'tolerance' should be a number in (0, 1). Got: 0"]),
            ("tolerance = 1", ["'tolerance' should be a number in (0, 1). Got: 1"]),
            ("tolerance = 1e9", ["'tolerance' should be a number in (0, 1). Got: 1000000000.0"]),
            ('tolerance = "0.01"', ["'tolerance' should be a number in (0, 1). Got: '0.01'"]),
            (
                "relative_tolerance = -1",
                ["'relative_tolerance' should be a number in (0, 1]. Got: -1"],
            ),
            (
                "relative_tolerance = 1.5",
                ["'relative_tolerance' should be a number in (0, 1]. Got: 1.5"],
            ),
        ],
    )
    def test_bad_grid(self, tmp_path, capsys, line, needles):
        key = line.split(" = ")[0]
        kept = [x for x in TINY.strip().splitlines() if not x.startswith(key + " =")]
        text = "\n".join([line, *kept]) + "\n"
        out = tmp_path / "fit"
        code, _, err = run_cli(["fit-paper", "--grid", _grid(tmp_path, text), "--out", out], capsys)
        one_line_error(code, err, "Invalid grid", *needles)
        assert not out.exists()

    def test_bad_csm_key(self, tmp_path, capsys):
        out = tmp_path / "fit"
        text = TINY.replace("seed = 3", "seed = 3\nbudjet = 5")
        code, _, err = run_cli(["fit-paper", "--grid", _grid(tmp_path, text), "--out", out], capsys)
        one_line_error(code, err, "unknown key 'budjet' in [csm] (value 5)")
        assert not out.exists()

    def test_bad_workers(self, tmp_path, capsys):
        out = tmp_path / "fit"
        code, _, err = run_cli(
            ["fit-paper", "--grid", _grid(tmp_path), "--out", out, "--workers", "0"], capsys
        )
        one_line_error(code, err, "Invalid workers", "Got: 0")
        assert not out.exists()

    def test_unknown_grid_name(self, tmp_path, capsys):
        code, _, err = run_cli(["fit-paper", "--grid", "smal", "--out", tmp_path / "o"], capsys)
        one_line_error(code, err, "Unknown grid 'smal'. Did you mean 'small'?")
        assert not (tmp_path / "o").exists()

    def test_a_shipped_name_is_the_shipped_grid_whatever_the_working_directory_holds(
        self, tmp_path, monkeypatch
    ):
        monkeypatch.chdir(tmp_path)
        (tmp_path / "small").write_text("not a grid")
        assert fp.load_grid("small").source == "'small' (shipped)"
        # A path, or a name no grid is shipped under, is the file.
        (tmp_path / "small.toml").write_text(TINY)
        assert fp.load_grid("small.toml").source == "small.toml"
        with pytest.raises(ValueError, match=r"^Invalid grid small: not valid TOML"):
            fp.load_grid("./small")
        (tmp_path / "mine").write_text(TINY)
        assert fp.load_grid("mine").sizes == (40,)

    def test_a_directory_as_grid_says_so(self, tmp_path, capsys):
        (tmp_path / "grids.toml").mkdir()
        for grid in (tmp_path, tmp_path / "grids.toml"):
            code, _, err = run_cli(["fit-paper", "--grid", grid, "--out", tmp_path / "o"], capsys)
            one_line_error(code, err, "Invalid grid: a directory, not a TOML file", str(grid))
        assert not (tmp_path / "o").exists()

    @pytest.mark.parametrize("out", ["", " "])
    def test_an_empty_out_is_refused(self, tmp_path, capsys, monkeypatch, out):
        monkeypatch.chdir(tmp_path)
        code, _, err = run_cli(["fit-paper", "--grid", _grid(tmp_path), "--out", out], capsys)
        one_line_error(code, err, "Invalid --out. Should be a directory path.", f"Got: {out!r}")
        assert files(tmp_path) == ["grid.toml"]
