"""The claims checklist: one row per claim of the paper, each tested on our results.

Every claim is stated in our words, with the lines of ``csm-paper.txt`` where the paper
makes it and a key phrase of each line (a test in ``tests_shared/`` checks that every
cited line holds its phrase), and with the test that decides it, thresholds included.

A check is a small pure function. Those over the results table (the layout of
``results.csv``) are ``check(table, *, view) -> Check``; they find the methods by their
registry name (column ``method``; the first label of each method when a profile lists
one twice). ``view`` says which rows and which metrics stand for the paper's quantities:

``paper``
    default parameters, clean scene, first evaluation seed, pixel-exact metrics
    (the paper's protocol for Table 1);
``default``
    default parameters, clean scenes, every evaluation seed, 1-px tolerance metrics;
``tuned``
    parameters tuned on the tuning seeds, clean scenes, every evaluation seed, 1-px
    tolerance metrics;
``both``
    default against tuned (claims about what tuning changes), 1-px tolerance;
``optimizers``
    the optimiser comparison, ``optimizers.json`` (:mod:`benchmarks.optimizer_comparison`
    writes it): ``records``, one per generation (the initial population is generation
    0) of each run, ``{"optimizer", "fitness", "evaluations", "best"}``, and
    ``final[fitness][optimizer]`` with ``elapsed_s``, ``evaluations``, ``cosine`` (of the
    optimum's maps with the images), ``default_cosine`` (of CSM's default setting) and
    ``scores["reference"]`` (the optimum's precision, recall and F1 against the Canny
    reference). The genetic algorithm's claims read the GA run with the paper's fitness;
    their checks are ``check(optimizers, *, view)``.

A check without the data it needs (a missing group, method, column or file) returns
``passed=None`` ("no data") instead of failing. :func:`evaluate_claims` runs every claim
under each of its views and gives one verdict per claim over the views with data:
"reproduced" (under every one), "partly reproduced" (under some), "not reproduced"
(under none) or "no data". It also applies each check to the paper's own Table 1 where
the claim can be read there. Rows of kind "observation" are facts of Table 1 (or our
hypotheses about it) that the paper's text does not state; :func:`tally` leaves them out.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd

from benchmarks.metrics.flood import FLOODED_GROUND, unflooded
from benchmarks.metrics.parts import FOUND_FRACTION

from .paper import PAPER_SHAPES, paper_as_results
from .tables import SCENE_KEYS, clean_rows, first_seed

__all__ = ["CLAIMS", "KINDS", "VERDICTS", "VIEWS", "Check", "Claim", "evaluate_claims", "tally"]

VIEWS = {
    "paper": "the paper's protocol (default parameters, pixel-exact, clean, first seed)",
    "default": "default parameters, 1-px tolerance, clean, mean over seeds",
    "tuned": "tuned parameters, 1-px tolerance, clean, mean over seeds",
    "both": "default against tuned parameters, 1-px tolerance, clean, mean over seeds",
    "optimizers": "the optimiser comparison (optimizers.json)",
}
_TABLE_VIEWS = ("paper", "default", "tuned")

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
#: tests/test_one_sided.py recomputes it, so this text cannot go stale.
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


def _no_data(what: str) -> Check:
    return Check(None, f"no data: {what}")


def _metric(view: str, name: str) -> str:
    """The column standing for ``name`` under ``view`` (tolerance metrics off the paper)."""
    if view != "paper" and name in ("precision", "recall", "f1"):
        return f"tol_{name}"
    return name


def _check_view(view: str) -> None:
    if view not in _TABLE_VIEWS:
        raise ValueError(f"Invalid view. Should be one of {list(_TABLE_VIEWS)}. Got: {view!r}")


def _first_labels(rows: pd.DataFrame) -> pd.DataFrame:
    """The rows of each of :data:`PAPER_METHODS`'s first label (a profile may list a
    method twice)."""
    rows = rows[rows["method"].isin(PAPER_METHODS)]
    first = rows.drop_duplicates("method").set_index("method")["label"]
    return rows[rows["label"] == rows["method"].map(first)]


def _rows(table: pd.DataFrame, view: str, **select) -> pd.DataFrame:
    """The clean rows standing for ``view``."""
    _check_view(view)
    protocol = "tuned" if view == "tuned" else "default"
    rows = clean_rows(table, protocol=protocol, only_first_seed=view == "paper", **select)
    return _first_labels(rows)


def _condition_rows(table: pd.DataFrame, view: str) -> pd.DataFrame:
    """Every row of the view's protocol, clean and degraded, each scene once."""
    _check_view(view)
    protocol = "tuned" if view == "tuned" else "default"
    rows = table[table["protocol"] == protocol]
    if view == "paper":
        rows = rows[rows["seed"] == first_seed(table[table["protocol"] == "default"])]
    rows = rows.assign(degradation=rows["degradation"].where(rows["level"] != 0, "none"))
    return _first_labels(rows.drop_duplicates(subset=[*SCENE_KEYS, "label"], keep="first"))


def _strongest(rows: pd.DataFrame, degradation: str) -> tuple[pd.DataFrame, float]:
    """The rows of ``degradation`` at its highest level, and that level."""
    rows = rows[rows["degradation"] == degradation]
    if rows.empty:
        return rows, float("nan")
    level = float(rows["level"].max())
    return rows[rows["level"] == level], level


def _by_method(rows: pd.DataFrame, column: str, index=None):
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


def _rank(values: pd.Series, method: str) -> int:
    """1 + the number of methods scoring strictly higher than ``method``."""
    return 1 + int((values.drop(method) > values[method]).sum())


def _shape_table(table, view, name, need):
    """Per-shape means of metric ``name`` for Table 1's shapes; None if incomplete."""
    rows = _rows(table, view, groups=["shapes"], shapes=PAPER_SHAPES)
    col = _metric(view, name)
    wide = _by_method(rows, col, index="shape")
    if wide is None:
        return None, f"{col} on the shapes"
    missing = [m for m in need if m not in wide.columns]
    absent = [s for s in PAPER_SHAPES if s not in wide.index]
    if missing or absent:
        return None, f"{col} of {', '.join(missing + absent)}"
    return wide.loc[list(PAPER_SHAPES)], col


def _per_shape_numbers(wide, col) -> str:
    shapes = "; ".join(f"{shape}: {_fmt(wide.loc[shape].dropna())}" for shape in wide.index)
    return f"{shapes} ({col})"


# ------------------------------------------------------------ similarity to the image


def highest_cosine_steps(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's cosine to the image is the highest on the staircase; the chance level beside."""
    rows = _rows(table, view, **STAIRCASE)
    cosine = _by_method(rows, "cosine")
    if cosine is None or "csm" not in cosine.index or len(cosine) < 2:
        return _no_data("cosine of CSM and another method on the staircase")
    numbers = f"cosine: {_fmt(cosine)}"
    excess = _by_method(rows, "cosine_excess")
    if excess is not None:
        numbers += (
            f"; as many pixels at random: {_fmt(cosine - excess)}; above that: {_fmt(excess)}"
            f" (highest above chance: {excess.idxmax()})"
        )
    return Check(bool(cosine["csm"] > cosine.drop("csm").max()), numbers)


def jaccard_below_sobel(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's Jaccard with the reference edges is below Sobel's on the staircase."""
    means = _by_method(_rows(table, view, **STAIRCASE), "jaccard")
    if means is None or not {"csm", "sobel"} <= set(means.index):
        return _no_data("jaccard of CSM and Sobel on the staircase")
    return Check(bool(means["csm"] < means["sobel"]), f"jaccard: {_fmt(means)}")


def cross_jaccard_csm_sobel(table: pd.DataFrame, *, view: str) -> Check:
    """Of every pair of methods, CSM and Sobel have the highest mutual Jaccard."""
    rows = _rows(table, view, **STAIRCASE)
    columns = [c for c in rows.columns if c.startswith(CROSS_JACCARD)]
    labels = dict(zip(rows["label"], rows["method"], strict=False))
    pairs = {}
    for column in columns:
        other = labels.get(column[len(CROSS_JACCARD) :])
        means = _by_method(rows, column)
        for method, value in [] if other is None else means.items():
            if method != other and np.isfinite(value):
                pairs.setdefault(tuple(sorted((method, other))), []).append(value)
    if ("csm", "sobel") not in pairs or len(pairs) < 2:
        return _no_data(
            f"Jaccard between the methods' maps on the staircase ({CROSS_JACCARD}<label> columns)"
        )
    means = pd.Series({f"{a}-{b}": float(np.mean(v)) for (a, b), v in pairs.items()})
    return Check(bool(means.idxmax() == "csm-sobel"), f"cross-Jaccard: {_fmt(means)}")


# ------------------------------------------------------------------------ accuracy


def comparable_accuracy(table: pd.DataFrame, *, view: str) -> Check:
    """On each shape, CSM's F1 is within the band of the median of the others' F1."""
    wide, col = _shape_table(table, view, "f1", ["csm"])
    if wide is None:
        return _no_data(col)
    if wide.shape[1] < 2:
        return _no_data("only one method")
    median = wide.drop(columns="csm").median(axis=1)
    delta = wide["csm"] - median
    numbers = "; ".join(
        f"{s}: csm {wide.loc[s, 'csm']:.3g}, median of the others {median[s]:.3g}, "
        f"\u0394 {delta[s]:+.3f}"
        for s in wide.index
    )
    return Check(bool((delta.abs() <= SAME_ACCURACY_BAND).all()), f"{numbers} ({col})")


def no_single_best(table: pd.DataFrame, *, view: str) -> Check:
    """No method is among the best on every scene and condition of the view that it ran."""
    wide = _condition_table(table, view)
    if wide is None or wide.shape[1] < 2 or len(wide) < 2:
        return _no_data("two methods on two scenes or conditions")
    best, ran = wide.eq(wide.max(axis=1), axis=0), wide.notna()
    everywhere = [m for m in wide.columns if best[m][ran[m]].all()]
    share = (best.sum() / ran.sum()).sort_values(ascending=False)
    numbers = f"{len(wide)} scenes and conditions; best on a share of those it ran: {_fmt(share)}"
    return Check(not everywhere, numbers + f" ({_metric(view, 'f1')})")


def csm_sometimes_best(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's F1 is strictly above every other method's on at least one scene or condition."""
    wide = _condition_table(table, view)
    if wide is None or "csm" not in wide.columns or wide.shape[1] < 2:
        return _no_data("CSM and another method on the same scenes")
    ahead = wide["csm"] > wide.drop(columns="csm").max(axis=1)
    where = [" ".join(str(v) for v in key if v not in ("none", 0.0)) for key in wide.index[ahead]]
    numbers = f"CSM ahead on {int(ahead.sum())} of {len(wide)} scenes and conditions"
    if where:
        numbers += ": " + "; ".join(where[:6]) + ("; ..." if len(where) > 6 else "")
    return Check(bool(ahead.any()), numbers + f" ({_metric(view, 'f1')})")


def _condition_table(table, view):
    """Mean F1 per (scene, condition) x method over every row of the view's protocol.

    NaN where a method did not run; only the scenes and conditions that two methods ran.
    """
    rows = _condition_rows(table, view)
    index = ["group", "shape", "sweep_value", "degradation", "level"]
    wide = _by_method(rows, _metric(view, "f1"), index=index)
    return None if wide is None else wide[wide.notna().sum(axis=1) >= 2]


def large_gradients_effective(table: pd.DataFrame, *, view: str) -> Check:
    """HED (the paper's YOLO), Sobel and Canny each reach the high F1 on every clean shape."""
    need = list(KNOWN_METHODS)
    wide, col = _shape_table(table, view, "f1", need)
    if wide is None:
        return _no_data(col)
    worst = wide[[*need, *(["csm"] if "csm" in wide.columns else [])]].min()
    numbers = f"lowest over the shapes: {_fmt(worst)} ({col}; CSM beside, not tested)"
    return Check(bool((worst[need] >= HIGH_SCORE).all()), numbers)


def blur_defeats_all(table: pd.DataFrame, *, view: str) -> Check:
    """At the strongest blur of the profile, CSM's, Sobel's and Canny's F1 are below the
    effective band."""
    rows, level = _strongest(_condition_rows(table, view), "blur")
    rows = rows[rows["method"].isin(FIGURE_METHODS)]
    col = _metric(view, "f1")
    blurred = _by_method(rows, col)
    if blurred is None or set(blurred.index) != set(FIGURE_METHODS):
        return _no_data("CSM, Sobel and Canny on blurred scenes")
    clean = _by_method(_rows(table, view, groups=rows["group"].unique()), col)
    numbers = f"blur {level:g}: {_fmt(blurred)}"
    if clean is not None:
        numbers += f"; clean: {_fmt(clean)}"
    return Check(bool((blurred < INEFFECTIVE_F1).all()), f"{numbers} ({col})")


# ------------------------------------------------- horizontal and vertical structures


def horizontal_vertical(table: pd.DataFrame, *, view: str) -> Check:
    """CSM leads every other method on staircase/door, by more than at 45 deg rotation.

    An advantage is a lead: ranking better on staircase and door than on rotated shapes
    while still behind another method does not show it. The lead (or gap) at 45 deg is
    beside, so a lead that rotation does not shrink is told apart.
    """
    col = _metric(view, "f1")
    nav = _by_method(_rows(table, view, **NAVIGATION), col)
    rot = _rows(table, view, groups=["orientation"])
    rot = rot[(rot["sweep"] == "rotation") & (rot["sweep_value"] == ROTATED)]
    rotated = _by_method(rot, col)
    common = [] if nav is None or rotated is None else nav.index.intersection(rotated.index)
    if "csm" not in common or len(common) < 2:
        return _no_data(f"CSM and another method on staircase/door and at rotation {ROTATED:g}")
    nav, rotated = nav[common], rotated[common]  # ranks among the same methods
    ranks = {
        "staircase/door": (nav, _rank(nav, "csm")),
        "rotated": (rotated, _rank(rotated, "csm")),
    }
    margin = {k: float(s["csm"] - s.drop("csm").max()) for k, (s, _) in ranks.items()}
    (_, r_nav), (_, r_rot) = ranks.values()
    ok = r_nav == 1 and margin["staircase/door"] > margin["rotated"]
    numbers = "; ".join(
        f"{k}: CSM rank {r} of {len(s)}, margin {margin[k]:+.3f} ({_fmt(s)})"
        for k, (s, r) in ranks.items()
    )
    return Check(bool(ok), f"{numbers} ({col}; rotated = orientation group at {ROTATED:g} deg)")


def wearable_hv(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's recall of horizontal parts and of vertical parts of the street obstacles, each
    averaged over the conditions (clean and every degradation level), above every other
    method's; a map that floods the ground (:data:`FLOODED_GROUND`) finds no part."""
    if not {*ORIENTED_RECALL.values(), "ground_false_rate"} <= set(table.columns):
        return _no_data("obstacle scenes (part recall per orientation)")
    rows = _condition_rows(table, view)
    rows = rows[rows["part_recall"].notna()]
    flooded = rows["ground_false_rate"] > FLOODED_GROUND
    rows = rows.assign(
        **{c: unflooded(rows[c], rows["ground_false_rate"]) for c in ORIENTED_RECALL.values()}
    )
    means = {}
    for name, column in ORIENTED_RECALL.items():
        # Per condition over the obstacles and seeds, then over the conditions.
        per_condition = _by_method(rows, column, index=["degradation", "level"])
        means[name] = None if per_condition is None else per_condition.mean()
    if any(m is None or "csm" not in m.index or m.dropna().size < 2 for m in means.values()):
        return _no_data("CSM and another method on street obstacles")
    conditions = len(rows.drop_duplicates(["degradation", "level"]))
    obstacles = table["part_recall"].notna() if "part_recall" in table.columns else False
    tuned = bool((obstacles & (table["protocol"] == "tuned")).any())
    at = "" if view == "tuned" or tuned else " at default parameters, the only protocol run here"
    ok, numbers = True, []
    for name, values in means.items():
        values = values.dropna()
        best = values.drop("csm")
        ok = ok and bool(values["csm"] > best.max())
        numbers.append(
            f"{name} parts: CSM {values['csm']:.3f}, best other {best.idxmax()} "
            f"{best.max():.3f} ({_fmt(values)})"
        )
    return Check(
        ok,
        "; ".join(numbers) + f" (part recall{at}, mean over {conditions} conditions; "
        f"{int(flooded.sum())} of {len(rows)} maps flooded the ground, counted as finding none)",
    )


def stairs_reliable(table: pd.DataFrame, *, view: str) -> Check:
    """CSM finds most of what a thin detector can find of the clean staircase's contour:
    recall at least the high score times the one-sided cap."""
    col = _metric(view, "recall")
    means = _by_method(_rows(table, view, **STAIRCASE), col)
    if means is None or "csm" not in means.index:
        return _no_data("CSM on the staircase")
    bar = HIGH_SCORE * ONE_SIDED_RECALL["staircase"]
    numbers = f"{_fmt(means)}; bar {bar:.3g} ({col})"
    return Check(bool(means["csm"] >= bar), numbers)


# --------------------------------------------------------------------- CSM against SM


def csm_improves_on_sm(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's F1 beats SM's by the margin on most clean scenes."""
    col = _metric(view, "f1")
    wide = _by_method(_rows(table, view), col, index=["group", "shape", "sweep_value"])
    if wide is None or not {"csm", "sm"} <= set(wide.columns):
        return _no_data("CSM and SM on the same scenes")
    wide = wide[["csm", "sm"]].dropna()
    better = wide["csm"] - wide["sm"] >= SIGNIFICANT_MARGIN
    numbers = (
        f"CSM ahead by >= {SIGNIFICANT_MARGIN:g} on {int(better.sum())} of {len(wide)} clean "
        f"scenes; mean {wide['csm'].mean():.3g} against {wide['sm'].mean():.3g} ({col})"
    )
    return Check(bool(better.sum() > len(wide) / 2), numbers)


def sm_fails_complex(table: pd.DataFrame, *, view: str) -> Check:
    """SM's F1 on the triangle and the circle is below CSM's by the margin."""
    col = _metric(view, "f1")
    shapes = ["triangle", "circle"]
    rows = _rows(table, view, groups=["shapes"], shapes=shapes)
    wide = _by_method(rows, col, index="shape")
    if wide is None or not {"csm", "sm"} <= set(wide.columns) or len(wide) < len(shapes):
        return _no_data("CSM and SM on the triangle and the circle")
    ok = (wide["csm"] - wide["sm"] >= SIGNIFICANT_MARGIN).all()
    return Check(bool(ok), _per_shape_numbers(wide[["csm", "sm"]], col))


def sm_similar_on_stairs(table: pd.DataFrame, *, view: str) -> Check:
    """On the staircase, SM's F1 is within the band of the mean of Sobel's and Canny's."""
    col = _metric(view, "f1")
    means = _by_method(_rows(table, view, **STAIRCASE), col)
    if means is None or not {"sm", "sobel", "canny"} <= set(means.index):
        return _no_data("SM, Sobel and Canny on the staircase")
    others = float(means[["sobel", "canny"]].mean())
    delta = float(means["sm"] - others)
    numbers = f"SM {means['sm']:.3g}, mean of Sobel and Canny {others:.3g}, \u0394 {delta:+.3f}"
    return Check(abs(delta) <= SAME_ACCURACY_BAND, f"{numbers} ({col})")


def sm_filters_clutter(table: pd.DataFrame, *, view: str) -> Check:
    """On the noisiest staircase and door, SM's precision is above Sobel's and Canny's."""
    rows = _condition_rows(table, view)
    rows = rows[rows["group"].isin(NAVIGATION["groups"]) & rows["shape"].isin(NAVIGATION["shapes"])]
    rows, level = _strongest(rows, "gaussian_noise")
    col = _metric(view, "precision")
    means = _by_method(rows, col)
    if means is None or not {"sm", "sobel", "canny"} <= set(means.index):
        return _no_data("SM, Sobel and Canny on noisy staircase/door scenes")
    ok = means["sm"] > max(means["sobel"], means["canny"])
    return Check(bool(ok), f"noise sigma {level:g}: {_fmt(means)} ({col})")


# ------------------------------------------------------------------------ tuning


def _both_protocols(table: pd.DataFrame) -> pd.DataFrame | None:
    """Tol-F1 per scene, condition, seed and method under both protocols, where both ran."""
    if "tol_f1" not in table.columns or "protocol" not in table.columns:
        return None
    default = _first_labels(table[table["protocol"] == "default"])
    tuned = _first_labels(table[table["protocol"] == "tuned"])
    if default.empty or tuned.empty:
        return None
    keys = [*(k for k in SCENE_KEYS if k != "protocol"), "method"]
    both = default[[*keys, "tol_f1"]].merge(
        tuned[[*keys, "tol_f1"]], on=keys, suffixes=("_default", "_tuned")
    )
    return None if both.empty else both


def adjustable_advantage(table: pd.DataFrame, *, view: str = "both") -> Check:
    """Tuning gains CSM more tolerance F1 than any other method, over every scene and
    condition (clean and each degradation level) both protocols ran."""
    both = _both_protocols(table)
    if both is None:
        return _no_data("the same scenes under both protocols")
    gain = both.assign(gain=both["tol_f1_tuned"] - both["tol_f1_default"])
    gain = gain.groupby("method", sort=False)["gain"].mean()
    if "csm" not in gain.index or len(gain) < 2:
        return _no_data("CSM and another method under both protocols")
    ok = gain["csm"] > 0 and gain["csm"] > gain.drop("csm").max()
    cases = len(both.drop_duplicates([k for k in SCENE_KEYS if k != "protocol"]))
    return Check(bool(ok), f"tuned minus default tol_f1 over {cases} cases: {_fmt(gain)}")


def preadjusted_high(table: pd.DataFrame, *, view: str = "tuned") -> Check:
    """Tuned CSM reaches the high share of a thin detector's F1 ceiling on both the
    staircase and the door."""
    col = _metric(view, "f1")
    wide = _by_method(_rows(table, view, **NAVIGATION), col, index="shape")
    if wide is None or "csm" not in wide.columns or len(wide) < len(NAVIGATION["shapes"]):
        return _no_data("tuned CSM on the staircase and the door")
    bars = pd.Series({s: HIGH_SCORE * ONE_SIDED_F1[s] for s in wide.index})
    numbers = f"CSM: {_fmt(wide['csm'])}; bars: {_fmt(bars)} ({col})"
    return Check(bool((wide["csm"] >= bars).all()), numbers)


# ------------------------------------------------------------ the genetic algorithm


def _ga(optimizers) -> tuple[list[float], dict]:
    """The paper-fitness GA run: best fitness per generation, and its ``final`` entry.

    The entry's reference scores (``scores["reference"]``: precision, recall and F1
    against the Canny reference) are merged into it. Both are empty when absent.
    """
    if not isinstance(optimizers, dict):
        return [], {}
    best = [
        float(r["best"])
        for r in optimizers.get("records") or []
        if isinstance(r, dict)
        and (r.get("optimizer"), r.get("fitness")) == ("ga", "paper")
        and r.get("best") is not None
    ]
    final = ((optimizers.get("final") or {}).get("paper") or {}).get("ga")
    if not isinstance(final, dict):
        return best, {}
    reference = (final.get("scores") or {}).get("reference") or {}
    return best, {**final, **reference}


def ga_converges(optimizers, *, view: str = "optimizers") -> Check:
    """The GA's best fitness settles between generation 30 and 50."""
    best, _ = _ga(optimizers)
    if not best:
        return _no_data("GA records in optimizers.json")
    last = len(best) - 1  # generations after the initial population (generation 0)
    settled = next(g for g, b in enumerate(best) if b >= best[-1] - GA_CONVERGED_WITHIN)
    low, high = GA_GENERATIONS
    gains = [g for g in range(1, len(best)) if best[g] > best[g - 1]]
    numbers = (
        f"best fitness within {GA_CONVERGED_WITHIN:g} of its final {best[-1]:.4f} from "
        f"generation {settled} of {last}; last gain at generation "
        f"{gains[-1] if gains else 0}"
    )
    if last - settled < GA_PLATEAU:  # still improving near the end
        if last < high:
            return _no_data(f"the GA still improves at generation {last} ({numbers})")
        return Check(False, numbers + f"; still improving after generation {high}")
    return Check(low <= settled <= high, numbers)


def ga_closer_to_image(optimizers, *, view: str = "optimizers") -> Check:
    """The GA's optimum has a higher cosine to the image than where the search started
    (the best of its initial population); CSM's default setting beside."""
    _, final = _ga(optimizers)
    if final.get("cosine") is None or final.get("initial_cosine") is None:
        return _no_data("cosine and initial_cosine of the GA run in optimizers.json")
    cosine, initial = float(final["cosine"]), float(final["initial_cosine"])
    numbers = f"cosine at the optimum {cosine:.4g}, at the start {initial:.4g}"
    if final.get("default_cosine") is not None:
        numbers += f", of CSM's default setting {float(final['default_cosine']):.4g}"
    return Check(cosine > initial, numbers)


def ga_recall_high_f1_low(optimizers, *, view: str = "optimizers") -> Check:
    """At the GA's optimum, recall against the reference is high and F1 low."""
    _, final = _ga(optimizers)
    if "recall" not in final or "f1" not in final:
        return _no_data("recall and f1 of the GA optimum in optimizers.json")
    recall, f1 = float(final["recall"]), float(final["f1"])
    ok = recall >= GA_RECALL_HIGH and f1 <= GA_F1_LOW
    return Check(ok, f"recall {recall:.3g}, F1 {f1:.3g} against the reference edges")


def ga_takes_minutes(optimizers, *, view: str = "optimizers") -> Check:
    """Our GA run takes from a minute to 1.5 h, as the paper's does."""
    _, final = _ga(optimizers)
    if "elapsed_s" not in final:
        return _no_data("elapsed_s of the GA run in optimizers.json")
    seconds = float(final["elapsed_s"])
    low, high = GA_TIME_RANGE_S
    numbers = f"ours: {seconds:.3g} s"
    if final.get("evaluations"):
        numbers += f" for {int(final['evaluations'])} fitness evaluations"
    return Check(low <= seconds <= high, numbers + "; the paper: several minutes to 1.5 h")


# ------------------------------------------------- observations about Table 1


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


def canny_matlab_thresholds(table: pd.DataFrame, *, view: str = "both") -> Check:
    """Default Canny pixel precision < 0.05 but tuned Canny tolerance precision > 0.5."""
    shapes = {"groups": ["shapes"], "shapes": PAPER_SHAPES}
    default = clean_rows(table, protocol="default", **shapes)
    tuned = clean_rows(table, protocol="tuned", **shapes)
    default, tuned = default[default["method"] == "canny"], tuned[tuned["method"] == "canny"]
    if default.empty or tuned.empty or "tol_precision" not in tuned:
        return _no_data("Canny under both protocols")
    p_default, p_tuned = float(default["precision"].mean()), float(tuned["tol_precision"].mean())
    ok = p_default < MATLAB_DEFAULT_PRECISION_MAX and p_tuned > MATLAB_TUNED_PRECISION_MIN
    return Check(bool(ok), f"default precision {p_default:.3g}, tuned tol_precision {p_tuned:.3g}")


_ALL = _TABLE_VIEWS

CLAIMS: tuple[Claim, ...] = (
    Claim(
        "highest_cosine_steps",
        "CSM's contours of the steps are the most similar to the image: the highest cosine "
        "(smallest angle) of the methods",
        "cosine of CSM above every other method's on the staircase; the cosine of as many "
        "pixels placed at random, and the excess over it, beside",
        (
            (13, "highest similarity of contours to the original image of steps"),
            (202, "closest to the contours of the original image by the cosine criterion"),
            (204, "most similar matrices of contours to the original image"),
        ),
        highest_cosine_steps,
        _ALL,
    ),
    Claim(
        "jaccard_below_sobel",
        "CSM's Jaccard similarity with the reference edges is lower than Sobel's",
        "jaccard of CSM below Sobel's on the staircase (reference: the true contour; the "
        "paper's: Canny's edges)",
        ((202, "lower than that of the Sobel method"),),
        jaccard_below_sobel,
        _ALL,
    ),
    Claim(
        "cross_jaccard_csm_sobel",
        "The Jaccard similarity between CSM's and Sobel's contours is the highest between "
        "any two methods",
        "pixel-exact Jaccard of each pair of methods' maps on the clean staircase (default "
        "parameters, first evaluation seed: the maps the run saves); CSM-Sobel the highest",
        ((202, "cross Jaccard similarity of the combined method with the Sobel method"),),
        cross_jaccard_csm_sobel,
        ("paper",),
    ),
    Claim(
        "comparable_accuracy",
        "CSM's accuracy on the rectangle, triangle and circle is about the same as the other "
        "methods'",
        f"on each shape, |F1 of CSM - median F1 of the other methods| <= {SAME_ACCURACY_BAND:g}",
        (
            (13, "comparable to the accuracy of such methods"),
            (210, "approximately the same accuracy as other methods"),
            (264, "close in quality of results to other methods"),
        ),
        comparable_accuracy,
        _ALL,
    ),
    Claim(
        "horizontal_vertical",
        "CSM has its advantage where objects are made of horizontal and vertical elements",
        f"CSM's F1 on staircase and door above every other method's, and its lead there "
        f"larger than its margin (lead or gap) on the rectangle rotated {ROTATED:g} deg",
        (
            (109, "detects vertically and horizontally oriented objects well"),
            (264, "horizontally and vertically oriented elements"),
        ),
        horizontal_vertical,
        _ALL,
    ),
    Claim(
        "wearable_hv",
        "CSM is the method to use for obstacles made mainly of horizontal and vertical "
        "elements, as a blind person's wearable camera sees them in a city",
        "on the street obstacles (stairs, curb, pole, bollard, door, pillar; the profile's "
        "obstacle groups), CSM's part recall on the parts that run horizontally in the "
        "image (nosings, curb edges, bases) and on those that run vertically (sides, door "
        "leaves), each the mean over the conditions (clean and every body-camera "
        "degradation level; each condition the mean over obstacles and seeds), above every "
        f"other method's; a part is found when at least {FOUND_FRACTION:g} of its contour "
        "pixels are matched within the profile's max_dist, and by no map that takes more "
        f"than {FLOODED_GROUND:g} of the walkable ground for contour (it marks everything). "
        "A method listed under several labels stands by its first in the profile (sobel: "
        "the thinned one, MATLAB's default; sobel-nothinning is not a competitor)",
        (
            (264, "This is important for navigation of BVIPs in an urban environment"),
            (94, "The presence of clear horizontal contour lines is the basis"),
            (73, "the most important objects are stairs in buildings, vertical elements"),
        ),
        wearable_hv,
        ("default", "tuned"),
    ),
    Claim(
        "stairs_reliable",
        "In simple conditions CSM reliably finds the horizontal and vertical elements of stairs",
        f"CSM's recall on the clean staircase >= {HIGH_SCORE:g} x "
        f"{ONE_SIDED_RECALL['staircase']:g}, the most a 1-px detector can reach there under "
        "the default (inner4) truth, which holds both sides of every step",
        ((79, "reliably detects horizontal and vertical elements of stairs"),),
        stairs_reliable,
        _ALL,
    ),
    Claim(
        "csm_improves_on_sm",
        "CSM, as a rule, significantly improves on the plain submatrix method (SM)",
        f"CSM's F1 at least {SIGNIFICANT_MARGIN:g} above SM's on most clean scenes",
        ((103, "significantly improves the result"),),
        csm_improves_on_sm,
        _ALL,
    ),
    Claim(
        "sm_fails_complex",
        "SM, unlike CSM, cannot find the contours of objects of complex shape",
        f"SM's F1 at least {SIGNIFICANT_MARGIN:g} below CSM's on the triangle and the circle",
        (
            (77, "Qualitative determination of the entire contour of an object of complex"),
            (105, "not being able to determine the contours of objects of complex shape"),
        ),
        sm_fails_complex,
        _ALL,
    ),
    Claim(
        "sm_similar_on_stairs",
        "On stairs, SM and the Sobel and Canny methods give results of similar quality",
        f"on the staircase, |F1 of SM - mean F1 of Sobel and Canny| <= "
        f"{SAME_ACCURACY_BAND:g}; SM at the profile's setting, not the paper's 200x5, a "
        "block as tall as most of our frames",
        ((103, "give similar results in the quality of contour detection"),),
        sm_similar_on_stairs,
        _ALL,
    ),
    Claim(
        "sm_filters_clutter",
        "SM filters out image elements other than the object's contour, where other methods "
        "keep them",
        "SM's precision above Sobel's and Canny's on staircase and door at the strongest "
        "noise (the scenes hold no clutter; noise stands for it)",
        ((105, "filtering properties"),),
        sm_filters_clutter,
        _ALL,
    ),
    Claim(
        "blur_defeats_all",
        "Without clear contours (blurred images) no method is effective",
        f"the F1 of CSM, Sobel and Canny (the three methods of the paper's Figures 5 and 6) "
        f"below {INEFFECTIVE_F1:g} at the strongest blur of the profile, with 1-px tolerance "
        "(pixel-exact, even clean Sobel scores about that)",
        (
            (109, "none of the three methods is effective"),
            (258, "For blurred images, the problem of qualitatively determining contours"),
        ),
        blur_defeats_all,
        ("default", "tuned"),
    ),
    Claim(
        "large_gradients_effective",
        "All three known methods (YOLO, Sobel, Canny) are effective where intensity gradients "
        "are large",
        f"F1 of HED (our YOLO), Sobel and Canny >= {HIGH_SCORE:g} on each clean shape (steps "
        "of fixed, large contrast); the line follows the paper's naming of YOLO, Sobel and "
        "Canny as the known methods",
        ((256, "All three methods are effective when there are large gradients"),),
        large_gradients_effective,
        _ALL,
    ),
    Claim(
        "no_single_best",
        "No one method is the best choice in all conditions",
        "no method has the highest F1 on every scene and condition (clean and degraded)",
        ((210, "not possible to unambiguously choose any one method"),),
        no_single_best,
        _ALL,
    ),
    Claim(
        "csm_sometimes_best",
        "In some situations CSM is more effective than the other methods",
        "CSM's F1 above every other method's on at least one scene or condition",
        ((258, "in some situations, the method of combined submatrices is more effective"),),
        csm_sometimes_best,
        _ALL,
    ),
    Claim(
        "adjustable_advantage",
        "CSM's advantage is that its submatrix sizes and threshold can be adjusted for better "
        "contours",
        "the mean gain in F1 from default to tuned parameters (the same scenes, clean and at "
        "each degradation level, every evaluation seed) larger for CSM than for any other "
        "method",
        ((210, "ability to adjust the size of the submatrix and the threshold"),),
        adjustable_advantage,
        ("both",),
    ),
    Claim(
        "preadjusted_high",
        "Adjusted beforehand (a known route), CSM's sizes and threshold give high accuracy",
        f"tuned CSM's F1 >= {HIGH_SCORE:g} x the F1 ceiling of a 1-px detector under the "
        f"default (inner4) truth: {ONE_SIDED_F1['staircase']:.2f} on the staircase, "
        f"{ONE_SIDED_F1['door']:.2f} on the door",
        ((210, "high contour detection accuracy can be achieved by pre-adjusting"),),
        preadjusted_high,
        ("tuned",),
    ),
    Claim(
        "ga_converges",
        "The genetic algorithm usually converges in 30-50 generations",
        f"the GA's best fitness within {GA_CONVERGED_WITHIN:g} of its final value from a "
        f"generation in [{GA_GENERATIONS[0]}, {GA_GENERATIONS[1]}], and no further gain for "
        f"{GA_PLATEAU} generations",
        ((151, "30\u201350 generations to converge"),),
        ga_converges,
        ("optimizers",),
        source="optimizers",
    ),
    Claim(
        "ga_closer_to_image",
        "Optimisation brings the contours closer to the image",
        "cosine to the image of the GA's optimum above that of the best of its initial "
        "population (the optimised against a non-optimised setting, as the paper's Figure 4)",
        ((155, "the optimization brings the staircase contours closer to the original image"),),
        ga_closer_to_image,
        ("optimizers",),
        source="optimizers",
    ),
    Claim(
        "ga_recall_high_f1_low",
        "At the GA's optimum only recall is high; F1 is small",
        f"recall >= {GA_RECALL_HIGH:g} and F1 <= {GA_F1_LOW:g} of the optimum against the "
        "reference edges",
        ((163, "Only recall reaches high"), (178, "the F1-score, is small for this case")),
        ga_recall_high_f1_low,
        ("optimizers",),
        source="optimizers",
    ),
    Claim(
        "ga_takes_minutes",
        "The GA takes from several minutes to 1.5 h, too long for real time",
        "our GA run's wall time in [1 min, 1.5 h]",
        ((178, "from several minutes to 1.5 h"),),
        ga_takes_minutes,
        ("optimizers",),
        source="optimizers",
    ),
    Claim(
        "sobel_highest_f1",
        "Sobel has the highest F1 on all three shapes (Table 1; the text does not say so)",
        "Sobel's F1 above every other method's on each shape",
        ((236, "0.6647"), (241, "0.6645"), (246, "0.7488")),
        sobel_highest_f1,
        _ALL,
        kind="observation",
    ),
    Claim(
        "canny_precision_low",
        "Canny's precision is below 0.01 on all three shapes (Table 1; the text does not say so)",
        f"Canny's precision < {CANNY_PRECISION_MAX:g} on each shape",
        ((237, "0.0034"), (242, "0.0049"), (247, "0.0065")),
        canny_precision_low,
        _ALL,
        kind="observation",
    ),
    Claim(
        "canny_matlab_thresholds",
        "Our hypothesis: Canny's low precision in Table 1 comes from MATLAB's automatic "
        "thresholds, not from Canny",
        f"default Canny pixel precision < {MATLAB_DEFAULT_PRECISION_MAX:g} but tuned Canny "
        f"tolerance precision > {MATLAB_TUNED_PRECISION_MIN:g} (clean shapes)",
        ((237, "0.0034"),),
        canny_matlab_thresholds,
        ("both",),
        kind="observation",
    ),
)


def _verdict(results: list[bool | None]) -> str:
    known = [r for r in results if r is not None]
    if not known:
        return "no data"
    if all(known):
        return "reproduced"
    return "partly reproduced" if any(known) else "not reproduced"


def _word(passed: bool | None) -> str:
    return "no data" if passed is None else ("reproduced" if passed else "not reproduced")


def evaluate_claims(
    table: pd.DataFrame, *, claims=CLAIMS, paper=None, optimizers=None
) -> pd.DataFrame:
    """Every claim under each of its views: one row per claim.

    Parameters
    ----------
    table : pandas.DataFrame
        A results table.
    claims : sequence of Claim
        The claims to check (default :data:`CLAIMS`).
    paper : pandas.DataFrame, optional
        Table 1 as returned by :func:`reports.paper.paper_as_results` (default: the
        shipped one).
    optimizers : dict, optional
        The optimiser comparison (``optimizers.json``), for the genetic algorithm's
        claims; without it they have no data.

    Returns
    -------
    pandas.DataFrame
        Columns ``key, kind, claim, test, lines, phrases, verdict, protocols, numbers,
        paper_table``. ``verdict`` is one of :data:`VERDICTS` over the views with data;
        ``protocols`` gives each view's result and ``numbers`` each view's figures
        ("view: ..." joined by " | "); ``paper_table`` says whether the paper's own
        Table 1 passes the same check ("holds", "fails" or "n/a" where Table 1 lacks
        the data).
    """
    paper = paper_as_results() if paper is None else paper
    out = []
    for claim in claims:
        data = optimizers if claim.source == "optimizers" else table
        checks = {view: claim.check(data, view=view) for view in claim.views}
        on_paper = claim.check(paper, view="paper") if "paper" in claim.views else None
        out.append(
            {
                "key": claim.key,
                "kind": claim.kind,
                "claim": claim.text,
                "test": claim.test,
                "lines": claim.lines,
                "phrases": " / ".join(phrase for _, phrase in claim.cited),
                "verdict": _verdict([c.passed for c in checks.values()]),
                "protocols": "; ".join(f"{v}: {_word(c.passed)}" for v, c in checks.items()),
                "numbers": " | ".join(f"{v}: {c.numbers}" for v, c in checks.items()),
                "paper_table": "n/a"
                if on_paper is None or on_paper.passed is None
                else ("holds" if on_paper.passed else "fails"),
            }
        )
    return pd.DataFrame(out)


def tally(frame: pd.DataFrame) -> dict[str, int]:
    """How many claims (not observations) have each verdict, each claim counted once.

    Parameters
    ----------
    frame : pandas.DataFrame
        As returned by :func:`evaluate_claims`.

    Returns
    -------
    dict of str to int
        One entry per verdict of :data:`VERDICTS`, in that order.
    """
    claims = frame[frame["kind"] == "claim"].drop_duplicates("key")
    counts = claims["verdict"].value_counts()
    return {verdict: int(counts.get(verdict, 0)) for verdict in VERDICTS}
