"""The paper's numbers: Table 1 of Poliarus & Poliakov (2026), shipped as data.

The values live in ``reports/data/paper_table1.csv`` (with its citation in the header
comment), never in templates. :func:`paper_as_results` turns them into a table of the
same form as a run's ``results.csv`` so the claims checklist can be evaluated on the
paper's own numbers with the same functions as on ours.
"""

from __future__ import annotations

from importlib import resources

import pandas as pd

__all__ = [
    "CITATION",
    "PAPER_METHOD",
    "PAPER_SHAPES",
    "load_paper_table1",
    "paper_as_results",
]

CITATION = (
    'O. Poliarus and Y. Poliakov (2026), "A Method for Determining Obstacle Contours Using '
    "Wearable Video Cameras for Orienting Blind and Visually Impaired People in Urban "
    'Environment", section 6, Table 1'
)

#: Registry name of our method -> the paper's row. The paper's learned model is a
#: "YOLO-like" network; ours is HED (ONNX), compared with that row.
PAPER_METHOD = {"csm": "CSM", "sobel": "Sobel", "canny": "Canny", "hed": "YOLO"}

#: The shapes of Table 1, in its order.
PAPER_SHAPES = ("rectangle", "triangle", "circle")

_COLUMNS = ["shape", "method", "precision", "recall", "f1", "iou", "time_s"]


def load_paper_table1() -> pd.DataFrame:
    """The paper's Table 1: one row per (shape, method), 12 rows.

    Returns
    -------
    pandas.DataFrame
        Columns ``shape, method, precision, recall, f1, iou, time_s``; ``method`` is the
        paper's name (CSM, Sobel, Canny, YOLO).

    Examples
    --------
    >>> load_paper_table1().shape
    (12, 7)
    """
    path = resources.files("reports") / "data" / "paper_table1.csv"
    with resources.as_file(path) as p:
        table = pd.read_csv(p, comment="#")
    missing = [c for c in _COLUMNS if c not in table.columns]
    if missing:  # a damaged data file is a bug in the package, say which columns
        raise ValueError(f"paper_table1.csv lacks columns {missing}")
    return table[_COLUMNS]


def paper_as_results(paper: pd.DataFrame | None = None) -> pd.DataFrame:
    """Table 1 in the layout of ``results.csv``: protocol "default", clean, seed 0.

    ``method`` and ``label`` are our registry names (YOLO -> ``hed``).
    """
    paper = load_paper_table1() if paper is None else paper
    ours = {v: k for k, v in PAPER_METHOD.items()}
    out = paper.copy()
    out["method"] = out["method"].map(ours)
    out["label"] = out["method"]
    out = out.assign(
        protocol="default",
        group="shapes",
        sweep="none",
        sweep_value=0.0,
        degradation="none",
        level=0.0,
        seed=0,
    )
    return out
