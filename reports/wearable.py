"""Report section: the urban obstacles of a chest-worn camera, under body-camera conditions.

Every number comes from the results directory: the obstacle columns of ``results.csv``
(part recall, over all parts and over the horizontal and the vertical ones, the first
step's nosing, false contours on the ground: :mod:`benchmarks.metrics.parts`), the walking
sequences' ``sequences.csv`` and ``sequence_parts.csv`` (:mod:`benchmarks.sequence_runner`),
``timing.json`` (the timing benchmarks) and the example maps under ``maps/``. The section
appears only when the results hold obstacle scenes (rows with a part recall).

The results' part columns are raw (a part is found by its matched fraction); this section
applies the flood rule (:mod:`benchmarks.metrics.flood`) map by map, and frame by frame on
the walks: a map that takes more than :data:`~benchmarks.metrics.flood.FLOODED_GROUND` of
the walkable ground for contour finds no part.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from benchmarks.metrics.flood import FLOODED_GROUND, flooded, unflooded
from benchmarks.sequence_runner import read_sequences

from . import figures as F
from .common import display_name, read_map
from .document import Bullets, Heading, Paragraph

__all__ = [
    "REAL_TIME_FPS",
    "TITLE",
    "first_step_distances",
    "flicker_summary",
    "part_recall_summary",
    "real_time_methods",
    "wearable",
    "wearable_rows",
]

TITLE = "Wearable conditions"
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
#: The suffix of a part score with the flood rule applied map by map.
UNFLOODED = "_unflooded"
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
        One row per (degradation, level, label) in the table's order, clean first:
        ``degradation, level, label``, the mean of each of :data:`COLUMNS` (raw) and of
        their ``_unflooded`` columns (the flood rule per map, :func:`wearable_rows`; NaN
        where no case has it, e.g. the first nosing without stairs), ``flooded`` (the
        share of the maps that flood), ``cases`` (obstacle scenes x seeds) and
        ``shapes``. Empty without obstacle scenes.
    """
    rows = wearable_rows(table)
    if rows.empty:
        return pd.DataFrame()
    columns = [c for c in COLUMNS if c in rows.columns]
    columns += [c + UNFLOODED for c in PART_SCORES if c in rows.columns] + ["flooded"]
    order = {"none": -1, **{d: i for i, d in enumerate(dict.fromkeys(rows["degradation"]))}}
    grouped = rows.groupby(["degradation", "level", "label"], sort=False)
    out = grouped[columns].mean()
    out["cases"] = grouped.size()
    out["shapes"] = grouped["shape"].nunique()
    out = out.reset_index()
    rank = out["degradation"].map(order) * 1e6 + out["level"]
    return out.iloc[np.argsort(rank.to_numpy(), kind="stable")].reset_index(drop=True)


def first_step_distances(parts: pd.DataFrame | None, frames: pd.DataFrame | None = None):
    """Where each method finds and keeps each walk's critical part (the first nosing of
    stairs, a curb's edge...), with the flood rule frame by frame.

    Parameters
    ----------
    parts : pandas.DataFrame or None
        ``sequence_parts.csv`` (:func:`benchmarks.sequence_runner.read_sequences`).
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
        ``timing.json``'s rows (:func:`benchmarks.timing.read_timing`).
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
    from benchmarks.timing import REFERENCE, SOBEL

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


# ---------------------------------------------------------------- text and figures


def _unit(metadata: dict, degradation: str) -> str:
    return metadata.get("degradations", {}).get(degradation, {}).get("unit", "")


def _condition(degradation: str, level: float) -> str:
    return "clean" if degradation == "none" or level == 0 else f"{degradation} {level:g}"


def _units(metadata: dict, kinds) -> str:
    """The units of the degradations ``kinds``, as the run recorded them."""
    known = [(k, _unit(metadata, k)) for k in dict.fromkeys(kinds) if k != "none"]
    return "; ".join(f"`{k}`: {u}" for k, u in known if u)


def _cell(value) -> str:
    return "\u2014" if value is None or not np.isfinite(value) else f"{value:.3f}"


def _recall_figure(summary: pd.DataFrame, metadata: dict, colors: dict) -> Figure:
    """Part recall against the level of each degradation, one panel per degradation, one
    line per method (``label``: its display name, the key of ``colors``); level 0 is the
    clean scene. The part recall is the flood rule's (per map); a cross marks a condition
    where some of a method's maps flood the ground."""
    clean = summary[summary["degradation"] == "none"]
    kinds = [d for d in dict.fromkeys(summary["degradation"]) if d != "none"]
    ncols = min(3, max(1, len(kinds)))
    nrows = -(-len(kinds) // ncols) if kinds else 1
    width, height = 3.4, 2.6
    w, h = width * ncols + 0.3, height * nrows + 0.3
    fig = Figure(figsize=(w, h), dpi=100)
    FigureCanvasAgg(fig)
    axes = np.atleast_2d(fig.subplots(nrows, ncols, squeeze=False))
    # Margins in inches, as the other figures of the report.
    fig.subplots_adjust(
        left=0.62 / w, right=1 - 0.12 / w, bottom=0.55 / h, top=1 - 0.35 / h,
        wspace=0.55 / width, hspace=0.9 / height,
    )  # fmt: skip
    for ax in axes.flat[len(kinds) :]:
        ax.set_visible(False)
    for ax, kind in zip(axes.flat, kinds, strict=False):
        rows = pd.concat([clean, summary[summary["degradation"] == kind]])
        for label, frame in rows.groupby("label", sort=False):
            frame = frame.sort_values("level")
            ax.plot(
                frame["level"], frame["part_recall" + UNFLOODED], marker="o", ms=3,
                color=colors.get(label, "k"), label=label,
            )  # fmt: skip
            some = frame[frame["flooded"] > 0]
            ax.plot(some["level"], some["part_recall" + UNFLOODED], "x", ms=8, color="k")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
        ax.set_title(kind.replace("_", " "), fontsize=9)
        unit = _unit(metadata, kind)
        ax.set_xlabel(unit.split(" (")[0] if unit else "level", fontsize=7)
        ax.set_ylabel("part recall", fontsize=8)
        ax.tick_params(labelsize=7)
    axes.flat[0].legend(fontsize=6, loc="best")
    return fig


def _map_folder(ctx, group: str, shape: str, degradation: str, level: float):
    return ctx.results_dir / "maps" / group / f"{shape}_none0_{degradation}{level:g}"


def _cells(ctx, folder) -> list:
    cells = [
        ("image", read_map(folder / "image.png")),
        ("ground truth", read_map(folder / "truth.png")),
    ]
    return cells + [
        (display_name(ctx.metadata, lab), read_map(folder / f"{lab}.png")) for lab in ctx.labels
    ]


def _example_figures(ctx) -> list:
    """A mosaic of each obstacle (clean) and one of each degradation at its strongest
    level (on the first obstacle), from the maps the run saved (those of the first seed,
    in folders named by the case's own degradation: a clean case may be level 0 of any)."""
    if not (ctx.results_dir / "maps").is_dir():
        return [Paragraph("Not in this results directory: example maps (the run used --no-maps).")]
    table = ctx.table
    rows = table[(table["protocol"] == "default") & table["part_recall"].notna()]
    group = rows["group"].iloc[0]
    rows = rows[rows["group"] == group]
    scenes = []
    for shape in dict.fromkeys(rows["shape"]):
        clean = rows[(rows["shape"] == shape) & (rows["level"] == 0)]
        if clean.empty:
            continue
        folder = _map_folder(ctx, group, shape, clean["degradation"].iloc[0], 0.0)
        if folder.is_dir():
            scenes.append((shape, _cells(ctx, folder)))
    first_shape = rows["shape"].iloc[0]
    mine = rows[(rows["shape"] == first_shape) & (rows["level"] > 0)]
    degraded = [] if not scenes else [("clean", scenes[0][1])]
    for kind in dict.fromkeys(mine["degradation"]):
        level = float(mine.loc[mine["degradation"] == kind, "level"].max())
        folder = _map_folder(ctx, group, first_shape, kind, level)
        if folder.is_dir():
            degraded.append((f"{kind}\n{level:g}", _cells(ctx, folder)))
    blocks = []
    if scenes:
        blocks.append(
            ctx.add_figure(
                "wearable_scenes",
                F.maps_figure(scenes),
                f"Each obstacle of group `{group}`, clean (first evaluation seed): image, "
                "ground truth and each method's map at its defaults",
            )
        )
    if degraded:
        blocks.append(
            ctx.add_figure(
                "wearable_degradations",
                F.maps_figure(degraded),
                f"`{first_shape}` under each degradation at its strongest level: image, ground "
                "truth (rolling shutter moves it with the geometry) and each method's map",
            )
        )
    if not blocks:
        blocks.append(Paragraph("Not in this results directory: maps of the obstacle scenes."))
    return blocks


# ---------------------------------------------------------------- the section


def _protocol(ctx, rows: pd.DataFrame) -> Paragraph:
    meta, prof = ctx.metadata, ctx.profile
    parts = meta.get("parts", {})
    found = parts.get("found_fraction")
    found_text = f"at least {found:g} of" if found is not None else "enough of"
    groups = list(dict.fromkeys(rows["group"]))
    described = meta.get("scenes", {}).get(groups[0], {}).get("shapes", {})
    camera = next((s.get("camera") for s in described.values() if s.get("camera")), None)
    camera_text = (
        f"a pinhole camera {camera['height']:g} m high, pitched {camera['pitch']:g}\u00b0 "
        f"down, {camera['hfov']:g}\u00b0 wide"
        if camera
        else "the scenes' camera (not recorded)"
    )
    size = "x".join(str(v) for v in meta.get("scenes", {}).get(groups[0], {}).get("size", []))
    return Paragraph(
        f"The urban obstacles ({', '.join(dict.fromkeys(rows['shape']))}; group "
        f"{', '.join(f'`{g}`' for g in groups)}, {size} images) seen through {camera_text}, "
        f"textured surfaces drawn from the evaluation seeds {prof.get('seeds', '?')}; every "
        "method at its defaults (the default protocol). A critical part (a step's nosing, "
        "a curb's edge, a pole's side, a door's leaf...) is found when "
        f"{found_text} its contour pixels are matched, one to one, within "
        f"{prof.get('max_dist', 1.0):g} px; part recall is the share of the visible parts "
        "found, here the mean over the obstacles and seeds. A part is horizontal or "
        f"vertical {parts.get('orientation', 'by its orientation in the image')}. The "
        "ground's false contour rate is the share of the walkable ground's pixels detected "
        f"with no true contour within {prof.get('max_dist', 1.0):g} px (texture and shadow "
        "edges taken for contour). The body-camera degradations work in linear light and "
        "leave the ground truth as it is; the rolling-shutter skew moves the geometry, and "
        "the ground truth with it."
    )


def _wide(frame: pd.DataFrame, index: list[str], value: str) -> pd.DataFrame:
    """``value`` with ``index`` as rows, in the order of ``frame``, and labels as columns."""
    order = pd.MultiIndex.from_tuples(list(dict.fromkeys(frame[index].itertuples(index=False))))
    label = "label" if "label" in frame.columns else "method"
    return frame.set_index([*index, label])[value].unstack(label).reindex(order)


def _best(summary: pd.DataFrame, labels: list[str]) -> dict:
    """Per (degradation, level): the labels with the highest part recall under the flood
    rule (ties within np.isclose), or [] when no method finds a part."""
    wide = _wide(summary, ["degradation", "level"], "part_recall" + UNFLOODED)
    out = {}
    for key in wide.index:
        values = wide.loc[key, [lab for lab in labels if lab in wide.columns]].astype(float)
        top = values.max()
        found = np.isfinite(top) and top > 0
        out[key] = [lab for lab in values.index if found and np.isclose(values[lab], top)]
    return out


def _flood_cell(value: float, raw: float, share: float) -> str:
    """A part score under the flood rule; the raw one and a dagger when maps flooded."""
    if not share > 0:
        return _cell(value)
    return f"{_cell(value)}\u2020 (raw {_cell(raw)}, {share:.0%} flooded)"


def _recall_table(ctx, summary: pd.DataFrame):
    index = ["degradation", "level"]
    wide = _wide(summary, index, "part_recall" + UNFLOODED)
    raw = _wide(summary, index, "part_recall")
    share = _wide(summary, index, "flooded")
    labels = [lab for lab in ctx.labels if lab in wide.columns]
    best = _best(summary, labels)
    display = pd.DataFrame(
        {
            "condition": [_condition(d, lv) for d, lv in wide.index],
            **{
                lab: [
                    _flood_cell(wide.loc[key, lab], raw.loc[key, lab], share.loc[key, lab])
                    for key in wide.index
                ]
                for lab in labels
            },
            "best": [", ".join(best[key]) or "none" for key in wide.index],
        }
    )
    return ctx.add_table(
        "wearable_part_recall",
        summary,
        display,
        "Part recall per condition and method (mean over the obstacles and seeds), a map "
        f"that takes more than {FLOODED_GROUND:g} of the walkable ground for contour finding "
        "no part; \u2020: some maps flooded, with the raw part recall (every part found by "
        "its matched fraction) and the share of the maps that flooded",
    )


def _overall_table(ctx, rows: pd.DataFrame):
    """Per method, the mean over every condition of each obstacle score, the part
    scores under the flood rule per map, the raw part recall beside them."""
    scores = [c + UNFLOODED for c in PART_SCORES if c in rows.columns]
    columns = [*scores, "part_recall", "ground_false_rate", "flooded"]
    per_condition = rows.groupby(["degradation", "level", "label"], sort=False)[columns].mean()
    overall = per_condition.groupby("label", sort=False).mean()
    overall = overall.reindex([lab for lab in ctx.labels if lab in overall.index])
    names = {
        "part_recall" + UNFLOODED: "part recall",
        "part_recall_horizontal" + UNFLOODED: "horizontal parts",
        "part_recall_vertical" + UNFLOODED: "vertical parts",
        "first_nosing_found" + UNFLOODED: "first nosing found",
        "part_recall": "part recall, raw (flooded maps count)",
        "ground_false_rate": "false contours on the ground",
        "flooded": "maps flooded",
    }
    display = pd.DataFrame(
        {"method": overall.index, **{names[c]: [_cell(v) for v in overall[c]] for c in columns}}
    )
    return ctx.add_table(
        "wearable_overall",
        overall.reset_index(),
        display,
        "Obstacle scores per method, mean over the conditions (each condition's mean over "
        "the obstacles and seeds). The part scores count every part of a map that takes "
        f"more than {FLOODED_GROUND:g} of the walkable ground for contour as not found (per "
        "map); the raw part recall does not",
    )


def _metres(value, frame, start) -> str:
    """A distance along a walk: "never", or "\u2265 start" when found on the first
    frame (the walk began too close to say where it would have been found)."""
    if value is None or not np.isfinite(value):
        return "never"
    if frame == 0 and start is not None and np.isfinite(start):
        return f"\u2265 {start:.2f} m (first frame)"
    return f"{value:.2f} m"


def _distance_blocks(ctx) -> list:
    tables = read_sequences(ctx.results_dir)
    if tables is None:
        return [
            Paragraph(
                "No walking sequences in this results directory (`sequences.csv`, "
                "`sequence_parts.csv`): the distance at which the first step is found, and "
                "flicker, are not measured here."
            )
        ]
    frames, parts = tables["sequences"], tables["sequence_parts"]
    blocks = []
    walks = flicker_summary(frames)
    distances = first_step_distances(parts, frames)

    if not distances.empty:
        start = distances["start_m"] if "start_m" in distances else [np.nan] * len(distances)
        raw = [
            "" if flood == 0 else f"{_metres(f, None, None)} / {_metres(k, None, None)}"
            for f, k, flood in zip(
                distances["raw_found_distance_m"],
                distances["raw_kept_distance_m"],
                distances["flooded_frames"],
                strict=True,
            )
        ]
        display = pd.DataFrame(
            {
                "walk": [
                    f"{o}, {_condition(d, lv)}, seed {s}"
                    for o, d, lv, s in distances[
                        ["obstacle", "degradation", "level", "seed"]
                    ].itertuples(index=False)
                ],
                "method": distances["method"],
                "part": distances["part"],
                "found at": [
                    _metres(v, f, s)
                    for v, f, s in zip(
                        distances["found_distance_m"], distances["found_frame"], start, strict=True
                    )
                ],
                "kept from": [
                    _metres(v, f, s)
                    for v, f, s in zip(
                        distances["kept_distance_m"], distances["kept_frame"], start, strict=True
                    )
                ],
                "flooded frames": [
                    f"{int(n)} of {int(t)}"
                    for n, t in zip(distances["flooded_frames"], distances["frames"], strict=True)
                ],
                "raw found / kept": raw,
            }
        )
        blocks.append(
            ctx.add_table(
                "wearable_first_step",
                distances,
                display,
                "Each walk's critical part (the first step's nosing of stairs, a curb's top "
                "edge, a door leaf's left edge, a post's base): the camera's distance to the "
                "obstacle when a method first finds it, and from which it finds it in every "
                "later frame, a frame whose map takes more than "
                f"{FLOODED_GROUND:g} of the walkable ground for contour finding nothing; "
                "\u2265: found on the walk's first frame (it may have been found farther); "
                "raw: the same without the flood rule, where frames flooded",
            )
        )
    span = "; ".join(
        f"{o}: {a:.2f} m to {b:.2f} m in {n} frames at {f:g} fps"
        for (o, a, b, n, f) in walks.drop_duplicates(["obstacle"])[
            ["obstacle", "from_m", "to_m", "frames", "fps"]
        ].itertuples(index=False)
    )
    blocks.insert(
        0,
        Paragraph(
            "Walks towards an obstacle at 1.4 m/s with bob, sway and roll, every frame with "
            f"exact ground truth ({span}). A part is found in a frame by the rule above, and "
            "not in a frame whose map floods the ground; \u201ckept\u201d is the first "
            "frame from which it is found in every later frame. Flicker is the share of "
            "detected contour pixels that appear or vanish between consecutive frames "
            "beyond what the known motion explains."
        ),
    )
    keys = ["obstacle", "degradation", "level"]
    wide = _wide(walks, keys, "flicker")
    share = _wide(walks, keys, "flooded")
    labels = [lab for lab in ctx.labels if lab in wide.columns]
    display = pd.DataFrame(
        {
            "walk": [f"{o}, {_condition(d, lv)}" for o, d, lv in wide.index],
            **{
                lab: [
                    _cell(v) + (f"\u2020 ({f:.0%} flooded)" if f > 0 else "")
                    for v, f in zip(wide[lab], share[lab], strict=True)
                ]
                for lab in labels
            },
        }
    )
    blocks.append(
        ctx.add_table(
            "wearable_flicker",
            walks,
            display,
            "Flicker per walk and method (mean over the frames after the first; lower is "
            f"steadier); \u2020: the share of frames whose map takes more than "
            f"{FLOODED_GROUND:g} of the walkable ground for contour (steady because they "
            "mark everything)",
        )
    )
    return blocks


def _speed_blocks(ctx) -> list:
    from benchmarks import timing

    path = ctx.results_dir / "timing.json"
    if not path.is_file():
        return [
            Paragraph(
                f"Speed at {SPEED_SIZE}: no `timing.json` (the timing benchmarks of `tox -e "
                "bench`) in this results directory, so which methods reach "
                f"{REAL_TIME_FPS:g} fps on one core is not stated here."
            )
        ]
    rows, _ = timing.read_timing(path)
    speed = real_time_methods(rows, ctx.metadata.get("methods", {}))
    if speed.empty:
        return [Paragraph(f"Speed: `timing.json` has no {SPEED_SIZE} rows of these methods.")]
    size = "x".join(str(v) for v in reversed(ctx.profile.get("size", [])))
    labels = speed[~speed["method"].isin([timing.REFERENCE, timing.SOBEL])]
    fast = labels[labels["real_time"]]
    display = pd.DataFrame(
        {
            "method": speed["label"],
            "implementation timed": speed["implementation"],
            "timed as": [f"`{m}`" for m in speed["method"]],
            "slowest frame (ms)": [
                "not timed" if not np.isfinite(v) else f"{v:.3f}" for v in speed["slowest_ms"]
            ],
            "fps": ["\u2014" if not np.isfinite(v) else f"{v:.0f}" for v in speed["fps"]],
            f"\u2265 {REAL_TIME_FPS:g} fps": ["yes" if r else "no" for r in speed["real_time"]],
        }
    )
    return [
        Paragraph(
            f"Speed at {SPEED_SIZE} on one core, from the timing benchmarks (`timing.json`: "
            "median time per frame, single-threaded, on its slowest of the frames timed); "
            f"the accuracy above is at the profile's {size or '?'} (width x height, as "
            f"{SPEED_SIZE}). The benchmarks time each "
            "registry name once, with the quick profile's parameters of its first label, so "
            "labels of one method share its time. Reaching "
            f"{REAL_TIME_FPS:g} fps: " + (", ".join(fast["label"]) if len(fast) else "none") + "."
        ),
        ctx.add_table(
            "wearable_speed",
            speed,
            display,
            f"Frames per second at {SPEED_SIZE} on one core per profile label, with the "
            "implementation its detect() runs, and OpenCV's compiled references beside",
        ),
    ]


def wearable(ctx) -> list:
    """The section's blocks, none without obstacle scenes. ``ctx`` needs ``table``,
    ``metadata``, ``profile``, ``labels``, ``colors``, ``results_dir``, ``add_table`` and
    ``add_figure``, as :class:`reports.build._Context` has."""
    rows = wearable_rows(ctx.table)
    if rows.empty:
        return []
    summary = part_recall_summary(ctx.table)
    named = summary.assign(label=[display_name(ctx.metadata, lab) for lab in summary["label"]])
    units = _units(ctx.metadata, rows["degradation"])
    blocks = [Heading(TITLE), _protocol(ctx, rows)]
    if units:
        blocks.append(Paragraph(f"Degradation levels are in these units: {units}."))
    blocks.append(_recall_table(ctx, summary))
    blocks.append(
        ctx.add_figure(
            "wearable_part_recall",
            _recall_figure(named, ctx.metadata, ctx.colors),
            "Part recall against the level of each degradation (0: clean), per method, a map "
            f"that takes more than {FLOODED_GROUND:g} of the walkable ground for contour "
            "finding no part; \u00d7: some of the method's maps flooded there",
        )
    )
    blocks.append(_overall_table(ctx, rows))
    labels = [lab for lab in ctx.labels if lab in set(summary["label"])]
    lines = []
    for key, best in _best(summary, labels).items():
        frame = summary[(summary["degradation"] == key[0]) & (summary["level"] == key[1])]
        frame = frame.set_index("label")
        some = [
            f"{lab} ({frame.loc[lab, 'flooded']:.0%})"
            for lab in labels
            if frame.loc[lab, "flooded"] > 0
        ]
        text = f"{_condition(*key)}: "
        if not best:
            text += "no method finds a part"
        else:
            value = frame.loc[best[0], "part_recall" + UNFLOODED]
            text += f"highest part recall {', '.join(best)} ({value:.3f})"
        lines.append(text + (f"; maps flooded: {', '.join(some)}." if some else "."))
    blocks.append(Bullets(tuple(lines)))
    blocks += _distance_blocks(ctx)
    blocks += _speed_blocks(ctx)
    blocks += _example_figures(ctx)
    return blocks
