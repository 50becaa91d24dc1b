"""What every claim check shares: the views, the thresholds that decide them, the
:class:`Check` and :class:`Claim` records, and the selection of the rows a view stands for."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import pandas as pd

from ..paper import PAPER_SHAPES
from ..tables import SCENE_KEYS, clean_rows, first_seed, is_clean

__all__ = [
    "CANNY_PRECISION_MAX",
    "CROSS_JACCARD",
    "Check",
    "Claim",
    "FIGURE_METHODS",
    "GA_CONVERGED_WITHIN",
    "GA_F1_LOW",
    "GA_GENERATIONS",
    "GA_PLATEAU",
    "GA_RECALL_HIGH",
    "GA_TIME_RANGE_S",
    "HIGH_SCORE",
    "INEFFECTIVE_F1",
    "KINDS",
    "KNOWN_METHODS",
    "MATLAB_DEFAULT_PRECISION_MAX",
    "MATLAB_TUNED_PRECISION_MIN",
    "NAVIGATION",
    "ONE_SIDED_F1",
    "ONE_SIDED_RECALL",
    "ORIENTED_RECALL",
    "PAPER_METHODS",
    "ROTATED",
    "SAME_ACCURACY_BAND",
    "SIGNIFICANT_MARGIN",
    "STAIRCASE",
    "TABLE_VIEWS",
    "VERDICTS",
    "VIEWS",
    "by_method",
    "check_view",
    "condition_rows",
    "first_labels",
    "fmt_values",
    "metric_column",
    "no_data",
    "per_shape_numbers",
    "rank_of",
    "select_rows",
    "shape_table",
    "strongest_level",
]

VIEWS = {
    "paper": "the paper's protocol (default parameters, pixel-exact, clean, first seed)",
    "default": "default parameters, 1-px tolerance, clean, mean over seeds",
    "tuned": "tuned parameters, 1-px tolerance, clean, mean over seeds",
    "both": "default against tuned parameters, 1-px tolerance, clean, mean over seeds",
    "optimizers": "the optimiser comparison (optimizers.json)",
}
TABLE_VIEWS = ("paper", "default", "tuned")

KINDS = ("claim", "observation")
VERDICTS = ("reproduced", "partly reproduced", "not reproduced", "no data")

#: "Approximately the same accuracy": |F1(CSM) - median F1 of the others| at most this.
SAME_ACCURACY_BAND = 0.05
#: "Significantly improves" / "unlike CSM": an F1 margin of at least this.
SIGNIFICANT_MARGIN = 0.05
#: "Reliably detects", "high accuracy", "effective": a score of at least this.
HIGH_SCORE = 0.8
#: "None of the methods is effective": every F1 below this.
INEFFECTIVE_F1 = 0.5
#: GA: converged once the best fitness is within this of its final value...
GA_CONVERGED_WITHIN = 0.005
#: ...and stays there for at least this many generations (else still improving).
GA_PLATEAU = 10
GA_GENERATIONS = (30, 50)
#: GA at the optimum: "only recall reaches high values, ... the F1-score is small".
GA_RECALL_HIGH, GA_F1_LOW = 0.7, 0.5
#: GA time: "from several minutes to 1.5 h", in seconds.
GA_TIME_RANGE_S = (60.0, 5400.0)
CANNY_PRECISION_MAX = 0.01
MATLAB_DEFAULT_PRECISION_MAX = 0.05
MATLAB_TUNED_PRECISION_MIN = 0.5

#: The scenes of horizontal and vertical structures, and the shapes rotated off them.
NAVIGATION = {"groups": ["navigation"], "shapes": ["staircase", "door"]}
STAIRCASE = {"groups": ["navigation"], "shapes": ["staircase"]}
ROTATED = 45.0
#: The street obstacles' part recall per orientation in the image (results columns).
ORIENTED_RECALL = {"horizontal": "part_recall_horizontal", "vertical": "part_recall_vertical"}
#: The column prefix of cross-method Jaccard: ``cross_jaccard_<label>`` on a method's
#: row is the Jaccard of its map with that label's map on the same case.
CROSS_JACCARD = "cross_jaccard_"
#: The recall at 1 px (pixel-exact alike) that the one-sided version of the ``inner4`` truth
#: (``synthetic.one_sided_contour``: every boundary between two regions on one side only)
#: scores against that truth, mean of seeds 0-2 at 256 x 256. Measured from the generator;
#: tests/test_synthetic/test_one_sided.py recomputes it, so this text cannot go stale.
ONE_SIDED_RECALL = {"staircase": 0.62, "door": 0.69}
#: A thin (1-px) detector's ceiling there: its recall at most the cap, its F1 at most
#: 2 cap / (1 + cap) (precision 1). The high-score claims on these scenes are relative to it.
ONE_SIDED_F1 = {shape: 2 * cap / (1 + cap) for shape, cap in ONE_SIDED_RECALL.items()}
#: The methods the claims compare: the paper's (its YOLO row stands as HED). Others a
#: profile runs (hed-int8, a quantised copy of HED) are in the tables, not competitors.
PAPER_METHODS = ("csm", "sm", "sobel", "canny", "hed")
#: "All three methods are effective when there are large gradients" (line 256) follows
#: "known methods based on the use of YOLO, Sobel and Canny operators".
KNOWN_METHODS = ("hed", "sobel", "canny")
#: "None of the three methods is effective" (line 109): Sobel, Canny and CSM, the three
#: of its Figures 5 and 6.
FIGURE_METHODS = ("csm", "sobel", "canny")


@dataclass(frozen=True)
class Check:
    """The outcome of one claim under one view: ``passed`` is None without data."""

    passed: bool | None
    numbers: str


@dataclass(frozen=True)
class Claim:
    """A claim of the paper, where it is made, how it is tested, and its check.

    ``cited`` holds ``(line, key phrase)`` pairs: the 1-based line of ``csm-paper.txt``
    and a phrase of that line that states the claim.
    """

    key: str
    text: str
    test: str
    cited: tuple[tuple[int, str], ...]
    check: Callable[..., Check]
    views: tuple[str, ...]
    kind: str = "claim"
    source: str = "results"  # or "optimizers": the check reads optimizers.json

    @property
    def lines(self) -> str:
        return ", ".join(str(line) for line, _ in self.cited)


def no_data(what: str) -> Check:
    return Check(None, f"no data: {what}")


def metric_column(view: str, name: str) -> str:
    """The column standing for ``name`` under ``view`` (tolerance metrics off the paper)."""
    if view != "paper" and name in ("precision", "recall", "f1"):
        return f"tol_{name}"
    return name


def check_view(view: str) -> None:
    if view not in TABLE_VIEWS:
        raise ValueError(f"Invalid view. Should be one of {list(TABLE_VIEWS)}. Got: {view!r}")


def first_labels(rows: pd.DataFrame) -> pd.DataFrame:
    """The rows of each of :data:`PAPER_METHODS`'s first label (a profile may list a
    method twice)."""
    rows = rows[rows["method"].isin(PAPER_METHODS)]
    first = rows.drop_duplicates("method").set_index("method")["label"]
    return rows[rows["label"] == rows["method"].map(first)]


def select_rows(table: pd.DataFrame, view: str, **select) -> pd.DataFrame:
    """The clean rows standing for ``view``."""
    check_view(view)
    protocol = "tuned" if view == "tuned" else "default"
    rows = clean_rows(table, protocol=protocol, only_first_seed=view == "paper", **select)
    return first_labels(rows)


def condition_rows(table: pd.DataFrame, view: str) -> pd.DataFrame:
    """Every row of the view's protocol, clean and degraded, each scene once."""
    check_view(view)
    protocol = "tuned" if view == "tuned" else "default"
    rows = table[table["protocol"] == protocol]
    if view == "paper":
        rows = rows[rows["seed"] == first_seed(table[table["protocol"] == "default"])]
    rows = rows.assign(degradation=rows["degradation"].mask(is_clean(rows), "none"))
    return first_labels(rows.drop_duplicates(subset=[*SCENE_KEYS, "label"], keep="first"))


def strongest_level(rows: pd.DataFrame, degradation: str) -> tuple[pd.DataFrame, float]:
    """The rows of ``degradation`` at its highest level, and that level."""
    rows = rows[rows["degradation"] == degradation]
    if rows.empty:
        return rows, float("nan")
    level = float(rows["level"].max())
    return rows[rows["level"] == level], level


def by_method(rows: pd.DataFrame, column: str, index=None):
    """Mean of ``column`` per method (Series), or per ``index`` x method (DataFrame)."""
    if column not in rows.columns or rows.empty:
        return None
    if index is None:
        return rows.groupby("method", sort=False)[column].mean()
    return rows.pivot_table(
        index=index, columns="method", values=column, aggfunc="mean", sort=False
    )


def fmt_values(values) -> str:
    return ", ".join(f"{k} {v:.3g}" for k, v in values.items())


def rank_of(values: pd.Series, method: str) -> int:
    """1 + the number of methods scoring strictly higher than ``method``."""
    return 1 + int((values.drop(method) > values[method]).sum())


def shape_table(table, view, name, need, *, others=False):
    """Per-shape means of metric ``name`` for Table 1's shapes; None if incomplete (or,
    with ``others``, if there is no method beside ``need``'s to compare with)."""
    rows = select_rows(table, view, groups=["shapes"], shapes=PAPER_SHAPES)
    col = metric_column(view, name)
    wide = by_method(rows, col, index="shape")
    if wide is None:
        return None, f"{col} on the shapes"
    missing = [m for m in need if m not in wide.columns]
    absent = [s for s in PAPER_SHAPES if s not in wide.index]
    if missing or absent:
        return None, f"{col} of {', '.join(missing + absent)}"
    if others and wide.shape[1] < 2:
        return None, "only one method"
    return wide.loc[list(PAPER_SHAPES)], col


def per_shape_numbers(wide, col) -> str:
    shapes = "; ".join(f"{shape}: {fmt_values(wide.loc[shape].dropna())}" for shape in wide.index)
    return f"{shapes} ({col})"
