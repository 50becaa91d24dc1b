"""The checks over the results table: ``check(table, *, view) -> Check``, one per claim or
observation of :data:`reports.claims.CLAIMS` that the results can decide."""

from __future__ import annotations

import numpy as np
import pandas as pd

from bench_common.results.rules import FLOODED_GROUND, unflooded

from ..paper import PAPER_SHAPES
from ..tables import SCENE_KEYS, clean_rows, full_groups
from .basis import (
    CANNY_PRECISION_MAX,
    CROSS_JACCARD,
    FIGURE_METHODS,
    HIGH_SCORE,
    INEFFECTIVE_F1,
    KNOWN_METHODS,
    MATLAB_DEFAULT_PRECISION_MAX,
    MATLAB_TUNED_PRECISION_MIN,
    NAVIGATION,
    ONE_SIDED_F1,
    ONE_SIDED_RECALL,
    ORIENTED_RECALL,
    ROTATED,
    SAME_ACCURACY_BAND,
    SIGNIFICANT_MARGIN,
    STAIRCASE,
    Check,
    by_method,
    condition_rows,
    first_labels,
    fmt_values,
    metric_column,
    no_data,
    per_shape_numbers,
    rank_of,
    select_rows,
    shape_table,
    strongest_level,
)

__all__ = [
    "adjustable_advantage",
    "blur_defeats_all",
    "both_protocols",
    "canny_matlab_thresholds",
    "canny_precision_low",
    "comparable_accuracy",
    "condition_table",
    "cross_jaccard_csm_sobel",
    "csm_improves_on_sm",
    "csm_sometimes_best",
    "highest_cosine_steps",
    "horizontal_vertical",
    "jaccard_below_sobel",
    "large_gradients_effective",
    "no_single_best",
    "preadjusted_high",
    "sm_fails_complex",
    "sm_filters_clutter",
    "sm_similar_on_stairs",
    "sobel_highest_f1",
    "stairs_reliable",
    "wearable_hv",
]


# ------------------------------------------------------------ similarity to the image


def highest_cosine_steps(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's cosine to the image is the highest on the staircase; the chance level beside."""
    rows = select_rows(table, view, **STAIRCASE)
    cosine = by_method(rows, "cosine")
    if cosine is None or "csm" not in cosine.index or len(cosine) < 2:
        return no_data("cosine of CSM and another method on the staircase")
    numbers = f"cosine: {fmt_values(cosine)}"
    excess = by_method(rows, "cosine_excess")
    if excess is not None:
        numbers += (
            f"; as many pixels at random: {fmt_values(cosine - excess)}; above that: {fmt_values(excess)}"
            f" (highest above chance: {excess.idxmax()})"
        )
    return Check(bool(cosine["csm"] > cosine.drop("csm").max()), numbers)


def jaccard_below_sobel(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's Jaccard with the reference edges is below Sobel's on the staircase."""
    means = by_method(select_rows(table, view, **STAIRCASE), "jaccard")
    if means is None or not {"csm", "sobel"} <= set(means.index):
        return no_data("jaccard of CSM and Sobel on the staircase")
    return Check(bool(means["csm"] < means["sobel"]), f"jaccard: {fmt_values(means)}")


def cross_jaccard_csm_sobel(table: pd.DataFrame, *, view: str) -> Check:
    """Of every pair of methods, CSM and Sobel have the highest mutual Jaccard."""
    rows = select_rows(table, view, **STAIRCASE)
    columns = [c for c in rows.columns if c.startswith(CROSS_JACCARD)]
    labels = dict(zip(rows["label"], rows["method"], strict=False))
    pairs = {}
    for column in columns:
        other = labels.get(column[len(CROSS_JACCARD) :])
        means = by_method(rows, column)
        for method, value in [] if other is None else means.items():
            if method != other and np.isfinite(value):
                pairs.setdefault(tuple(sorted((method, other))), []).append(value)
    if ("csm", "sobel") not in pairs or len(pairs) < 2:
        return no_data(
            f"Jaccard between the methods' maps on the staircase ({CROSS_JACCARD}<label> columns)"
        )
    means = pd.Series({f"{a}-{b}": float(np.mean(v)) for (a, b), v in pairs.items()})
    return Check(bool(means.idxmax() == "csm-sobel"), f"cross-Jaccard: {fmt_values(means)}")


# ------------------------------------------------------------------------ accuracy


def comparable_accuracy(table: pd.DataFrame, *, view: str) -> Check:
    """On each shape, CSM's F1 is within the band of the median of the others' F1."""
    wide, col = shape_table(table, view, "f1", ["csm"], others=True)
    if wide is None:
        return no_data(col)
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
    wide = condition_table(table, view)
    if wide is None or wide.shape[1] < 2 or len(wide) < 2:
        return no_data("two methods on two scenes or conditions")
    best, ran = wide.eq(wide.max(axis=1), axis=0), wide.notna()
    everywhere = [m for m in wide.columns if best[m][ran[m]].all()]
    share = (best.sum() / ran.sum()).sort_values(ascending=False)
    numbers = (
        f"{len(wide)} scenes and conditions; best on a share of those it ran: {fmt_values(share)}"
    )
    return Check(not everywhere, numbers + f" ({metric_column(view, 'f1')})")


def csm_sometimes_best(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's F1 is strictly above every other method's on at least one scene or condition."""
    wide = condition_table(table, view)
    if wide is None or "csm" not in wide.columns or wide.shape[1] < 2:
        return no_data("CSM and another method on the same scenes")
    ahead = wide["csm"] > wide.drop(columns="csm").max(axis=1)
    where = [" ".join(str(v) for v in key if v not in ("none", 0.0)) for key in wide.index[ahead]]
    numbers = f"CSM ahead on {int(ahead.sum())} of {len(wide)} scenes and conditions"
    if where:
        numbers += ": " + "; ".join(where[:6]) + ("; ..." if len(where) > 6 else "")
    return Check(bool(ahead.any()), numbers + f" ({metric_column(view, 'f1')})")


def condition_table(table, view):
    """Mean F1 per (scene, condition) x method over every row of the view's protocol.

    NaN where a method did not run; only the scenes and conditions that two methods ran.
    """
    rows = condition_rows(table, view)
    index = ["group", "shape", "sweep_value", "degradation", "level"]
    wide = by_method(rows, metric_column(view, "f1"), index=index)
    return None if wide is None else wide[wide.notna().sum(axis=1) >= 2]


def large_gradients_effective(table: pd.DataFrame, *, view: str) -> Check:
    """HED (the paper's YOLO), Sobel and Canny each reach the high F1 on every clean shape."""
    need = list(KNOWN_METHODS)
    wide, col = shape_table(table, view, "f1", need)
    if wide is None:
        return no_data(col)
    worst = wide[[*need, *(["csm"] if "csm" in wide.columns else [])]].min()
    numbers = f"lowest over the shapes: {fmt_values(worst)} ({col}; CSM beside, not tested)"
    return Check(bool((worst[need] >= HIGH_SCORE).all()), numbers)


def blur_defeats_all(table: pd.DataFrame, *, view: str) -> Check:
    """At the strongest blur of the profile, CSM's, Sobel's and Canny's F1 are below the
    effective band."""
    rows, level = strongest_level(condition_rows(table, view), "blur")
    rows = rows[rows["method"].isin(FIGURE_METHODS)]
    col = metric_column(view, "f1")
    blurred = by_method(rows, col)
    if blurred is None or set(blurred.index) != set(FIGURE_METHODS):
        return no_data("CSM, Sobel and Canny on blurred scenes")
    clean = by_method(select_rows(table, view, groups=rows["group"].unique()), col)
    numbers = f"blur {level:g}: {fmt_values(blurred)}"
    if clean is not None:
        numbers += f"; clean: {fmt_values(clean)}"
    return Check(bool((blurred < INEFFECTIVE_F1).all()), f"{numbers} ({col})")


# ------------------------------------------------- horizontal and vertical structures


def horizontal_vertical(table: pd.DataFrame, *, view: str) -> Check:
    """CSM leads every other method on staircase/door, by more than at 45 deg rotation.

    An advantage is a lead: ranking better on staircase and door than on rotated shapes
    while still behind another method does not show it. The lead (or gap) at 45 deg is
    beside, so a lead that rotation does not shrink is told apart.
    """
    col = metric_column(view, "f1")
    nav = by_method(select_rows(table, view, **NAVIGATION), col)
    rot = select_rows(table, view, groups=["orientation"])
    rot = rot[(rot["sweep"] == "rotation") & (rot["sweep_value"] == ROTATED)]
    rotated = by_method(rot, col)
    common = [] if nav is None or rotated is None else nav.index.intersection(rotated.index)
    if "csm" not in common or len(common) < 2:
        return no_data(f"CSM and another method on staircase/door and at rotation {ROTATED:g}")
    nav, rotated = nav[common], rotated[common]  # ranks among the same methods
    ranks = {
        "staircase/door": (nav, rank_of(nav, "csm")),
        "rotated": (rotated, rank_of(rotated, "csm")),
    }
    margin = {k: float(s["csm"] - s.drop("csm").max()) for k, (s, _) in ranks.items()}
    (_, r_nav), (_, r_rot) = ranks.values()
    ok = r_nav == 1 and margin["staircase/door"] > margin["rotated"]
    numbers = "; ".join(
        f"{k}: CSM rank {r} of {len(s)}, margin {margin[k]:+.3f} ({fmt_values(s)})"
        for k, (s, r) in ranks.items()
    )
    return Check(bool(ok), f"{numbers} ({col}; rotated = orientation group at {ROTATED:g} deg)")


def wearable_hv(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's recall of horizontal parts and of vertical parts of the street obstacles, each
    averaged over the conditions (clean and every degradation level) of the groups that
    hold every obstacle (:func:`~reports.tables.full_groups`; a group of fewer obstacles
    would weigh its own in a mean of its conditions), above every other method's; a map
    that floods the ground (:data:`FLOODED_GROUND`) finds no part."""
    if not {*ORIENTED_RECALL.values(), "ground_false_rate"} <= set(table.columns):
        return no_data("obstacle scenes (part recall per orientation)")
    rows = condition_rows(table, view)
    rows = rows[rows["part_recall"].notna()]
    groups = full_groups(rows)
    rows = rows[rows["group"].isin(groups)]
    flooded = rows["ground_false_rate"] > FLOODED_GROUND
    rows = rows.assign(
        **{c: unflooded(rows[c], rows["ground_false_rate"]) for c in ORIENTED_RECALL.values()}
    )
    means = {}
    for name, column in ORIENTED_RECALL.items():
        # Per condition over the obstacles and seeds, then over the conditions.
        # A condition is its group's (a group's chains make its clean scene another).
        per_condition = by_method(rows, column, index=["group", "degradation", "level"])
        means[name] = None if per_condition is None else per_condition.mean()
    if any(m is None or "csm" not in m.index or m.dropna().size < 2 for m in means.values()):
        return no_data("CSM and another method on street obstacles")
    conditions = len(rows.drop_duplicates(["group", "degradation", "level"]))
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
            f"{best.max():.3f} ({fmt_values(values)})"
        )
    return Check(
        ok,
        "; ".join(numbers) + f" (part recall{at}, mean over {conditions} conditions of "
        f"{'group' if len(groups) == 1 else 'groups'} {', '.join(f'`{g}`' for g in groups)}, "
        "those holding every obstacle; "
        f"{int(flooded.sum())} of {len(rows)} maps flooded the ground, counted as finding none)",
    )


def stairs_reliable(table: pd.DataFrame, *, view: str) -> Check:
    """CSM finds most of what a thin detector can find of the clean staircase's contour:
    recall at least the high score times the one-sided cap."""
    col = metric_column(view, "recall")
    means = by_method(select_rows(table, view, **STAIRCASE), col)
    if means is None or "csm" not in means.index:
        return no_data("CSM on the staircase")
    bar = HIGH_SCORE * ONE_SIDED_RECALL["staircase"]
    numbers = f"{fmt_values(means)}; bar {bar:.3g} ({col})"
    return Check(bool(means["csm"] >= bar), numbers)


# --------------------------------------------------------------------- CSM against SM


def csm_improves_on_sm(table: pd.DataFrame, *, view: str) -> Check:
    """CSM's F1 beats SM's by the margin on most clean scenes."""
    col = metric_column(view, "f1")
    wide = by_method(select_rows(table, view), col, index=["group", "shape", "sweep_value"])
    if wide is None or not {"csm", "sm"} <= set(wide.columns):
        return no_data("CSM and SM on the same scenes")
    wide = wide[["csm", "sm"]].dropna()
    better = wide["csm"] - wide["sm"] >= SIGNIFICANT_MARGIN
    numbers = (
        f"CSM ahead by >= {SIGNIFICANT_MARGIN:g} on {int(better.sum())} of {len(wide)} clean "
        f"scenes; mean {wide['csm'].mean():.3g} against {wide['sm'].mean():.3g} ({col})"
    )
    return Check(bool(better.sum() > len(wide) / 2), numbers)


def sm_fails_complex(table: pd.DataFrame, *, view: str) -> Check:
    """SM's F1 on the triangle and the circle is below CSM's by the margin."""
    col = metric_column(view, "f1")
    shapes = ["triangle", "circle"]
    rows = select_rows(table, view, groups=["shapes"], shapes=shapes)
    wide = by_method(rows, col, index="shape")
    if wide is None or not {"csm", "sm"} <= set(wide.columns) or len(wide) < len(shapes):
        return no_data("CSM and SM on the triangle and the circle")
    ok = (wide["csm"] - wide["sm"] >= SIGNIFICANT_MARGIN).all()
    return Check(bool(ok), per_shape_numbers(wide[["csm", "sm"]], col))


def sm_similar_on_stairs(table: pd.DataFrame, *, view: str) -> Check:
    """On the staircase, SM's F1 is within the band of the mean of Sobel's and Canny's."""
    col = metric_column(view, "f1")
    means = by_method(select_rows(table, view, **STAIRCASE), col)
    if means is None or not {"sm", "sobel", "canny"} <= set(means.index):
        return no_data("SM, Sobel and Canny on the staircase")
    others = float(means[["sobel", "canny"]].mean())
    delta = float(means["sm"] - others)
    numbers = f"SM {means['sm']:.3g}, mean of Sobel and Canny {others:.3g}, \u0394 {delta:+.3f}"
    return Check(abs(delta) <= SAME_ACCURACY_BAND, f"{numbers} ({col})")


def sm_filters_clutter(table: pd.DataFrame, *, view: str) -> Check:
    """On the noisiest staircase and door, SM's precision is above Sobel's and Canny's."""
    rows = condition_rows(table, view)
    rows = rows[rows["group"].isin(NAVIGATION["groups"]) & rows["shape"].isin(NAVIGATION["shapes"])]
    rows, level = strongest_level(rows, "gaussian_noise")
    col = metric_column(view, "precision")
    means = by_method(rows, col)
    if means is None or not {"sm", "sobel", "canny"} <= set(means.index):
        return no_data("SM, Sobel and Canny on noisy staircase/door scenes")
    ok = means["sm"] > max(means["sobel"], means["canny"])
    return Check(bool(ok), f"noise sigma {level:g}: {fmt_values(means)} ({col})")


# ------------------------------------------------------------------------ tuning


def both_protocols(table: pd.DataFrame) -> pd.DataFrame | None:
    """Tol-F1 per scene, condition, seed and method under both protocols, where both ran."""
    if "tol_f1" not in table.columns or "protocol" not in table.columns:
        return None
    default = first_labels(table[table["protocol"] == "default"])
    tuned = first_labels(table[table["protocol"] == "tuned"])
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
    both = both_protocols(table)
    if both is None:
        return no_data("the same scenes under both protocols")
    gain = both.assign(gain=both["tol_f1_tuned"] - both["tol_f1_default"])
    gain = gain.groupby("method", sort=False)["gain"].mean()
    if "csm" not in gain.index or len(gain) < 2:
        return no_data("CSM and another method under both protocols")
    ok = gain["csm"] > 0 and gain["csm"] > gain.drop("csm").max()
    cases = len(both.drop_duplicates([k for k in SCENE_KEYS if k != "protocol"]))
    return Check(bool(ok), f"tuned minus default tol_f1 over {cases} cases: {fmt_values(gain)}")


def preadjusted_high(table: pd.DataFrame, *, view: str = "tuned") -> Check:
    """Tuned CSM reaches the high share of a thin detector's F1 ceiling on both the
    staircase and the door."""
    col = metric_column(view, "f1")
    wide = by_method(select_rows(table, view, **NAVIGATION), col, index="shape")
    if wide is None or "csm" not in wide.columns or len(wide) < len(NAVIGATION["shapes"]):
        return no_data("tuned CSM on the staircase and the door")
    bars = pd.Series({s: HIGH_SCORE * ONE_SIDED_F1[s] for s in wide.index})
    numbers = f"CSM: {fmt_values(wide['csm'])}; bars: {fmt_values(bars)} ({col})"
    return Check(bool((wide["csm"] >= bars).all()), numbers)


# ------------------------------------------------- observations about Table 1


def sobel_highest_f1(table: pd.DataFrame, *, view: str) -> Check:
    """Sobel's F1 is above every other method's on each of the three shapes."""
    wide, col = shape_table(table, view, "f1", ["sobel"], others=True)
    if wide is None:
        return no_data(col)
    others = wide.drop(columns="sobel").max(axis=1)
    return Check(bool((wide["sobel"] > others).all()), per_shape_numbers(wide, col))


def canny_precision_low(table: pd.DataFrame, *, view: str) -> Check:
    """Canny's precision is below 0.01 on each of the three shapes."""
    wide, col = shape_table(table, view, "precision", ["canny"])
    if wide is None:
        return no_data(col)
    numbers = "; ".join(f"{s} {v:.3g}" for s, v in wide["canny"].items()) + f" ({col})"
    return Check(bool((wide["canny"] < CANNY_PRECISION_MAX).all()), numbers)


def canny_matlab_thresholds(table: pd.DataFrame, *, view: str = "both") -> Check:
    """Default Canny pixel precision < 0.05 but tuned Canny tolerance precision > 0.5."""
    shapes = {"groups": ["shapes"], "shapes": PAPER_SHAPES}
    default = clean_rows(table, protocol="default", **shapes)
    tuned = clean_rows(table, protocol="tuned", **shapes)
    default, tuned = default[default["method"] == "canny"], tuned[tuned["method"] == "canny"]
    if default.empty or tuned.empty or "tol_precision" not in tuned:
        return no_data("Canny under both protocols")
    p_default, p_tuned = float(default["precision"].mean()), float(tuned["tol_precision"].mean())
    ok = p_default < MATLAB_DEFAULT_PRECISION_MAX and p_tuned > MATLAB_TUNED_PRECISION_MIN
    return Check(bool(ok), f"default precision {p_default:.3g}, tuned tol_precision {p_tuned:.3g}")
