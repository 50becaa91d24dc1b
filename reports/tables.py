"""The report's tables: pure functions from the results table to numeric DataFrames.

Nothing here formats or writes; :mod:`reports.build` turns these frames into CSV files
and into display tables. Two conventions run through every function:

* At level 0 every degradation is the clean image (the runner returns the scene
  unchanged), so a profile listing ``gaussian_noise = [0, ...]`` and ``blur = [0, ...]``
  holds the clean scene twice. :func:`clean_rows` keeps one row per scene, seed and
  method, so an interval over seeds never counts a seed twice.
* Intervals are two-sided 95% Student-t intervals over evaluation seeds,
  ``mean +- t(0.975, n-1) * sd / sqrt(n)``, clipped to the metric's range (a score in
  [0, 1] stays there; a few seeds give wide intervals); with one seed there is none (NaN).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import special

from .paper import PAPER_METHOD, PAPER_SHAPES

__all__ = [
    "CHAINED",
    "SCENE_KEYS",
    "chained_groups",
    "clean_rows",
    "first_seed",
    "full_groups",
    "is_clean",
    "navigation_summary",
    "robustness_summary",
    "rotation_summary",
    "similarity_summary",
    "summarize",
    "table1_fair",
    "table1_paper",
    "timing_from_results",
]

#: Columns that identify one scored scene (without the method).
SCENE_KEYS = ["protocol", "group", "shape", "sweep", "sweep_value", "degradation", "level", "seed"]

TABLE1_METRICS = ["precision", "recall", "f1", "iou", "time_s"]
FAIR_METRICS = {"tol_precision": "precision", "tol_recall": "recall", "tol_f1": "f1"}


def first_seed(table: pd.DataFrame):
    """The first evaluation seed: the seed of the first row (the runner writes grid order)."""
    return None if table.empty else table["seed"].iloc[0]


#: ``table.attrs`` key of the scene groups with a ``before``/``after`` chain
#: (:func:`chained_groups`, set by :func:`reports.loading.load_results`): their level-0
#: rows are the chain's image, never the clean scene.
CHAINED = "chained_groups"


def chained_groups(metadata: dict) -> list[str]:
    """The scene groups of the run's profile (``metadata.json``) with a before/after chain."""
    scenes = metadata.get("profile", {}).get("scenes", [])
    return [g.get("group") for g in scenes if g.get("before") or g.get("after")]


def is_clean(rows: pd.DataFrame) -> pd.Series:
    """The one rule of a clean row: level 0 (every degradation's level 0 is the clean
    image) of a group without a chain (the groups of ``rows.attrs[CHAINED]``)."""
    chained = list(rows.attrs.get(CHAINED, ()))
    return (rows["level"] == 0) & ~rows["group"].isin(chained)


def clean_rows(table, *, protocol, groups=None, shapes=None, only_first_seed=False):
    """Clean rows (:func:`is_clean`) of ``protocol``, one per (scene, seed, method label).

    Parameters
    ----------
    table : pandas.DataFrame
        A results table (``results.csv``).
    protocol : str
        ``"default"`` or ``"tuned"``.
    groups, shapes : sequence of str, optional
        Keep only these scene groups / shapes.
    only_first_seed : bool
        Keep only the first evaluation seed (the paper's one scene per shape).

    Returns
    -------
    pandas.DataFrame
        The rows, with ``degradation`` set to ``"none"`` (they are all the clean image).
    """
    rows = table[(table["protocol"] == protocol) & is_clean(table)]
    if groups is not None:
        rows = rows[rows["group"].isin(list(groups))]
    if shapes is not None:
        rows = rows[rows["shape"].isin(list(shapes))]
    if only_first_seed:
        rows = rows[rows["seed"] == first_seed(table[table["protocol"] == "default"])]
    rows = rows.assign(degradation="none")
    return rows.drop_duplicates(subset=[*SCENE_KEYS, "label"], keep="first")


def full_groups(rows: pd.DataFrame) -> list[str]:
    """The groups of ``rows`` that hold every obstacle: those whose shapes include all the
    shapes of the group with the most, in their order in ``rows``.

    Examples
    --------
    >>> rows = pd.DataFrame({"group": ["street", "street", "stairs"],
    ...                      "shape": ["stairs", "pole", "stairs"]})
    >>> full_groups(rows)
    ['street']
    """
    shapes = rows.groupby("group", sort=False)["shape"].agg(frozenset)
    if shapes.empty:
        return []
    largest = max(shapes, key=len)
    return [group for group, held in shapes.items() if largest <= held]


def summarize(rows: pd.DataFrame, by: list[str], metrics: list[str], *, bounds) -> pd.DataFrame:
    """Mean and 95% t-interval of each metric over the rows of each group of ``by``.

    ``bounds`` (metric -> ``(low, high)``, as the run recorded them:
    :func:`bench_common.results.metric_bounds`) clips the intervals; a metric absent from
    it is unbounded.

    Returns
    -------
    pandas.DataFrame
        Long form: the ``by`` columns, then ``metric, mean, lo, hi, n``, groups in order
        of first appearance. ``lo``/``hi`` are NaN when ``n < 2``.
    """
    metrics = [m for m in metrics if m in rows.columns]
    if rows.empty or not metrics:
        return pd.DataFrame(columns=[*by, "metric", "mean", "lo", "hi", "n"])
    long = rows.melt(id_vars=by, value_vars=metrics, var_name="metric", value_name="value")
    grouped = long.groupby([*by, "metric"], sort=False)["value"]
    out = grouped.agg(mean="mean", sd="std", n="count").reset_index()
    n = out["n"].to_numpy(dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        tcrit = np.where(n >= 2, special.stdtrit(np.maximum(n - 1, 1), 0.975), np.nan)
        half = tcrit * out["sd"].to_numpy(dtype=float) / np.sqrt(n)
    half = np.where(n >= 2, np.nan_to_num(half, nan=0.0), np.nan)  # sd 0 -> zero width
    low, high = zip(*(bounds.get(m, (-np.inf, np.inf)) for m in out["metric"]))
    out["lo"] = np.maximum(out["mean"] - half, low)
    out["hi"] = np.minimum(out["mean"] + half, high)
    return out[[*by, "metric", "mean", "lo", "hi", "n"]]


def _order(frame: pd.DataFrame, labels: list[str]) -> pd.DataFrame:
    """Rows in Table 1's shape order, then in the profile's method order."""
    shape_rank = {s: i for i, s in enumerate(PAPER_SHAPES)}
    label_rank = {lab: i for i, lab in enumerate(labels)}
    key = frame["shape"].map(shape_rank).fillna(99) * 1000 + frame["label"].map(label_rank).fillna(
        999
    )
    return frame.iloc[np.argsort(key.to_numpy(), kind="stable")].reset_index(drop=True)


def _paper_value(paper: pd.DataFrame, shape: str, method: str, metric: str) -> float:
    name = PAPER_METHOD.get(method)
    hit = paper[(paper["shape"] == shape) & (paper["method"] == name)]
    return float(hit[metric].iloc[0]) if len(hit) else float("nan")


def table1_paper(table: pd.DataFrame, paper: pd.DataFrame, labels: list[str]) -> pd.DataFrame:
    """Table 1 under the paper's protocol, beside the paper's values.

    Default parameters, clean scene, the first evaluation seed (one scene per shape),
    pixel-exact metrics. Columns: ``shape, label, method, paper_method`` and, per metric
    of Table 1, ``<m>``, ``<m>_paper``, ``<m>_diff`` (ours minus the paper's).
    """
    rows = clean_rows(
        table, protocol="default", groups=["shapes"], shapes=PAPER_SHAPES, only_first_seed=True
    )
    out = []
    for row in rows.itertuples(index=False):
        rec = {
            "shape": row.shape,
            "label": row.label,
            "method": row.method,
            "paper_method": PAPER_METHOD.get(row.method, ""),
        }
        for m in TABLE1_METRICS:
            ours = float(getattr(row, m))
            theirs = _paper_value(paper, row.shape, row.method, m)
            rec.update({m: ours, f"{m}_paper": theirs, f"{m}_diff": ours - theirs})
        out.append(rec)
    if not out:
        return pd.DataFrame()
    return _order(pd.DataFrame(out), labels)


def table1_fair(
    table: pd.DataFrame, paper: pd.DataFrame, labels: list[str], *, bounds
) -> pd.DataFrame:
    """Table 1 under the fair protocol: tuned thresholds, 1-px tolerance, over seeds.

    Columns: ``shape, label, method, paper_method, n`` and per tolerance metric
    ``<m>`` (mean), ``<m>_lo``, ``<m>_hi`` (95% t-interval), ``<m>_paper`` (the paper's
    pixel-exact value of the same quantity) and ``<m>_diff``.
    """
    rows = clean_rows(table, protocol="tuned", groups=["shapes"], shapes=PAPER_SHAPES)
    summary = summarize(rows, ["shape", "label", "method"], list(FAIR_METRICS), bounds=bounds)
    if summary.empty:
        return pd.DataFrame()
    out = []
    for (shape, label, method), frame in summary.groupby(["shape", "label", "method"], sort=False):
        rec = {
            "shape": shape,
            "label": label,
            "method": method,
            "paper_method": PAPER_METHOD.get(method, ""),
            "n": int(frame["n"].max()),
        }
        for r in frame.itertuples(index=False):
            theirs = _paper_value(paper, shape, method, FAIR_METRICS[r.metric])
            rec.update(
                {
                    r.metric: r.mean,
                    f"{r.metric}_lo": r.lo,
                    f"{r.metric}_hi": r.hi,
                    f"{r.metric}_paper": theirs,
                    f"{r.metric}_diff": r.mean - theirs,
                }
            )
        out.append(rec)
    return _order(pd.DataFrame(out), labels)


def robustness_summary(table: pd.DataFrame, *, bounds, group: str = "shapes") -> pd.DataFrame:
    """F1 and IoU (default protocol, pixel-exact) and tolerance F1 (tuned) per level.

    Long form: ``protocol, degradation, level, shape, label, metric, mean, lo, hi, n``;
    the level-0 point of each degradation is the clean scene.
    """
    rows = table[(table["group"] == group) & (table["degradation"] != "none")]
    parts = [
        summarize(
            rows[rows["protocol"] == "default"],
            ["protocol", "degradation", "level", "shape", "label"],
            ["f1", "iou"],
            bounds=bounds,
        ),
        summarize(
            rows[rows["protocol"] == "tuned"],
            ["protocol", "degradation", "level", "shape", "label"],
            ["tol_f1"],
            bounds=bounds,
        ),
    ]
    parts = [p for p in parts if not p.empty]
    if not parts:
        return pd.DataFrame()
    return pd.concat(parts, ignore_index=True)  # grid order: shapes, levels as run


def similarity_summary(table: pd.DataFrame, *, bounds) -> pd.DataFrame:
    """Cosine, angle and Jaccard per shape and method: default protocol, clean, over seeds.

    Only scenes without a sweep (the orientation sweep's rectangles would repeat the
    shapes' rectangle at other angles).
    """
    rows = clean_rows(table, protocol="default")
    rows = rows[rows["sweep"] == "none"]
    return summarize(rows, ["shape", "label"], ["cosine", "angle_deg", "jaccard"], bounds=bounds)


def rotation_summary(table: pd.DataFrame, *, bounds, group: str = "orientation") -> pd.DataFrame:
    """F1 (pixel and 1 px) against the swept scene parameter, default protocol.

    Long form: ``sweep, degradation, level, sweep_value, label, metric, mean, lo, hi, n``;
    clean cases of any degradation are merged into ``degradation = "none"``.
    """
    rows = table[(table["group"] == group) & (table["protocol"] == "default")]
    rows = rows[rows["sweep"] != "none"].copy()
    if rows.empty:
        return pd.DataFrame()
    rows.loc[is_clean(rows), "degradation"] = "none"
    rows = rows.drop_duplicates(subset=[*SCENE_KEYS, "label"], keep="first")
    return summarize(
        rows,
        ["sweep", "degradation", "level", "sweep_value", "label"],
        ["f1", "tol_f1"],
        bounds=bounds,
    )


def navigation_summary(table: pd.DataFrame, *, bounds, group: str = "navigation") -> pd.DataFrame:
    """The staircase/door results: default protocol, per shape, level and method."""
    rows = table[(table["group"] == group) & (table["protocol"] == "default")].copy()
    if rows.empty:
        return pd.DataFrame()
    rows.loc[is_clean(rows), "degradation"] = "none"
    rows = rows.drop_duplicates(subset=[*SCENE_KEYS, "label"], keep="first")
    return summarize(
        rows,
        ["shape", "degradation", "level", "label"],
        ["f1", "tol_precision", "tol_recall", "tol_f1", "iou"],
        bounds=bounds,
    )


def timing_from_results(table: pd.DataFrame, labels: list[str]) -> pd.DataFrame:
    """Median ``time_s`` of one detect call per method (default protocol, every case).

    Columns: ``label, method, n, median_s, p25_s, p75_s, ratio_to_canny,
    ratio_to_sobel`` (ratios of medians; NaN without that baseline).
    """
    rows = table[table["protocol"] == "default"]
    if rows.empty:
        return pd.DataFrame()
    grouped = rows.groupby("label", sort=False)["time_s"]
    out = pd.DataFrame(
        {
            "label": list(grouped.groups),
            "method": [rows.loc[rows["label"] == lab, "method"].iloc[0] for lab in grouped.groups],
            "n": grouped.count().to_numpy(),
            "median_s": grouped.median().to_numpy(),
            "p25_s": grouped.quantile(0.25).to_numpy(),
            "p75_s": grouped.quantile(0.75).to_numpy(),
        }
    )
    for base in ("canny", "sobel"):
        ref = out.loc[out["method"] == base, "median_s"]
        out[f"ratio_to_{base}"] = out["median_s"] / ref.iloc[0] if len(ref) else np.nan
    rank = {lab: i for i, lab in enumerate(labels)}
    return out.sort_values(
        "label", key=lambda s: s.map(rank).fillna(999), kind="stable"
    ).reset_index(drop=True)


def quantization_tradeoff(
    table: pd.DataFrame, *, fp32: str = "hed", int8: str = "hed-int8"
) -> dict | None:
    """Speed and accuracy of the int8 model against fp32 on the same cases.

    Compares the default-protocol rows both labels share: the ratio of median
    ``time_s`` and the mean difference of ``tol_f1`` (int8 minus fp32). The model is
    worth keeping when it is at least 1.5 times faster and loses at most 0.02 F1.
    None when either label or either column is missing.
    """
    if not {"tol_f1", "time_s"} <= set(table.columns):
        return None
    rows = table[(table["protocol"] == "default") & table["label"].isin([fp32, int8])]
    keys = ["group", "shape", "sweep", "sweep_value", "degradation", "level", "seed"]
    wide = rows.pivot_table(index=keys, columns="label", values=["tol_f1", "time_s"])
    if wide.empty or fp32 not in wide["tol_f1"] or int8 not in wide["tol_f1"]:
        return None
    wide = wide.dropna()
    speedup = float(wide["time_s"][fp32].median() / wide["time_s"][int8].median())
    delta = float((wide["tol_f1"][int8] - wide["tol_f1"][fp32]).mean())
    return {
        "cases": int(len(wide)),
        "speedup": speedup,
        "delta_tol_f1": delta,
        "keep": speedup >= 1.5 and delta >= -0.02,
    }
