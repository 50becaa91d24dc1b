"""The claims checklist: each claim of the paper as a check that passes or fails.

A claim is a small pure function ``check(table, *, view) -> Check`` over a results table
(the layout of ``results.csv``); it finds the methods by their registry name (column
``method``; the first label of each method when a profile lists one twice). ``view``
says which rows and which metrics stand for the paper's quantities:

``paper``
    default parameters, clean scene, first evaluation seed, pixel-exact metrics
    (the paper's protocol for Table 1);
``seeds``
    default parameters, clean scenes, every evaluation seed, 1-px tolerance metrics;
``tuned``
    thresholds tuned on the tuning seeds, clean scenes, every evaluation seed,
    1-px tolerance metrics.

A check without the data it needs (a missing group, method or column) returns
``passed=None`` ("no data") instead of failing. :func:`evaluate_claims` runs every claim
under each of its views, and also on the paper's own Table 1 where the claim is about
Table 1, so the checklist shows whether the paper's numbers support the paper's words.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from .paper import PAPER_SHAPES, paper_as_results
from .tables import clean_rows

__all__ = ["CLAIMS", "VIEWS", "Check", "Claim", "evaluate_claims"]

VIEWS = {
    "paper": "paper: default parameters, pixel-exact, clean, first seed",
    "seeds": "default parameters, 1-px tolerance, clean, mean over seeds",
    "tuned": "tuned thresholds, 1-px tolerance, clean, mean over seeds",
}

#: "About as fast": within this factor either way.
SPEED_FACTOR = 2.0
CANNY_PRECISION_MAX = 0.01
MATLAB_DEFAULT_PRECISION_MAX = 0.05
MATLAB_TUNED_PRECISION_MIN = 0.5


@dataclass(frozen=True)
class Check:
    """The outcome of one claim under one view: ``passed`` is None without data."""

    passed: bool | None
    numbers: str


@dataclass(frozen=True)
class Claim:
    """A claim of the paper, where it is made, and its check."""

    key: str
    text: str
    where: str
    check: Callable[..., Check]
    views: tuple[str, ...]
    protocol: str = ""  # overrides the view's description (cross-protocol claims)


def _no_data(what: str) -> Check:
    return Check(None, f"no data: {what}")


def _metric(view: str, name: str) -> str:
    """The column standing for ``name`` under ``view`` (tolerance metrics off the paper)."""
    if view != "paper" and name in ("precision", "recall", "f1"):
        return f"tol_{name}"
    return name


def _rows(table: pd.DataFrame, view: str, **select) -> pd.DataFrame:
    if view not in VIEWS:
        raise ValueError(f"Invalid view. Should be one of {sorted(VIEWS)}. Got: {view!r}")
    protocol = "tuned" if view == "tuned" else "default"
    rows = clean_rows(table, protocol=protocol, only_first_seed=view == "paper", **select)
    first_label = rows.drop_duplicates("method").set_index("method")["label"]
    return rows[rows["label"] == rows["method"].map(first_label)]


def _by_method(rows: pd.DataFrame, column: str, index: str | None = None):
    """Mean of ``column`` per method (Series), or per ``index`` x method (DataFrame)."""
    if column not in rows.columns or rows.empty:
        return None
    if index is None:
        return rows.groupby("method", sort=False)[column].mean()
    return rows.pivot_table(
        index=index, columns="method", values=column, aggfunc="mean", sort=False
    )


def _fmt(values) -> str:
    return ", ".join(f"{k} {v:.3g}" for k, v in values.items())


def _shape_table(table, view, name, need):
    """Per-shape means of metric ``name`` for Table 1's shapes; None if incomplete."""
    rows = _rows(table, view, groups=["shapes"], shapes=PAPER_SHAPES)
    col = _metric(view, name)
    wide = _by_method(rows, col, index="shape")
    if wide is None:
        return None, f"no {col} on the shapes"
    missing = [m for m in need if m not in wide.columns]
    absent = [s for s in PAPER_SHAPES if s not in wide.index]
    if missing or absent:
        return None, f"{col} of {', '.join(missing + absent)}"
    shapes = list(PAPER_SHAPES)
    return wide.loc[shapes], col


def _per_shape_numbers(wide, col) -> str:
    return "; ".join(f"{shape}: {_fmt(wide.loc[shape].dropna())}" for shape in wide.index) + (
        f" ({col})"
    )


def sobel_highest_f1(table: pd.DataFrame, *, view: str) -> Check:
    """Sobel's F1 is above every other method's on each of the three shapes."""
    wide, col = _shape_table(table, view, "f1", ["sobel"])
    if wide is None:
        return _no_data(col)
    if wide.shape[1] < 2:
        return _no_data("only one method")
    others = wide.drop(columns="sobel").max(axis=1)
    return Check(bool((wide["sobel"] > others).all()), _per_shape_numbers(wide, col))


def canny_precision_low(table: pd.DataFrame, *, view: str) -> Check:
    """Canny's precision is below 0.01 on each of the three shapes."""
    wide, col = _shape_table(table, view, "precision", ["canny"])
    if wide is None:
        return _no_data(col)
    numbers = "; ".join(f"{s} {v:.3g}" for s, v in wide["canny"].items()) + f" ({col})"
    return Check(bool((wide["canny"] < CANNY_PRECISION_MAX).all()), numbers)


def csm_f1_between(table: pd.DataFrame, *, view: str) -> Check:
    """Canny's F1 < CSM's F1 < Sobel's F1 on each of the three shapes."""
    wide, col = _shape_table(table, view, "f1", ["csm", "sobel", "canny"])
    if wide is None:
        return _no_data(col)
    ok = (wide["canny"] < wide["csm"]) & (wide["csm"] < wide["sobel"])
    return Check(bool(ok.all()), _per_shape_numbers(wide[["canny", "csm", "sobel"]], col))


def _clean_scene_means(table, view, column):
    rows = _rows(table, view)
    rows = rows[rows["sweep"] == "none"]
    return _by_method(rows, column)


def csm_highest_cosine(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's cosine similarity to the image, averaged over the clean scenes, is the highest."""
    means = _clean_scene_means(table, view, "cosine")
    if means is None or "csm" not in means.index or len(means) < 2:
        return _no_data("cosine of CSM and another method")
    others = means.drop("csm").max()
    return Check(bool(means["csm"] > others), _fmt(means) + " (cosine)")


def csm_jaccard_below_sobel(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's Jaccard similarity with the reference edges is below Sobel's."""
    means = _clean_scene_means(table, view, "jaccard")
    if means is None or not {"csm", "sobel"} <= set(means.index):
        return _no_data("jaccard of CSM and Sobel")
    return Check(bool(means["csm"] < means["sobel"]), _fmt(means) + " (jaccard)")


def csm_about_as_fast_as_sobel(table: pd.DataFrame, *, view: str) -> Check:
    """Median time of CSM within a factor 2 of Sobel's (either way)."""
    rows = _rows(table, view)
    times = rows.groupby("method", sort=False)["time_s"].median() if "time_s" in rows else None
    if times is None or not {"csm", "sobel"} <= set(times.index) or times["sobel"] <= 0:
        return _no_data("time_s of CSM and Sobel")
    ratio = float(times["csm"] / times["sobel"])
    ok = 1 / SPEED_FACTOR <= ratio <= SPEED_FACTOR
    return Check(
        ok,
        f"median time csm {times['csm']:.3g} s, sobel {times['sobel']:.3g} s, "
        f"ratio {ratio:.2f} (about = within x{SPEED_FACTOR:g})",
    )


def _csm_f1(rows, col):
    rows = rows[rows["method"] == "csm"]
    return None if rows.empty or col not in rows else rows.groupby("sweep_value")[col].mean()


def csm_horizontal_vertical(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's F1 at rotation 0 and on the staircase/door exceeds its F1 at 45 degrees."""
    col = _metric(view, "f1")
    rot = _rows(table, view, groups=["orientation"])
    by_angle = _csm_f1(rot[rot["sweep"] == "rotation"], col)
    nav = _rows(table, view, groups=["navigation"], shapes=["staircase", "door"])
    nav = nav[nav["method"] == "csm"]
    if by_angle is None or not {0.0, 45.0} <= set(by_angle.index) or nav.empty:
        return _no_data("CSM at rotation 0 and 45 and on staircase/door")
    at0, at45, on_nav = by_angle[0.0], by_angle[45.0], float(nav[col].mean())
    ok = at0 > at45 and on_nav > at45
    return Check(
        bool(ok),
        f"CSM {col}: rotation 0 {at0:.3g}, rotation 45 {at45:.3g}, staircase/door {on_nav:.3g}",
    )


def csm_beats_sobel_staircase(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's F1 on the clean staircase exceeds Sobel's."""
    col = _metric(view, "f1")
    means = _by_method(_rows(table, view, groups=["navigation"], shapes=["staircase"]), col)
    if means is None or not {"csm", "sobel"} <= set(means.index):
        return _no_data("staircase scores of CSM and Sobel")
    return Check(bool(means["csm"] > means["sobel"]), _fmt(means) + f" ({col})")


def canny_matlab_thresholds(table: pd.DataFrame, *, view: str = "tuned") -> Check:
    """Default Canny pixel precision < 0.05 but tuned Canny tolerance precision > 0.5.

    The hypothesis: Canny's low precision in Table 1 comes from MATLAB's automatic
    thresholds, not from Canny. Clean shapes, mean over every evaluation seed.
    """
    shapes = {"groups": ["shapes"], "shapes": PAPER_SHAPES}
    default = clean_rows(table, protocol="default", **shapes)
    tuned = clean_rows(table, protocol="tuned", **shapes)
    default, tuned = default[default["method"] == "canny"], tuned[tuned["method"] == "canny"]
    if default.empty or tuned.empty or "tol_precision" not in tuned:
        return _no_data("Canny under both protocols")
    p_default, p_tuned = float(default["precision"].mean()), float(tuned["tol_precision"].mean())
    ok = p_default < MATLAB_DEFAULT_PRECISION_MAX and p_tuned > MATLAB_TUNED_PRECISION_MIN
    return Check(bool(ok), f"default precision {p_default:.3g}, tuned tol_precision {p_tuned:.3g}")


CLAIMS: tuple[Claim, ...] = (
    Claim(
        "sobel_highest_f1",
        "Sobel has the highest F1 on all three shapes",
        "Table 1",
        sobel_highest_f1,
        ("paper", "seeds", "tuned"),
    ),
    Claim(
        "canny_precision_low",
        f"Canny's precision is below {CANNY_PRECISION_MAX:g}",
        "Table 1",
        canny_precision_low,
        ("paper", "seeds", "tuned"),
    ),
    Claim(
        "csm_f1_between",
        "CSM's F1 lies between Canny's and Sobel's on all three shapes",
        'Table 1; section 6 ("approximately the same accuracy")',
        csm_f1_between,
        ("paper", "seeds", "tuned"),
    ),
    Claim(
        "csm_highest_cosine",
        "CSM has the highest cosine similarity to the original image",
        "Figures 10-11, section 6",
        csm_highest_cosine,
        ("paper", "seeds"),
    ),
    Claim(
        "csm_jaccard_below_sobel",
        "CSM's Jaccard similarity with the reference edges is lower than Sobel's",
        "Figure 10, section 6",
        csm_jaccard_below_sobel,
        ("paper", "seeds"),
    ),
    Claim(
        "csm_about_as_fast_as_sobel",
        f"CSM is about as fast as Sobel (within a factor {SPEED_FACTOR:g})",
        "Table 1, Time (s)",
        csm_about_as_fast_as_sobel,
        ("paper", "seeds"),
    ),
    Claim(
        "csm_horizontal_vertical",
        "CSM is recommended for horizontal/vertical structures: its F1 at rotation 0 and "
        "on staircase/door exceeds its F1 at 45 degrees",
        "Recommendations; section 7",
        csm_horizontal_vertical,
        ("paper", "seeds"),
    ),
    Claim(
        "csm_beats_sobel_staircase",
        "CSM beats Sobel on the staircase",
        "Recommendations; abstract (steps)",
        csm_beats_sobel_staircase,
        ("paper", "seeds"),
    ),
    Claim(
        "canny_matlab_thresholds",
        "Canny's low precision is explained by MATLAB's automatic thresholds: default "
        f"Canny precision < {MATLAB_DEFAULT_PRECISION_MAX:g} but tuned Canny tolerance "
        f"precision > {MATLAB_TUNED_PRECISION_MIN:g}",
        "our hypothesis about Table 1 (not the paper's)",
        canny_matlab_thresholds,
        ("tuned",),
        protocol="default (pixel) vs tuned (1 px), mean over seeds",
    ),
)


def _verdict(passed: bool | None, yes: str, no: str) -> str:
    return "no data" if passed is None else (yes if passed else no)


def evaluate_claims(table: pd.DataFrame, *, claims=CLAIMS, paper=None) -> pd.DataFrame:
    """Every claim under each of its views, with the verdict on the paper's Table 1.

    Parameters
    ----------
    table : pandas.DataFrame
        A results table.
    claims : sequence of Claim
        The claims to check (default :data:`CLAIMS`).
    paper : pandas.DataFrame, optional
        Table 1 as returned by :func:`reports.paper.paper_as_results` (default: the
        shipped one).

    Returns
    -------
    pandas.DataFrame
        Columns ``key, claim, where, protocol, numbers, result, passed, paper_table``.
        ``result`` is "reproduced", "not reproduced" or "no data"; ``paper_table`` says
        whether the paper's own Table 1 passes the same check ("holds", "fails" or
        "n/a" when Table 1 lacks the data).
    """
    paper = paper_as_results() if paper is None else paper
    out = []
    for claim in claims:
        on_paper = claim.check(paper, view="paper") if "paper" in claim.views else None
        for view in claim.views:
            check = claim.check(table, view=view)
            out.append(
                {
                    "key": claim.key,
                    "claim": claim.text,
                    "where": claim.where,
                    "protocol": claim.protocol or VIEWS[view],
                    "numbers": check.numbers,
                    "result": _verdict(check.passed, "reproduced", "not reproduced"),
                    "passed": np.nan if check.passed is None else check.passed,
                    "paper_table": "n/a"
                    if on_paper is None or on_paper.passed is None
                    else _verdict(on_paper.passed, "holds", "fails"),
                }
            )
    return pd.DataFrame(out)
