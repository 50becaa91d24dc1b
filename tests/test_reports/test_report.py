"""Tests of the report builder (reports/) and `csm-bench report`, on crafted results."""

from __future__ import annotations

import hashlib
import html
import json
from html.parser import HTMLParser

import cv2
import numpy as np
import pandas as pd
import pytest

from bench_common.results import metric_record, read_results, write_results
from benchmarks.cli import main
from benchmarks.metrics import METRICS as REGISTRY
from reports import build_report
from reports.claims import CLAIMS
from reports.document import fmt_number, markdown_table
from reports.loading import REQUIRED_COLUMNS, load_results
from reports.paper import load_paper_table1, paper_as_results
from reports.tables import clean_rows, summarize

METHODS = ["csm", "sobel", "canny", "hed"]
SHAPES = ["rectangle", "triangle", "circle"]
METRICS = [
    "precision",
    "recall",
    "f1",
    "iou",
    "accuracy",
    "tol_precision",
    "tol_recall",
    "tol_f1",
    "cosine",
    "angle_deg",
    "jaccard",
    "pratt_fom",
    "mean_dist",
    "hausdorff",
]
SECTIONS = [
    "Scenes",
    "Table 1 (a): the paper's protocol",
    "Table 1 (b): a fair protocol",
    "Table 1 (c): under the conditions that best reproduce the paper",
    "Claims checklist",
    "Robustness to degradations (Figure 14)",
    "Similarity to the image and to the reference edges (Figures 10-11)",
    "Precision, recall and F1 per shape (Figure 13)",
    "Contour maps (Figure 12)",
    "Where CSM should shine: horizontal and vertical structures",
    "Navigation scenes: defaults against tuned",
    "Timing",
    "Optimizers of the CSM parameters",
    "Provenance",
    "What differs from the paper and why",
]
# Per-method base score: Sobel best, CSM between Canny and Sobel.
BASE = {"csm": 0.5, "sobel": 0.8, "canny": 0.2, "hed": 0.4}
TIME = {"csm": 0.002, "sobel": 0.001, "canny": 0.004, "hed": 0.1}


def _row(
    protocol,
    group,
    shape,
    method,
    *,
    seed,
    degradation="gaussian_noise",
    level=0.0,
    sweep="none",
    sweep_value=0.0,
    score=None,
):
    s = BASE[method] if score is None else score
    s = float(np.clip(s - 0.004 * level + 0.01 * seed, 0, 1))
    rec = {
        "protocol": protocol,
        "group": group,
        "shape": shape,
        "sweep": sweep,
        "sweep_value": sweep_value,
        "degradation": degradation,
        "level": level,
        "seed": seed,
        "method": method,
        "label": method,
    }
    rec.update({m: s for m in METRICS})
    rec.update(
        {
            "angle_deg": 90 * (1 - s),
            "mean_dist": 1 - s,
            "hausdorff": 3 * (1 - s),
            "time_s": TIME[method] * (1 + 0.1 * seed),
        }
    )
    return rec


def _table(*, groups=("shapes", "orientation", "navigation")) -> pd.DataFrame:
    rows = []
    for protocol in ("default", "tuned"):
        for shape in SHAPES if "shapes" in groups else []:
            for degradation, levels in (
                ("gaussian_noise", (0.0, 10.0, 20.0)),
                ("salt_pepper", (0.0, 0.05)),
            ):
                for level in levels:
                    for seed in (0, 1, 2):
                        for m in METHODS:
                            rows.append(
                                _row(
                                    protocol,
                                    "shapes",
                                    shape,
                                    m,
                                    seed=seed,
                                    degradation=degradation,
                                    level=level,
                                )
                            )
    if "orientation" in groups:
        for angle in (0.0, 45.0):
            for seed in (0, 1, 2):
                for m in METHODS:
                    score = BASE[m] * (0.5 if (m == "csm" and angle == 45) else 1)
                    rows.append(
                        _row(
                            "default",
                            "orientation",
                            "rectangle",
                            m,
                            seed=seed,
                            degradation="none",
                            sweep="rotation",
                            sweep_value=angle,
                            score=score,
                        )
                    )
    if "navigation" in groups:
        for shape in ("staircase", "door"):
            for seed in (0, 1, 2):
                for m in METHODS:
                    rows.append(_row("default", "navigation", shape, m, seed=seed))
    return pd.DataFrame(rows)


def _metadata(table: pd.DataFrame) -> dict:
    return {
        "format": 1,
        "profile": {
            "name": "test",
            "description": "crafted",
            "size": [32, 32],
            "seeds": [0, 1, 2],
            "tuning_seeds": [100],
            "max_dist": 1.0,
            "methods": [{"name": m, "label": m, "params": {}, "tune": True} for m in METHODS],
            "scenes": [
                {
                    "group": "shapes",
                    "shapes": SHAPES,
                    "params": {},
                    "sweep": None,
                    "tune": True,
                    "degradations": {"gaussian_noise": [0, 10, 20], "salt_pepper": [0, 0.05]},
                }
            ],
            "source": "test.toml",
        },
        "profile_sha256": "0" * 64,
        "provenance": {
            "git": {"commit": "abc", "dirty": False},
            "code_version": "c0de",
            "packages": {"numpy": np.__version__},
            "cpu": "Test CPU",
            "cpu_count": 2,
            "platform": "test",
            "date": "2026-01-01T00:00:00",
            "command": "pytest",
            "executor": "LocalExecutor",
            "workers": 1,
            "models": {m: "" for m in METHODS} | {"hed": "f" * 64},
        },
        "methods": {
            m: {"method": m, "params": {"threshold": 1}, "description": m} for m in METHODS
        },
        "tuned": {
            m: {
                "budget": 4,
                "chosen": [
                    {
                        "group": "shapes",
                        "degradation": "none",
                        "level": 0.0,
                        "setting": 1,
                        "params": {"threshold": 2.0},
                        "mean_tol_f1": 0.5,
                        "own_tol_f1": 0.4,
                        "cases": 3,
                    }
                ],
            }
            for m in METHODS
        },
        "tuning": {
            "budget": 4,
            "seeds": [100],
            "groups": ["shapes"],
            "methods": list(METHODS),
            "rule": "crafted",
        },
        "degradations": {"gaussian_noise": {"unit": "sigma (gray levels)"}},
        # Each metric column's record, as the runner writes it.
        "metrics": {
            name: metric_record(
                higher_is_better=REGISTRY[name].higher_is_better,
                unit=REGISTRY[name].unit,
                description=REGISTRY[name].description,
                bounds=REGISTRY[name].bounds,
            )
            for name in table.columns
            if name in REGISTRY
        },
        "time_s": {"higher_is_better": False, "unit": "s", "description": "time"},
        "rows": len(table),
        "elapsed_s": 1.0,
    }


def _write_map(folder, name, value):
    folder.mkdir(parents=True, exist_ok=True)
    image = np.zeros((32, 32), np.uint8)
    image[8:24, 8:24] = value
    cv2.imwrite(str(folder / f"{name}.png"), image)


@pytest.fixture(scope="module")
def results_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    table = _table()
    tuning = pd.DataFrame(
        {
            "group": "shapes",
            "degradation": "none",
            "level": 0.0,
            "seed": 100,
            "label": "csm",
            "setting": [0, 1, 2, 3],
            "params": ['{"threshold": 1.0}', '{"threshold": 2.0}', "{}", "{}"],
            "tol_f1": [0.4, 0.5, 0.3, 0.2],
        }
    )
    write_results(out, table, tuning, _metadata(table))
    folder = out / "maps" / "shapes" / "rectangle_none0_gaussian_noise0"
    for name, value in (("image", 200), ("truth", 255), ("csm", 255), ("sobel", 255)):
        _write_map(folder, name, value)
    return out


@pytest.fixture(scope="module")
def built(results_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    return build_report(results_dir, out=out), out


class _Refs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.imgs, self.tags = [], [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for key, value in attrs:
            if key in ("src", "href"):
                self.refs.append(value or "")
            if tag == "img" and key == "src":
                self.imgs.append(value or "")


def _md_table(markdown: str, caption: str) -> list[list[str]]:
    """The rows (header first, separator dropped) of the table under ``*caption*``."""
    lines = markdown.splitlines()
    start = lines.index(f"*{caption}*") + 2
    rows = []
    for line in lines[start:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split(" | ")])
    return [rows[0], *rows[2:]]


class TestPaperTable:
    def test_twelve_rows(self):
        paper = load_paper_table1()
        assert paper.shape == (12, 7)
        assert set(paper["shape"]) == set(SHAPES)
        assert set(paper["method"]) == {"CSM", "Sobel", "Canny", "YOLO"}

    def test_known_values(self):
        paper = load_paper_table1().set_index(["shape", "method"])
        assert paper.loc[("rectangle", "Sobel"), "recall"] == 1.0
        assert paper.loc[("circle", "CSM"), "f1"] == pytest.approx(0.3483)
        assert paper.loc[("triangle", "Canny"), "time_s"] == pytest.approx(0.0765)

    def test_as_results_maps_yolo_to_hed(self):
        table = paper_as_results()
        assert set(table["label"]) == set(METHODS)
        assert (table["protocol"] == "default").all() and (table["level"] == 0).all()


class TestMarkdownTable:
    def test_known_output(self):
        frame = pd.DataFrame({"a": ["x", "y|z"], "b": [1.5, float("nan")]})
        assert markdown_table(frame) == ("| a | b |\n|---|--:|\n| x | 1.5000 |\n| y\\|z | \u2014 |")

    def test_empty_frame_has_header(self):
        assert markdown_table(pd.DataFrame(columns=["a"])) == "| a |\n|---|"

    @pytest.mark.parametrize(
        ("value", "text"), [(0.5, "0.5000"), (0.00012345, "0.0001234"), (3, "3"), (None, "\u2014")]
    )
    def test_fmt_number(self, value, text):
        assert fmt_number(value) == text


class TestSummarize:
    def test_t_interval_by_hand(self):
        rows = pd.DataFrame({"g": ["a", "a"], "f1": [0.2, 0.4], "time_s": [0.2, 0.4]})
        out = summarize(rows, ["g"], ["f1", "time_s"], bounds={"f1": (0.0, 1.0)})
        out = out.set_index("metric")
        half = 12.706204736 * np.std([0.2, 0.4], ddof=1) / np.sqrt(2)
        assert out.loc["time_s", "mean"] == pytest.approx(0.3)
        assert out.loc["time_s", "lo"] == pytest.approx(0.3 - half)
        assert out.loc["f1", "lo"] == 0.0 and out.loc["f1", "hi"] == 1.0  # clipped to its bounds
        assert out.loc["f1", "n"] == 2

    def test_single_seed_has_no_interval(self):
        out = summarize(pd.DataFrame({"g": ["a"], "f1": [0.5]}), ["g"], ["f1"], bounds={})
        assert np.isnan(out["lo"].iloc[0]) and out["mean"].iloc[0] == 0.5

    def test_clean_rows_counts_each_seed_once(self):
        rows = clean_rows(_table(), protocol="tuned", groups=["shapes"])
        # level 0 appears under two degradations; one row per shape, seed and method
        assert len(rows) == 3 * 3 * 4
        assert (rows["degradation"] == "none").all()


class TestBuildReport:
    def test_degradation_units_come_from_the_metadata(self, results_dir, tmp_path, monkeypatch):
        import reports.figures

        units = {}
        draw = reports.figures.robustness_figure

        def spy(summary, *, degradation, unit, colors):
            units[degradation] = unit
            return draw(summary, degradation=degradation, unit=unit, colors=colors)

        monkeypatch.setattr(reports.figures, "robustness_figure", spy)
        build_report(results_dir, out=tmp_path / "report")
        # salt_pepper has no recorded unit: its axis says "level", nothing is guessed.
        assert units == {"gaussian_noise": "sigma (gray levels)", "salt_pepper": ""}

    def test_outputs(self, built):
        paths, out = built
        assert paths["markdown"] == out / "report.md" and paths["markdown"].is_file()
        assert paths["html"] == out / "report.html" and paths["html"].is_file()
        assert paths["figures"] and all(p.read_bytes()[:4] == b"\x89PNG" for p in paths["figures"])
        names = {p.name for p in paths["tables"]}
        assert {
            "table1_paper_protocol.csv",
            "table1_fair_protocol.csv",
            "claims.csv",
            "robustness.csv",
            "timing.csv",
            "provenance.csv",
        } <= names

    def test_every_section_in_markdown_and_html(self, built):
        paths, _ = built
        md, page = paths["markdown"].read_text(), paths["html"].read_text()
        for title in SECTIONS:
            assert f"\n## {title}\n" in md
            assert ">" + html.escape(title) + "</h2>" in page

    def test_html_is_self_contained(self, built):
        paths, _ = built
        parser = _Refs()
        parser.feed(paths["html"].read_text())
        assert parser.imgs and all(src.startswith("data:image/png;base64,") for src in parser.imgs)
        assert not [r for r in parser.refs if r.startswith(("http:", "https:", "//"))]
        assert all(r.startswith(("data:", "#")) for r in parser.refs)
        assert "script" not in parser.tags and "link" not in parser.tags

    def test_table1_markdown_rows_and_columns(self, built):
        md = built[0]["markdown"].read_text()
        rows = _md_table(md, "Table 1 under the paper's protocol: ours (paper, difference)")
        assert rows[0] == [
            "shape",
            "method",
            "paper row",
            "precision",
            "recall",
            "F1",
            "IoU",
            "time (s)",
        ]
        assert len(rows) - 1 == 12
        hed = [r for r in rows if r[1] == "HED (ONNX)"]
        assert len(hed) == 3 and all(r[2] == "YOLO" for r in hed)
        rect_sobel = next(r for r in rows if r[:2] == ["rectangle", "sobel"])
        assert rect_sobel[5] == "0.8000 (paper 0.6647, \u0394 +0.1353)"

    def test_fair_table_has_intervals(self, built):
        md = built[0]["markdown"].read_text()
        rows = _md_table(
            md, "Table 1 under the fair protocol: mean [95% interval] (paper, difference)"
        )
        assert len(rows) - 1 == 12 and rows[0][3] == "seeds"
        assert all(r[3] == "3" for r in rows[1:])
        assert "[" in rows[1][5]

    def test_claims_table(self, built):
        md = built[0]["markdown"].read_text()
        rows = _md_table(md, "The paper's claims as checks")
        assert rows[0] == [
            "kind",
            "claim",
            "paper line",
            "test",
            "verdict",
            "protocols",
            "numbers",
            "paper's Table 1",
        ]
        assert len(rows) - 1 == len(CLAIMS)  # one row per claim (tests/test_reports/test_claims.py)

    def test_csv_matches_display(self, built):
        _, out = built
        frame = pd.read_csv(out / "tables" / "table1_paper_protocol.csv")
        assert len(frame) == 12
        sobel = frame[(frame["shape"] == "rectangle") & (frame["label"] == "sobel")].iloc[0]
        assert sobel["f1_diff"] == pytest.approx(0.8 - 0.6647)

    def test_figures_deterministic(self, results_dir, built, tmp_path):
        again = build_report(results_dir, out=tmp_path)
        first = {p.name: p.read_bytes() for p in built[0]["figures"]}
        assert {p.name: p.read_bytes() for p in again["figures"]} == first

    def test_missing_sections_say_so(self, tmp_path):
        table = _table(groups=("shapes",))
        write_results(tmp_path, table, pd.DataFrame(), _metadata(table))
        md = build_report(tmp_path)["markdown"].read_text()
        assert "Not in this results directory: an orientation sweep" in md
        assert "Not in this results directory: example contour maps" in md
        assert "No `timing.json`" in md

    def test_optional_columns_missing(self, tmp_path):
        table = _table().drop(columns=["cosine", "angle_deg", "jaccard", "tol_f1"])
        write_results(tmp_path, table, pd.DataFrame(), _metadata(table))
        md = build_report(tmp_path)["markdown"].read_text()
        assert "Not in this results directory: cosine, angle_deg and jaccard" in md
        claims = _md_table(md, "The paper's claims as checks")
        cosine = [r for r in claims if r[1].startswith("CSM's contours of the steps")]
        assert [r[4] for r in cosine] == ["no data"]

    def test_timing_and_optimizers_json(self, tmp_path):
        table = _table(groups=("shapes",))
        write_results(tmp_path, table, pd.DataFrame(), _metadata(table))
        (tmp_path / "timing.json").write_text(
            json.dumps(
                [{"method": "csm", "size": "640x480", "time_s": 0.001, "ratio_to_canny": 0.4}]
            )
        )
        # The format of benchmarks.studies.optimizer_comparison (`csm-bench optimize --compare`).
        import csm
        from benchmarks.studies.optimizer_comparison import comparison_summary

        image = np.zeros((24, 24), np.uint8)
        image[6:18, 6:18] = 200
        results = [
            csm.optimize(image, configs=1, population=6, generations=3, optimizer=o, seed=0)
            for o in ("ga", "random")
        ]
        (tmp_path / "optimizers.json").write_text(json.dumps(comparison_summary(results, image)))
        paths = build_report(tmp_path)
        md = paths["markdown"].read_text()
        assert "| csm | 640x480 | 0.0010 | 0.4000 |" in md
        assert "The file does not say which run or code it timed." in md  # a bare list
        assert any(p.name == "optimizers.png" for p in paths["figures"])

    @pytest.mark.parametrize("same_commit", [True, False])
    def test_timing_source_is_stated(self, tmp_path, same_commit):
        from bench_common.results.timing import write_timing

        table = _table(groups=("shapes",))
        metadata = _metadata(table)
        results_commit = metadata["provenance"]["git"]["commit"]
        commit = results_commit if same_commit else "f" * 40
        write_results(tmp_path, table, pd.DataFrame(), metadata)
        rows = [{"method": "csm", "size": "640x480", "time_s": 0.001, "ratio_to_canny": 0.4}]
        source = {"datetime": "2026-12-13T11:29", "commit": commit, "dirty": True}
        source |= {"cpu": "Xeon", "cpus": 2}
        write_timing(rows, tmp_path, source=source)
        md = build_report(tmp_path)["markdown"].read_text()
        assert (
            f"Timed at commit `{commit[:12]}` with uncommitted changes on 2026-12-13T11:29, "
            "Xeon (2 logical CPUs)"
        ) in md
        other = f"the results above come from commit `{results_commit[:12]}`"
        assert (other in md) is not same_commit

    def test_missing_columns(self, tmp_path):
        table = _table(groups=("shapes",)).drop(columns=["f1", "seed"])
        write_results(tmp_path, table, pd.DataFrame(), _metadata(table))
        with pytest.raises(ValueError, match="lacks columns: seed, f1"):
            load_results(tmp_path)

    def test_not_a_results_directory(self, tmp_path):
        with pytest.raises(ValueError, match="no metadata.json"):
            build_report(tmp_path)
        with pytest.raises(ValueError, match="no such directory"):
            build_report(tmp_path / "absent")

    def test_required_columns_cover_case_columns(self):
        assert {"protocol", "label", "level", "time_s"} <= set(REQUIRED_COLUMNS)


_DROP = object()  # a key _written removes


def _written(folder, **changes):
    """A results directory of the crafted table; ``changes`` edit its metadata.json."""
    table = _table(groups=("shapes",))
    write_results(folder, table, pd.DataFrame(), _metadata(table))
    if changes:
        path = folder / "metadata.json"
        metadata = json.loads(path.read_text())
        for key, value in changes.items():
            if value is _DROP:
                del metadata[key]
            else:
                metadata[key] = value
        path.write_text(json.dumps(metadata))
    return folder


def _edit(metadata: dict, path: str, value) -> dict:
    """``metadata`` with the value at a dotted ``path`` ("profile.size") replaced."""
    *parents, last = path.split(".")
    node = metadata
    for name in parents:
        node = node[int(name)] if isinstance(node, list) else node[name]
    node[int(last) if isinstance(node, list) else last] = value
    return metadata


class TestReadResults:
    """The table must be the one the run wrote; metadata.json must be what a report reads."""

    def test_rows_and_sha256_are_recorded(self, tmp_path):
        table = _table(groups=("shapes",))
        written = write_results(tmp_path, table, pd.DataFrame(), _metadata(table))
        on_disk = json.loads((tmp_path / "metadata.json").read_text())
        digest = hashlib.sha256((tmp_path / "results.csv").read_bytes()).hexdigest()
        assert written == on_disk
        assert (on_disk["rows"], on_disk["results_sha256"]) == (len(table), digest)
        loaded, _, metadata = read_results(tmp_path)
        assert len(loaded) == len(table) and metadata == on_disk

    def test_truncated_table(self, tmp_path):
        _written(tmp_path)
        path = tmp_path / "results.csv"
        lines = path.read_text().splitlines(keepends=True)
        path.write_text("".join(lines[: len(lines) // 2]))
        rows = len(lines) // 2 - 1
        with pytest.raises(ValueError) as info:
            read_results(tmp_path)
        assert str(info.value) == (
            f"Invalid results.csv {str(path)!r}: {rows} rows, but metadata.json records "
            f"{len(lines) - 1}: the table is truncated or was edited; rerun `csm-bench run` "
            "into this directory to rewrite it from its cache"
        )

    def test_edited_table(self, tmp_path):
        _written(tmp_path)
        path = tmp_path / "results.csv"
        table = pd.read_csv(path)
        table.loc[0, "f1"] = 0.999
        table.to_csv(path, index=False)
        with pytest.raises(ValueError, match=r"results\.csv'?: its SHA-256 differs") as info:
            read_results(tmp_path)
        assert str(path) in str(info.value)

    def test_edited_tuning_table(self, tmp_path):
        tuning = pd.DataFrame({"label": ["csm", "csm"], "value": [1.0, 2.0], "score": [0.5, 0.6]})
        table = _table(groups=("shapes",))
        write_results(tmp_path, table, tuning, _metadata(table))
        path = tmp_path / "tuning.csv"
        assert len(read_results(tmp_path)[1]) == 2
        path.write_text("".join(path.read_text().splitlines(keepends=True)[:-1]))  # truncated
        with pytest.raises(ValueError, match=r"tuning\.csv'?: its SHA-256 differs") as info:
            read_results(tmp_path)
        assert str(path) in str(info.value)

    def test_older_directory_without_sha256_is_read_with_a_warning(self, tmp_path):
        _written(tmp_path, results_sha256=_DROP)
        with pytest.warns(UserWarning, match="records no results_sha256.*row count only"):
            table, _, _ = read_results(tmp_path)
        assert len(table) == len(_table(groups=("shapes",)))
        # The row count is still checked.
        path = tmp_path / "results.csv"
        path.write_text("".join(path.read_text().splitlines(keepends=True)[:-1]))
        with pytest.raises(ValueError, match="rows, but metadata"):
            read_results(tmp_path)

    def test_missing_row_count(self, tmp_path):
        _written(tmp_path, rows=_DROP)
        with pytest.raises(ValueError, match=r"metadata\.json'?: missing key 'rows'"):
            read_results(tmp_path)

    @pytest.mark.parametrize(
        "text, detail",
        [
            (b'{"rows": 3,', "not valid JSON: Expecting property name enclosed in double quotes"),
            (b"", "not valid JSON: Expecting value at line 1, column 1"),
            (b'{"rows": "\xff"}', "not UTF-8 text: invalid start byte at byte 10"),
        ],
    )
    def test_corrupt_metadata(self, tmp_path, text, detail):
        _written(tmp_path)
        path = tmp_path / "metadata.json"
        path.write_bytes(text)
        with pytest.raises(ValueError) as info:
            read_results(tmp_path)
        assert str(info.value).startswith(f"Invalid metadata.json {str(path)!r}: {detail}")

    @pytest.mark.parametrize(
        "key, value, expected",
        [
            ("rows", "many", "an integer"),
            ("rows", True, "an integer"),
            ("results_sha256", 7, "a string"),
            ("elapsed_s", "1 s", "a number"),
            ("profile", "test", "an object"),
            ("profile.size", [32], "an array of 2"),
            ("profile.size.1", "32", "an integer"),
            ("profile.max_dist", "1", "a number"),
            ("profile.methods", {"csm": {}}, "an array"),
            ("profile.methods.0", "csm", "an object"),
            ("profile.methods.0.label", None, "a string"),
            ("profile.scenes.0.shapes", "rectangle", "an array"),
            ("profile.scenes.0.degradations.gaussian_noise", 10, "an array"),
            ("provenance.git", "abc", "an object"),
            ("provenance.git.commit", 7, "a string"),
            ("provenance.models", [], "an object"),
            ("methods.csm", None, "an object"),
            ("methods.csm.params", [1], "an object"),
            ("tuned.csm", 2.0, "an object"),
            ("tuned.csm.budget", "4", "an integer"),
            ("tuned.csm.chosen.0.params", [2.0], "an object"),
            ("tuning.seeds.0", "100", "an integer"),
            ("degradations.gaussian_noise.unit", 3, "a string"),
        ],
    )
    def test_wrong_type_names_file_and_key(self, tmp_path, key, value, expected):
        _written(tmp_path)
        path = tmp_path / "metadata.json"
        metadata = _edit(json.loads(path.read_text()), key, value)
        path.write_text(json.dumps(metadata))
        shown = key.replace(".0", "[0]").replace(".1", "[1]")
        with pytest.raises(ValueError) as info:
            read_results(tmp_path)
        assert str(info.value) == (
            f"Invalid metadata.json {str(path)!r}: key {shown!r} should be {expected}. "
            f"Got: {value!r}"
        )

    def test_not_an_object(self, tmp_path):
        _written(tmp_path)
        (tmp_path / "metadata.json").write_text("[1]")
        with pytest.raises(ValueError, match=r"the top level should be an object\. Got: \[1\]$"):
            read_results(tmp_path)

    def test_unreadable_csv(self, tmp_path):
        _written(tmp_path)
        path = tmp_path / "results.csv"
        path.write_text('protocol,group\n"unclosed,x\n')
        with pytest.raises(ValueError) as info:
            read_results(tmp_path)
        assert str(info.value).startswith(
            f"Invalid results.csv {str(path)!r}: not a readable CSV table: Error tokenizing data"
        )


class TestCli:
    def test_end_to_end(self, results_dir, tmp_path, capsys):
        assert main(["report", str(results_dir), "--out", str(tmp_path / "r")]) == 0
        lines = capsys.readouterr().out.splitlines()
        assert lines == [
            f"report: {tmp_path / 'r' / 'report.md'}",
            f"report: {tmp_path / 'r' / 'report.html'}",
        ]
        assert (tmp_path / "r" / "report.html").is_file()

    def test_results_directory_in_use_is_refused(self, tmp_path, capsys):
        from bench_common.lock import lock_directory

        results = _written(tmp_path / "results")
        with lock_directory(results):  # a run writing there
            assert main(["report", str(results)]) == 2
            err = capsys.readouterr().err.strip()
            assert err.startswith("csm-bench report: error: Invalid RESULTS_DIR: ")
            assert "in use by another csm-bench process" in err and "\n" not in err
            assert not (results / "report").exists()
            # A report written elsewhere only reads the directory: it is not refused.
            assert main(["report", str(results), "--out", str(tmp_path / "r")]) == 0
        assert main(["report", str(results)]) == 0
        assert (results / "report" / "report.md").is_file()

    def test_not_a_results_directory(self, tmp_path, capsys):
        assert main(["report", str(tmp_path)]) == 2
        err = capsys.readouterr().err.strip()
        assert err.startswith("csm-bench report: error: Not a results directory")
        assert "\n" not in err

    def test_missing_columns(self, tmp_path, capsys):
        table = _table(groups=("shapes",)).drop(columns=["iou"])
        write_results(tmp_path, table, pd.DataFrame(), _metadata(table))
        assert main(["report", str(tmp_path)]) == 2
        assert capsys.readouterr().err.strip() == (
            f"csm-bench report: error: results.csv in {str(tmp_path)!r} lacks columns: iou"
        )

    @pytest.mark.parametrize("damage", ["truncated", "corrupt_metadata", "wrong_type"])
    def test_damaged_results_directory(self, tmp_path, capsys, damage):
        results = _written(tmp_path / "results")
        if damage == "truncated":
            path = results / "results.csv"
            path.write_text("".join(path.read_text().splitlines(keepends=True)[:5]))
            needle = "results.csv"
        elif damage == "corrupt_metadata":
            (results / "metadata.json").write_text("{")
            needle = "metadata.json"
        else:
            _written(results, tuned={"csm": {"budget": "high"}})
            needle = "'tuned.csm.budget' should be an integer. Got: 'high'"
        assert main(["report", str(results), "--out", str(tmp_path / "report")]) == 2
        captured = capsys.readouterr()
        assert captured.out == ""
        lines = captured.err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("csm-bench report: error: Invalid ")
        assert str(results) in lines[0] and needle in lines[0]
        assert not (tmp_path / "report").exists()  # no partial report

    def test_out_is_a_file(self, results_dir, tmp_path, capsys):
        target = tmp_path / "file"
        target.write_text("x")
        assert main(["report", str(results_dir), "--out", str(target)]) == 2
        assert "Invalid --out. Should be a directory. Got a file" in capsys.readouterr().err


class TestQuantizationTradeoff:
    @staticmethod
    def _rows(int8_time, int8_f1):
        rows = []
        for seed in (0, 1, 2):
            for label, time_s, f1 in (("hed", 1.0, 0.9), ("hed-int8", int8_time, int8_f1)):
                rows.append(
                    {"protocol": "default", "group": "shapes", "shape": "circle",
                     "sweep": "none", "sweep_value": 0.0, "degradation": "none", "level": 0.0,
                     "seed": seed, "label": label, "time_s": time_s, "tol_f1": f1}
                )  # fmt: skip
        return pd.DataFrame(rows)

    def test_kept_when_faster_at_small_cost(self):
        from reports.tables import quantization_tradeoff

        got = quantization_tradeoff(self._rows(0.25, 0.89))
        assert got["cases"] == 3 and got["speedup"] == pytest.approx(4.0)
        assert got["delta_tol_f1"] == pytest.approx(-0.01) and got["keep"] is True

    def test_dropped_when_too_inaccurate_or_slow(self):
        from reports.tables import quantization_tradeoff

        assert quantization_tradeoff(self._rows(0.25, 0.80))["keep"] is False
        assert quantization_tradeoff(self._rows(0.9, 0.9))["keep"] is False

    def test_none_without_both_models(self):
        from reports.tables import quantization_tradeoff

        rows = self._rows(0.25, 0.89)
        assert quantization_tradeoff(rows[rows["label"] == "hed"]) is None

    def test_report_says_which_cpu_measured_it(self, tmp_path):
        # int8 kernels differ by instruction set: the verdict, the provenance and the
        # timing paragraph name the CPU and its class.
        table = _table(groups=("shapes",))
        hed = table[table["label"] == "hed"]
        int8 = hed.assign(label="hed-int8", method="hed-int8", time_s=hed["time_s"] / 2)
        table = pd.concat([table, int8], ignore_index=True)
        metadata = _metadata(table)
        metadata["methods"]["hed-int8"] = {"method": "hed-int8", "params": {}, "description": ""}
        flags = {"machine": "x86_64", "flags": ["avx2", "fma"], "class": "x86-avx2"}
        metadata["provenance"]["cpu_flags"] = flags
        write_results(tmp_path, table, pd.DataFrame(), metadata)
        md = build_report(tmp_path)["markdown"].read_text()
        assert "measured on Test CPU (x86-avx2): 2.00x faster" in md
        assert md.count("Test CPU (2 logical CPUs; x86-avx2: avx2 fma") == 2


class TestCrossJaccard:
    """The claims read each pair of methods' Jaccard from the saved maps."""

    def _run(self, tmp_path, maps):
        table = _table()
        write_results(tmp_path, table, pd.DataFrame(), _metadata(table))
        folder = tmp_path / "maps" / "navigation" / "staircase_none0_gaussian_noise0"
        folder.mkdir(parents=True)
        for name, image in maps.items():
            cv2.imwrite(str(folder / f"{name}.png"), image)
        build_report(tmp_path, out=tmp_path / "report")
        md = (tmp_path / "report" / "report.md").read_text()
        row = next(line for line in md.splitlines() if "CSM's and Sobel's contours" in line)
        return row

    def _maps(self):
        square = np.zeros((32, 32), np.uint8)
        square[8:24, 8:24] = 255
        other = np.zeros((32, 32), np.uint8)
        other[0:8, :] = 255
        return square, other

    def test_csm_and_sobel_most_alike(self, tmp_path):
        square, other = self._maps()
        row = self._run(tmp_path, {"csm": square, "sobel": square, "canny": other, "hed": other})
        # csm-sobel 1.0 is the highest pair except canny-hed (also 1.0): idxmax keeps the
        # first, and csm-sobel comes first.
        assert "csm-sobel 1" in row and "| reproduced |" in row.replace("  ", " ")

    def test_another_pair_most_alike(self, tmp_path):
        square, other = self._maps()
        half = square.copy()
        half[8:16] = 0
        row = self._run(tmp_path, {"csm": square, "sobel": half, "canny": square, "hed": other})
        assert "canny-csm 1" in row and "| not reproduced |" in row


class TestTunedBelowDefaults:
    def _ctx(self, tuned_f1):
        from types import SimpleNamespace

        rows = []
        for protocol, f1 in (("default", 0.84), ("tuned", tuned_f1)):
            for seed in (0, 1):
                rows.append(
                    {"protocol": protocol, "group": "shapes", "shape": "rectangle",
                     "sweep": "none", "sweep_value": 0.0, "degradation": "none",
                     "level": 0.0, "seed": seed, "method": "canny", "label": "canny",
                     "tol_f1": f1}
                )  # fmt: skip
        return SimpleNamespace(table=pd.DataFrame(rows), metadata={})

    def test_a_tuned_setting_below_the_defaults_is_named(self):
        from reports.sections.table1 import _tuned_below_defaults

        text = _tuned_below_defaults(self._ctx(0.74))
        assert "in 1 of 1 (shape, method) pairs" in text
        assert "canny on the rectangle: 0.740 tuned against 0.840 at its defaults" in text

    def test_none_below_says_nothing(self):
        from reports.sections.table1 import _tuned_below_defaults

        assert _tuned_below_defaults(self._ctx(0.835)) == ""  # within 0.01


class TestReportBuiltWhole:
    """An error mid-build leaves the report directory as it was: no half-written report."""

    def _broken(self, results_dir, tmp_path, content='{"records": 5}'):
        import shutil

        copy = tmp_path / "results"
        shutil.copytree(results_dir, copy)
        (copy / "optimizers.json").write_text(content)  # read by the claims checklist
        return copy

    def test_an_error_leaves_the_previous_report(self, results_dir, tmp_path):
        out = tmp_path / "report"
        build_report(results_dir, out=out)
        before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
        broken = self._broken(results_dir, tmp_path)
        siblings = sorted(tmp_path.iterdir())
        with pytest.raises(ValueError, match=r"Invalid optimizers\.json .*key 'records'"):
            build_report(broken, out=out)
        after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
        assert after == before and "report.md" in {p.name for p in after}
        assert sorted(tmp_path.iterdir()) == siblings  # no staging folder left behind

    def test_an_error_writes_no_report(self, results_dir, tmp_path, capsys):
        broken = self._broken(results_dir, tmp_path, content="{bad")
        assert main(["report", str(broken)]) == 2
        err = capsys.readouterr().err
        assert "Invalid optimizers.json" in err and "not valid JSON" in err
        assert "Traceback" not in err
        assert not (broken / "report").exists()
        assert [p.name for p in broken.iterdir() if p.name.startswith(".report")] == []

    def test_a_rebuild_replaces_the_report_whole(self, results_dir, tmp_path):
        out = tmp_path / "report"
        build_report(results_dir, out=out)
        (out / "figures" / "stale.png").write_bytes(b"from another build")
        paths = build_report(results_dir, out=out)
        assert not (out / "figures" / "stale.png").exists()
        assert all(p.is_file() and p.is_relative_to(out) for p in paths["figures"])
        assert all(p.is_file() and p.is_relative_to(out) for p in paths["tables"])

    def test_an_out_holding_other_files_is_refused(self, results_dir, tmp_path):
        (tmp_path / "notes.txt").write_text("mine")
        with pytest.raises(ValueError, match=r"Invalid out\..* holding notes\.txt"):
            build_report(results_dir, out=tmp_path)
        assert (tmp_path / "notes.txt").read_text() == "mine"

    @pytest.mark.parametrize(
        "name, content, message",
        [
            ("optimizers.json", '{"records": 5}', "key 'records' should be an array. Got: 5"),
            ("optimizers.json", "{bad", "not valid JSON"),
            ("timing.json", "[1, 2, 3]", "row 0 should be an object. Got: 1"),
            ("timing.json", '[{"method": "x"}]', "row 0 lacks the field 'time_s'"),
        ],
    )
    def test_a_bad_side_file_is_named(self, results_dir, tmp_path, capsys, name, content, message):
        import shutil

        copy = tmp_path / "results"
        shutil.copytree(results_dir, copy)
        (copy / name).write_text(content)
        assert main(["report", str(copy), "--out", str(tmp_path / "r")]) == 2
        err = capsys.readouterr().err
        assert str(copy / name) in err and message in err and "Traceback" not in err
        assert not (tmp_path / "r").exists()
