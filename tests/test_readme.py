"""The README's Python examples run as printed (each in a fresh interpreter)."""

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"


def python_examples() -> dict[str, str]:
    """The README's ```python blocks, keyed by the section heading above each."""
    examples, heading = {}, None
    for part in re.split(r"(^## [^\n]*$|```python\n.*?```)", README.read_text(), flags=re.S | re.M):
        if part.startswith("## "):
            heading = part[3:].strip()
        elif part.startswith("```python"):
            examples[heading] = part.removeprefix("```python\n").removesuffix("```")
    return examples


def run_python(code: str, tmp_path) -> str:
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_readme_has_the_examples_these_tests_run():
    assert set(python_examples()) == {"Using it", "Adding a method"}


def test_using_it_example_scores_csm_and_canny(tmp_path):
    lines = run_python(python_examples()["Using it"], tmp_path).splitlines()
    assert len(lines) == 3  # CSM's scores, Canny's, then Canny's parts of a staircase at dusk
    recall, first = lines[2].split()
    assert 0 <= float(recall) <= 1 and first in {"True", "False"}
    for line in lines[:2]:
        scores = ast.literal_eval(line)
        assert set(scores) == {"precision", "recall", "f1"}
        assert all(0 <= v <= 1 for v in scores.values())
        assert scores["f1"] > 0.5  # a clean rectangle: both methods find most of it


def test_adding_a_method_example_registers_a_working_detector(tmp_path):
    check = """
import json
import baselines
detector = baselines.get("laplace", threshold=10.0)
image = np.zeros((16, 16), np.uint8)
image[:, 8:] = 200
edges = detector.detect(image)
print(json.dumps({
    "listed": "laplace" in baselines.available(),
    "dtype": str(edges.dtype),
    "columns": sorted({int(c) for c in np.nonzero(edges)[1]}),
    "sweep": len(detector.detect_sweep(image, detector.tune_space(2))),
}))
"""
    out = run_python(python_examples()["Adding a method"] + check, tmp_path)
    got = json.loads(out.splitlines()[-1])
    assert got["listed"] and got["dtype"] == "bool" and got["sweep"] == 2
    assert got["columns"] == [7, 8]  # the Laplacian fires on both sides of the step only
    with pytest.raises(AssertionError, match="Invalid threshold"):
        run_python(python_examples()["Adding a method"] + "Laplace(threshold=-1)\n", tmp_path)
