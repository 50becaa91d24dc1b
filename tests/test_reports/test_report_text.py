"""The report's text: scene descriptions from the run's metadata, no development history."""

from __future__ import annotations

import json
import re
from html.parser import HTMLParser

import pytest

import synthetic
from bench_common.results import read_results
from benchmarks.running.executor import LocalExecutor
from benchmarks.running.profiles import load_profile
from benchmarks.running.runner import run_profile
from reports import build_report

# In-process: no worker forked from the test process (and faster for a few cases).
SERIAL = LocalExecutor(workers=1)

PROFILE = """
name = "small"
size = [32, 32]
seeds = [0]
tuning_seeds = [100]

[[methods]]
name = "csm"
params = { configs = [[2, 3, 150.0], [3, 2, 150.0]] }

[[methods]]
name = "sobel"

[[scenes]]
group = "shapes"
shapes = ["rectangle", "triangle", "circle"]
degradations = { gaussian_noise = [0, 10] }

[[scenes]]
group = "orientation"
shapes = ["rectangle"]
sweep = { rotation = [0, 45] }

[[scenes]]
group = "navigation"
shapes = ["staircase", "door"]

[optimizers]
optimizers = ["ga", "random"]
population = 5
generations = 2
configs = 1
shapes = ["rectangle"]
"""

# "issue 12", "issue #12", "#12", "PR 3": references to the project's tracker.
TRACKER = re.compile(r"\b(?:issues?|pr|pull request)\s*#?\d+|(?<![\w&])#\d+\b", re.IGNORECASE)
# Words that tell the history of the code rather than what it does.
HISTORY = re.compile(
    r"\b(?:previously|formerly|no longer|used to be|(?:was|were) changed|has been changed|"
    r"earlier version|old version|until now|from now on|this session)\b",
    re.IGNORECASE,
)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A small results directory with every part: maps, optimizers.json, scene metadata."""
    folder = tmp_path_factory.mktemp("small")
    (folder / "small.toml").write_text(PROFILE)
    run_profile(
        load_profile(folder / "small.toml"), folder / "run", executor=SERIAL, progress=False
    )
    return folder / "run"


def _edit_scenes(run_dir, folder, edit):
    """A copy of ``run_dir``'s results whose metadata's ``scenes`` went through ``edit``."""
    folder.mkdir()
    for name in ("results.csv", "tuning.csv"):
        (folder / name).write_bytes((run_dir / name).read_bytes())
    metadata = json.loads((run_dir / "metadata.json").read_text())
    edit(metadata["scenes"])
    (folder / "metadata.json").write_text(json.dumps(metadata))
    return folder


class _Text(HTMLParser):
    """The text a reader of the HTML sees (no style sheet, no attributes)."""

    def __init__(self):
        super().__init__()
        self.parts, self._skip = [], False

    def handle_starttag(self, tag, attrs):
        self._skip = tag in ("style", "script")

    def handle_endtag(self, tag):
        self._skip = False

    def handle_data(self, data):
        if not self._skip:
            self.parts.append(data)


def _html_text(path) -> str:
    parser = _Text()
    parser.feed(path.read_text())
    return " ".join(parser.parts)


@pytest.fixture(scope="module")
def built(run_dir, tmp_path_factory):
    paths = build_report(run_dir, out=tmp_path_factory.mktemp("report"))
    return paths, paths["markdown"].read_text()


class TestNoHistory:
    def test_patterns_catch_what_they_should(self):
        for text in ("see issue 12", "Issue #3", "fixed in #15", "PR 7", "previously 0.5"):
            assert TRACKER.search(text) or HISTORY.search(text), text
        for text in ("seed 12", "Figure 12", "Table 1 (a)", "sigma 10", "color: #333"):
            assert not HISTORY.search(text), text
        assert not TRACKER.search("Figure 12, Table 1 (a), seeds [0, 1]")

    def test_markdown(self, built):
        _, md = built
        assert not TRACKER.findall(md)
        assert not HISTORY.findall(md)

    def test_html(self, built):
        paths, _ = built
        text = _html_text(paths["html"])
        assert "Optimizers of the CSM parameters" in text  # the parser sees the content
        assert not TRACKER.findall(text)
        assert not HISTORY.findall(text)

    def test_tables(self, built):
        paths, _ = built
        for path in paths["tables"]:
            text = path.read_text()
            assert not TRACKER.findall(text), path.name
            assert not HISTORY.findall(text), path.name


def _section(md: str, heading: str) -> str:
    return md.split(f"## {heading}\n")[1].split("\n## ")[0]


class TestScenes:
    def test_described_from_the_generators(self, built):
        _, md = built
        scenes = _section(md, "Scenes")
        rect = next(line for line in scenes.splitlines() if line.startswith("- `rectangle`"))
        assert "gray levels fixed (background 50, foreground 200)" in rect
        assert "rotation 0-90\u00b0" in rect
        assert "width 8.7-20.3 px" in rect
        tri = next(line for line in scenes.splitlines() if line.startswith("- `triangle`"))
        assert "rotation 0-120\u00b0" in tri
        door = next(line for line in scenes.splitlines() if line.startswith("- `door`"))
        assert "frame_width 0.08-0.15 x the door width" in door  # no range: the fraction
        assert "gray levels fixed (background 50, door 200, frame 120)" in door
        assert "Ground truth `inner4`: region pixels with a 4-neighbour" in scenes
        assert "random" not in scenes.lower()

    def test_a_swept_parameter_is_not_drawn(self, built):
        _, md = built
        orientation = _section(md, "Scenes").split("Group `orientation`")[1]
        assert "rotation swept over [0, 45] by the profile" in orientation
        assert "rotation 0-90" not in orientation

    def test_text_follows_the_metadata(self, run_dir, tmp_path):
        def edit(scenes):
            circle = scenes["shapes"]["shapes"]["circle"]
            circle["gray_levels"] = {"foreground": 77, "background": 9}
            circle["drawn"]["radius"]["range"] = [3.0, 4.25]

        md = build_report(_edit_scenes(run_dir, tmp_path / "r", edit))["markdown"].read_text()
        circle = _section(md, "Scenes")
        assert "gray levels fixed (foreground 77, background 9)" in circle
        assert "radius 3-4.2 px" in circle

    def test_missing_scenes_say_so(self, run_dir, tmp_path):
        folder = _edit_scenes(run_dir, tmp_path / "r", lambda scenes: scenes.clear())
        md = build_report(folder)["markdown"].read_text()
        assert "Not in this results directory: the scene generators' parameters" in md

    @pytest.mark.parametrize(
        "edit, key",
        [
            (lambda s: s["shapes"].update(size=[32]), "scenes.shapes.size"),
            (lambda s: s["shapes"]["contour"].update(name=4), "scenes.shapes.contour.name"),
            (
                lambda s: s["shapes"]["shapes"]["circle"]["gray_levels"].update(foreground="x"),
                "scenes.shapes.shapes.circle.gray_levels.foreground",
            ),
            (lambda s: s.update(shapes=[]), "scenes.shapes"),
        ],
    )
    def test_metadata_types_are_checked(self, run_dir, tmp_path, edit, key):
        folder = _edit_scenes(run_dir, tmp_path / "r", edit)
        with pytest.raises(ValueError, match=f"key '{re.escape(key)}' should be"):
            read_results(folder)


def test_run_metadata_records_the_generators(run_dir):
    """The runner writes what synthetic.describe_scenes returns, per scene group."""
    recorded = json.loads((run_dir / "metadata.json").read_text())["scenes"]
    expected = {
        group: synthetic.describe_scenes(shapes, size=(32, 32))
        for group, shapes in (
            ("shapes", ["rectangle", "triangle", "circle"]),
            ("orientation", ["rectangle"]),
            ("navigation", ["staircase", "door"]),
        )
    }
    assert recorded == json.loads(json.dumps(expected))
