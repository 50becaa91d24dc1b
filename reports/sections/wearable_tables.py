"""The wearable section's tables, from the results files alone: the obstacle rows with the
flood rule applied, part recall per condition, the walks' first-step distances and flicker,
and which methods reach real time (:mod:`reports.sections.wearable` renders them)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from bench_common.results.rules import flooded, unflooded
from bench_common.results.sequences import UNFLOODED
from bench_common.results.timing import REFERENCE, SOBEL

__all__ = [
    "COLUMNS",
    "IMPLEMENTATION",
    "PART_SCORES",
    "REAL_TIME_FPS",
    "SPEED_SIZE",
    "first_step_distances",
    "flicker_summary",
    "part_recall_summary",
    "real_time_methods",
    "wearable_rows",
]


#: Frames per second a method must reach at 640x480 on one core to be listed as real time.
REAL_TIME_FPS = 30.0


#: The timing benchmarks' frame size of a body camera.
SPEED_SIZE = "640x480"


#: The part scores of results.csv this section reads (raw: found by matched fraction).
PART_SCORES = (
    "part_recall",
    "part_recall_horizontal",
    "part_recall_vertical",
    "first_nosing_found",
)


#: The obstacle columns of results.csv this section reads.
COLUMNS = (*PART_SCORES, "ground_false_rate")


#: What the timing benchmarks run for each registry name (with the label's parameters).
IMPLEMENTATION = {
    "csm": "the compiled kernel (numba) on the uint8 frame",
    "sm": "csm.submatrix_strength (one block) and a threshold",
    "hed": "HED fp32 through onnxruntime, 1 thread",
    "hed-int8": "HED int8 through onnxruntime, 1 thread",
}


def _implementation(method: str, params: dict) -> str:
    """The implementation a method's detect() runs, in words."""
    if method == "canny":
        if params.get("thresholds") == "matlab":
            return (
                "MATLAB-parity Canny: cv2.Sobel gradients, the suite's numpy non-maximum "
                "suppression and hysteresis (not cv2.Canny)"
            )
        return "cv2.Canny on the uint8 frame"
    if method == "sobel":
        thin = "with the suite's numpy thinning" if params.get("thinning") else "no thinning"
        return f"cv2.Sobel gradients, {params.get('threshold', '?')} threshold, {thin}"
    return IMPLEMENTATION.get(method, method)


def wearable_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The default-protocol rows of obstacle scenes (a part recall), each scene once:
    every level-0 row is the clean scene, ``degradation`` ``"none"``. Each of
    :data:`PART_SCORES` gains a ``<name>_unflooded`` column (0 on a map that floods the
    ground), and ``flooded`` is 1.0 on such a map, 0.0 otherwise."""
    if "part_recall" not in table.columns:
        return table.iloc[:0]
    rows = table[(table["protocol"] == "default") & table["part_recall"].notna()]
    rows = rows.assign(degradation=rows["degradation"].where(rows["level"] != 0, "none"))
    keys = ["group", "shape", "sweep", "sweep_value", "degradation", "level", "seed", "label"]
    rows = rows.drop_duplicates(subset=keys, keep="first")
    rate = rows["ground_false_rate"] if "ground_false_rate" in rows.columns else np.nan
    return rows.assign(
        **{c + UNFLOODED: unflooded(rows[c], rate) for c in PART_SCORES if c in rows.columns},
        flooded=flooded(rate).astype(float) if "ground_false_rate" in rows.columns else 0.0,
    )


def part_recall_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Mean obstacle scores per condition and method, over the obstacles and seeds.

    Returns
    -------
    pandas.DataFrame
        One row per (group, degradation, level, label), groups in the table's order, and
        in each its conditions in the table's order, clean first: ``group, degradation,
        level, label`` (a condition is its group's: a group's chains, or its scene
        parameters, make its clean scene another one), the mean of each of
        :data:`COLUMNS` (raw) and of their ``_unflooded`` columns (the flood rule per
        map, :func:`wearable_rows`; NaN where no case has it, e.g. the first nosing
        without stairs), ``flooded`` (the share of the maps that flood), ``cases``
        (obstacle scenes x seeds) and ``shapes``. Empty without obstacle scenes.
    """
    rows = wearable_rows(table)
    if rows.empty:
        return pd.DataFrame()
    columns = [c for c in COLUMNS if c in rows.columns]
    columns += [c + UNFLOODED for c in PART_SCORES if c in rows.columns] + ["flooded"]
    order = {"none": -1, **{d: i for i, d in enumerate(dict.fromkeys(rows["degradation"]))}}
    groups = {g: i for i, g in enumerate(dict.fromkeys(rows["group"]))}
    grouped = rows.groupby(["group", "degradation", "level", "label"], sort=False)
    out = grouped[columns].mean()
    out["cases"] = grouped.size()
    out["shapes"] = grouped["shape"].nunique()
    out = out.reset_index()
    keys = (out["level"], out["degradation"].map(order), out["group"].map(groups))
    return out.iloc[np.lexsort([k.to_numpy() for k in keys])].reset_index(drop=True)


def first_step_distances(parts: pd.DataFrame | None, frames: pd.DataFrame | None = None):
    """Where each method finds and keeps each walk's critical part (the first nosing of
    stairs, a curb's edge...), with the flood rule frame by frame.

    Parameters
    ----------
    parts : pandas.DataFrame or None
        ``sequence_parts.csv`` (:func:`bench_common.results.sequences.read_sequences`).
    frames : pandas.DataFrame, optional
        ``sequences.csv``: adds ``flooded_frames`` (frames whose map floods the ground)
        and ``start_m`` (the walk's first distance).

    Returns
    -------
    pandas.DataFrame
        Its rows of critical parts: ``obstacle, degradation, level, seed, method, part``,
        the flood-aware ``found_frame, found_distance_m, kept_frame, kept_distance_m``
        (a part is not found in a flooded frame; NaN: never), the raw ones as
        ``raw_found_distance_m, raw_kept_distance_m``, and from ``frames``
        ``flooded_frames``, ``frames`` and ``start_m``.
    """
    if parts is None or parts.empty or "critical" not in parts.columns:
        return pd.DataFrame()
    keys = ["obstacle", "degradation", "level", "seed", "method"]
    critical = parts[parts["critical"]]
    when = ["found_frame", "found_distance_m", "kept_frame", "kept_distance_m"]
    out = critical[[*keys, "part"]].assign(
        **{c: critical[c + UNFLOODED] for c in when},
        raw_found_distance_m=critical["found_distance_m"],
        raw_kept_distance_m=critical["kept_distance_m"],
    )
    if frames is not None and not frames.empty:
        grouped = frames.assign(flooded=flooded(frames["ground_false_rate"])).groupby(keys)
        walk = pd.DataFrame(
            {
                "flooded_frames": grouped["flooded"].sum(),
                "frames": grouped.size(),
                "start_m": grouped["distance_m"].first(),
            }
        ).reset_index()
        out = out.merge(walk, on=keys, how="left")
    return out.reset_index(drop=True)


def flicker_summary(frames: pd.DataFrame | None) -> pd.DataFrame:
    """Mean flicker (and tolerance F1) per walk and method, over the frames that have one.

    Returns
    -------
    pandas.DataFrame
        ``obstacle, degradation, level, method, flicker, tol_f1, ground_false_rate,
        flooded`` (the share of frames whose map floods the ground), ``frames``,
        ``fps``, ``from_m, to_m`` (the camera's distance to the obstacle at the first and
        the last frame).
    """
    if frames is None or frames.empty or "flicker" not in frames.columns:
        return pd.DataFrame()
    keys = ["obstacle", "degradation", "level", "method"]
    frames = frames.assign(flooded=flooded(frames["ground_false_rate"]).astype(float))
    grouped = frames.groupby(keys, sort=False)
    out = grouped[["flicker", "tol_f1", "ground_false_rate", "flooded"]].mean()
    out["frames"] = grouped.size()
    step = grouped["time_s"].agg(lambda t: float(np.median(np.diff(t))) if len(t) > 1 else 0)
    out["fps"] = 1.0 / step.where(step > 0)
    out["from_m"] = grouped["distance_m"].max()
    out["to_m"] = grouped["distance_m"].min()
    return out.reset_index()


def real_time_methods(rows: list[dict], methods: dict) -> pd.DataFrame:
    """Frames per second at 640x480 of every profile label, and of OpenCV's references.

    Parameters
    ----------
    rows : list of dict
        ``timing.json``'s rows (:func:`bench_common.results.timing.read_timing`).
    methods : dict
        ``metadata["methods"]``: label -> ``{"method": registry name, "params": ...}``.

    Returns
    -------
    pandas.DataFrame
        One row per label in the profile's order, then one per reference the timings hold
        (``cv2.Canny``, ``cv2.Sobel dx+dy``): ``label``, ``method`` (the registry name the
        benchmarks timed; a label shares its method's time), ``implementation`` (what
        detect() runs, with the label's parameters), ``frames`` (the frames timed),
        ``slowest_ms`` (the median time on its slowest frame; NaN when not timed),
        ``fps`` (1 / that) and ``real_time`` (fps at least :data:`REAL_TIME_FPS`).
        Empty without 640x480 rows.
    """
    timed = pd.DataFrame([r for r in rows if r.get("size") == SPEED_SIZE])
    if timed.empty or "method" not in timed.columns:
        return pd.DataFrame()
    entries = [
        (
            label,
            spec.get("method", label),
            _implementation(spec.get("method", label), spec.get("params", {})),
        )
        for label, spec in methods.items()
    ]
    entries += [
        (REFERENCE, REFERENCE, "OpenCV's compiled Canny, thresholds 100 and 200 (reference)"),
        (SOBEL, SOBEL, "OpenCV's compiled Sobel, dx and dy (reference)"),
    ]
    out = []
    for label, name, implementation in entries:
        mine = timed[timed["method"] == name]
        if mine.empty and name in (REFERENCE, SOBEL):
            continue
        slowest = float(mine["time_s"].max()) if len(mine) else float("nan")
        fps = 1.0 / slowest if len(mine) else float("nan")
        out.append(
            {
                "label": label,
                "method": name,
                "implementation": implementation,
                "frames": ", ".join(str(f) for f in mine["frame"]),
                "slowest_ms": slowest * 1e3,
                "fps": fps,
                "real_time": bool(fps >= REAL_TIME_FPS),
            }
        )
    return pd.DataFrame(out)
