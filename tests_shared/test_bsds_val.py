"""The BSDS benchmark on the real BSDS500 val split in ``../shared/data/bsds500``.

Not part of the default test run (``tox -e py``), since a clone has no ``../shared``;
``.ci/run``, which has it, runs this folder as a separate step, and a missing split
fails every test here.
"""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from benchmarks.bsds import list_bsds, load_bsds, read_boundaries
from benchmarks.cli import main

BSDS = Path(__file__).resolve().parents[2] / "shared" / "data" / "bsds500"


@pytest.fixture(autouse=True)
def need_bsds():
    if not (BSDS / "images" / "val").is_dir() or not (BSDS / "groundTruth" / "val").is_dir():
        pytest.fail(f"The shared BSDS500 val split is missing: {BSDS}")


def test_val_split():
    items = list_bsds(BSDS, "val")
    assert len(items) == 100
    image_id, image, boundaries = next(iter(load_bsds(BSDS, "val")))
    assert image_id == items[0].image_id
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert image.shape[:2] in ((321, 481), (481, 321))
    assert len(boundaries) >= 3
    assert all(b.dtype == bool and b.shape == image.shape[:2] for b in boundaries)
    assert all(b.any() for b in boundaries)


def test_method_on_val_images(tmp_path, capsys):
    out = tmp_path / "out"
    command = ["eval-bsds", "--root", str(BSDS), "--split", "val", "--method", "canny",
               "--out", str(out), "--limit", "2", "--workers", "1", "--thresholds", "9",
               "--no-progress"]  # fmt: skip
    assert main(command) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("ODS=0.") and " OIS=0." in last and " R50=" in last
    for name in ("per_image.csv", "per_image.json", "summary.csv", "summary.json",
                 "thresholds.csv", "pr_curve.png"):  # fmt: skip
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["n_images"] == 2
    assert summary["protocol"]["n_thresholds"] == 9
    assert summary["provenance"]["packages"]["numpy"]
    assert summary["provenance"]["git"]["commit"]
    assert 0.3 < summary["ods"] < 0.9
    assert len((out / "per_image.csv").read_text().strip().splitlines()) == 3
    # Rerun: read from the cache, same last line.
    assert main(command) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == last
    assert json.loads((out / "summary.json").read_text())["provenance"]["images_from_cache"] == 2


def test_one_annotator_as_predictions(tmp_path, capsys):
    items = list_bsds(BSDS, "val")[:2]
    preds = tmp_path / "preds"
    preds.mkdir()
    for item in items:
        boundary = read_boundaries(item.gt_path)[0]
        cv2.imwrite(str(preds / f"{item.image_id}.png"), boundary.astype(np.uint8) * 255)
    code = main(["eval-bsds", "--root", str(BSDS), "--predictions", str(preds),
                 "--out", str(tmp_path / "o"), "--limit", "2", "--workers", "1",
                 "--thresholds", "5", "--no-progress"])  # fmt: skip
    assert code == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    ods = float(last.split()[0].split("=")[1])
    # One annotator's map: its precision is 1, recall over all annotators < 1.
    assert 0.6 < ods < 1.0
