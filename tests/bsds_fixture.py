"""A small data set in the BSDS500 release layout whose benchmark scores are known.

:func:`make_bsds` writes :class:`BsdsFixture`, three images whose scores follow by hand
from their construction (the ``bsds`` fixture of ``conftest.py``), with
:func:`benchmarks.bsds.fixture.write_bsds`, which lays out any images and annotations
as the release does.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from benchmarks.bsds.fixture import write_bsds

#: Height and width of every fixture image: the diagonal is 200 pixels, so the benchmark's
#: match radius (0.0075 of it) is 1.5 pixels: a 1-pixel shift matches, a 2-pixel one not.
BSDS_SHAPE = (120, 160)
#: Thresholds that separate the fixture's strength levels: 0.2, 0.4, 0.6, 0.8.
BSDS_THRESHOLDS = 4
_COLUMNS = slice(30, 130)  # every line is 100 pixels long


def _line(row: int) -> np.ndarray:
    line = np.zeros(BSDS_SHAPE, bool)
    line[row, _COLUMNS] = True
    return line


_TOP, _BOTTOM = _line(30), _line(90)

#: image id -> (one boundary map per annotator, [(predicted line, strength)]).
_DESIGN = {
    "1": ([_TOP, _TOP], [(_TOP, 0.9)]),
    "2": ([_TOP, _TOP], [(_line(31), 0.9), (_line(28), 0.5)]),
    "3": ([_TOP, _BOTTOM], [(_TOP, 0.9), (_BOTTOM, 0.3)]),
}


@dataclass(frozen=True)
class BsdsFixture:
    """Three images of :data:`BSDS_SHAPE` in ``root`` (split ``val``), as BSDS500 lays them out.

    Every boundary is a horizontal line of 100 pixels, far from the others. Each image
    is its own soft prediction: black, with its predicted lines drawn at a grey level of
    255 times their strength (strengths 0.9, 0.5 and 0.3 fall between the thresholds
    0.2, 0.4, 0.6 and 0.8, JPEG error included).

    - ``1``: both annotators draw the top line; the prediction is that line (0.9).
    - ``2``: both annotators draw the top line; the prediction is that line shifted by
      1 pixel, inside the match radius (0.9), and shifted the other way by 2 pixels,
      beyond it (0.5).
    - ``3``: the annotators disagree (top line, bottom line); the prediction has the
      top line (0.9) and the bottom line (0.3).

    Attributes
    ----------
    root : Path
        ``images/val/<id>.jpg`` and ``groundTruth/val/<id>.mat`` (a 1xN cell array
        ``groundTruth`` of structs with ``Segmentation`` and ``Boundaries``).
    predictions : Path
        ``<id>.png``: the soft predictions as 8-bit PNGs.
    model : Path
        A TOML description (``baselines.get("onnx", model=...)``) of an ONNX model
        whose strength is the image's grey level: it scores the images as the PNGs.
    """

    root: Path
    predictions: Path
    model: Path

    def write_model(self, weights=(1 / 3, 1 / 3, 1 / 3)) -> None:
        """(Re)write the ONNX model: a 1x1 convolution with ``weights`` per channel."""
        import onnx
        from onnx import TensorProto, helper, numpy_helper

        w = np.asarray(weights, np.float32).reshape(1, 3, 1, 1)
        graph = helper.make_graph(
            [helper.make_node("Conv", ["x", "w"], ["y"], kernel_shape=[1, 1])],
            "grey",
            [helper.make_tensor_value_info("x", TensorProto.FLOAT, [1, 3, "H", "W"])],
            [helper.make_tensor_value_info("y", TensorProto.FLOAT, [1, 1, "H", "W"])],
            initializer=[numpy_helper.from_array(w, "w")],
        )
        model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
        model.ir_version = 8
        onnx.checker.check_model(model)
        onnx.save(model, self.model.with_suffix(".onnx"))


def make_bsds(folder: Path) -> BsdsFixture:
    """Write :class:`BsdsFixture`'s files under ``folder``."""
    predictions = folder / "predictions"
    predictions.mkdir()
    items = {}
    for image_id, (annotators, lines) in _DESIGN.items():
        grey = np.zeros(BSDS_SHAPE, np.uint8)
        for line, strength in lines:
            grey[line] = round(255 * strength)
        cv2.imwrite(str(predictions / f"{image_id}.png"), grey)
        items[image_id] = (np.repeat(grey[:, :, None], 3, axis=2), annotators)
    root = write_bsds(folder / "bsds", items)
    model = folder / "grey.toml"
    model.write_text('path = "grey.onnx"\nscale = 0.00392156862745098\n', encoding="utf-8")
    fixture = BsdsFixture(root=root, predictions=predictions, model=model)
    fixture.write_model()
    return fixture
