"""Report section: the urban obstacles of a chest-worn camera, under body-camera conditions.

Every number comes from the results directory: the obstacle columns of ``results.csv``
(part recall, over all parts and over the horizontal and the vertical ones, the first
step's nosing, false contours on the ground: :mod:`benchmarks.metrics.parts`), the walking
sequences' ``sequences.csv`` and ``sequence_parts.csv`` (:mod:`benchmarks.sequence_runner`),
``timing.json`` (the timing benchmarks) and the example maps under ``maps/``. The section
appears only when the results hold obstacle scenes (rows with a part recall).
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from benchmarks.runner import read_side_table

from . import figures as F
from .claims import FLOODED_GROUND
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
#: The obstacle columns of results.csv this section reads.
COLUMNS = (
    "part_recall",
    "part_recall_horizontal",
    "part_recall_vertical",
    "first_nosing_found",
    "ground_false_rate",
)


def wearable_rows(table: pd.DataFrame) -> pd.DataFrame:
    """The default-protocol rows of obstacle scenes (a part recall), each scene once:
    every level-0 row is the clean scene, ``degradation`` ``"none"``."""
    if "part_recall" not in table.columns:
        return table.iloc[:0]
    rows = table[(table["protocol"] == "default") & table["part_recall"].notna()]
    rows = rows.assign(degradation=rows["degradation"].where(rows["level"] != 0, "none"))
    keys = ["group", "shape", "sweep", "sweep_value", "degradation", "level", "seed", "label"]
    return rows.drop_duplicates(subset=keys, keep="first")


def part_recall_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Mean obstacle scores per condition and method, over the obstacles and seeds.

    Returns
    -------
    pandas.DataFrame
        One row per (degradation, level, label) in the table's order, clean first:
        ``degradation, level, label``, the mean of each of :data:`COLUMNS` (NaN where no
        case has it, e.g. the first nosing without stairs), ``cases`` (obstacle scenes x
        seeds) and ``shapes``. Empty without obstacle scenes.
    """
    rows = wearable_rows(table)
    if rows.empty:
        return pd.DataFrame()
    columns = [c for c in COLUMNS if c in rows.columns]
    order = {"none": -1, **{d: i for i, d in enumerate(dict.fromkeys(rows["degradation"]))}}
    grouped = rows.groupby(["degradation", "level", "label"], sort=False)
    out = grouped[columns].mean()
    out["cases"] = grouped.size()
    out["shapes"] = grouped["shape"].nunique()
    out = out.reset_index()
    rank = out["degradation"].map(order) * 1e6 + out["level"]
    return out.iloc[np.argsort(rank.to_numpy(), kind="stable")].reset_index(drop=True)


def first_step_distances(parts: pd.DataFrame | None) -> pd.DataFrame:
    """Where each method finds and keeps each walk's critical parts (the first nosing).

    Parameters
    ----------
    parts : pandas.DataFrame or None
        ``sequence_parts.csv``.

    Returns
    -------
    pandas.DataFrame
        Its rows of critical parts: ``obstacle, degradation, level, seed, method, part,
        found_frame, found_distance_m, kept_frame, kept_distance_m`` (NaN: never).
    """
    if parts is None or parts.empty or "critical" not in parts.columns:
        return pd.DataFrame()
    critical = parts[parts["critical"].astype(str).str.lower() == "true"]
    keep = ["obstacle", "degradation", "level", "seed", "method", "part"]
    keep += ["found_frame", "found_distance_m", "kept_frame", "kept_distance_m"]
    return critical[[c for c in keep if c in critical.columns]].reset_index(drop=True)


def flicker_summary(frames: pd.DataFrame | None) -> pd.DataFrame:
    """Mean flicker (and tolerance F1) per walk and method, over the frames that have one.

    Returns
    -------
    pandas.DataFrame
        ``obstacle, degradation, level, method, flicker, tol_f1, ground_false_rate,
        frames, from_m, to_m`` (the camera's distance to the obstacle at the first and the
        last frame).
    """
    if frames is None or frames.empty or "flicker" not in frames.columns:
        return pd.DataFrame()
    keys = ["obstacle", "degradation", "level", "method"]
    grouped = frames.groupby(keys, sort=False)
    out = grouped[["flicker", "tol_f1", "ground_false_rate"]].mean()
    out["frames"] = grouped.size()
    out["from_m"] = grouped["distance_m"].max()
    out["to_m"] = grouped["distance_m"].min()
    return out.reset_index()


def real_time_methods(rows: list[dict], methods: dict) -> pd.DataFrame:
    """Frames per second at 640x480 of each profile method the timing benchmarks timed.

    Parameters
    ----------
    rows : list of dict
        ``timing.json``'s rows (:func:`benchmarks.timing.read_timing`).
    methods : dict
        ``metadata["methods"]``: label -> ``{"method": registry name, ...}``.

    Returns
    -------
    pandas.DataFrame
        ``method`` (registry name), ``frames`` (the frames timed), ``slowest_ms`` (the
        median time on its slowest frame), ``fps`` (1 / that) and ``real_time`` (fps at
        least :data:`REAL_TIME_FPS`), in the profile's order.
    """
    names = list(dict.fromkeys(m.get("method") for m in methods.values()))
    timed = pd.DataFrame([r for r in rows if r.get("size") == SPEED_SIZE])
    if timed.empty or "method" not in timed.columns:
        return pd.DataFrame()
    out = []
    for name in names:
        mine = timed[timed["method"] == name]
        if mine.empty:
            continue
        slowest = float(mine["time_s"].max())
        out.append(
            {
                "method": name,
                "frames": ", ".join(str(f) for f in mine["frame"]),
                "slowest_ms": slowest * 1e3,
                "fps": 1.0 / slowest,
                "real_time": bool(1.0 / slowest >= REAL_TIME_FPS),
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
    clean scene, and a cross marks maps that flood the ground."""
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
                frame["level"], frame["part_recall"], marker="o", ms=3,
                color=colors.get(label, "k"), label=label,
            )  # fmt: skip
            flooded = frame[frame["ground_false_rate"] > FLOODED_GROUND]
            ax.plot(flooded["level"], flooded["part_recall"], "x", ms=8, color="k")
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
    from .build import _display_name, _read_map

    cells = [
        ("image", _read_map(folder / "image.png")),
        ("ground truth", _read_map(folder / "truth.png")),
    ]
    return cells + [
        (_display_name(ctx.metadata, lab), _read_map(folder / f"{lab}.png")) for lab in ctx.labels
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


def _recall_table(ctx, summary: pd.DataFrame):
    wide = _wide(summary, ["degradation", "level"], "part_recall")
    flooded = _wide(summary, ["degradation", "level"], "ground_false_rate") > FLOODED_GROUND
    labels = [lab for lab in ctx.labels if lab in wide.columns]

    def cell(key, lab) -> str:
        return _cell(wide.loc[key, lab]) + ("\u2020" if flooded.loc[key, lab] else "")

    def best(key) -> str:
        usable = wide.loc[key, labels].where(~flooded.loc[key, labels].astype(bool))
        if not np.isfinite(usable.to_numpy(dtype=float)).any() or usable.max() == 0:
            return "none"
        return ", ".join(lab for lab in labels if np.isclose(usable[lab], usable.max()))

    display = pd.DataFrame(
        {
            "condition": [_condition(d, lv) for d, lv in wide.index],
            **{lab: [cell(key, lab) for key in wide.index] for lab in labels},
            "best (not flooded)": [best(key) for key in wide.index],
        }
    )
    return ctx.add_table(
        "wearable_part_recall",
        summary,
        display,
        "Part recall per condition and method (mean over the obstacles and seeds); \u2020: "
        f"the maps take more than {FLOODED_GROUND:g} of the ground for contour (mean ground "
        "false rate), so they \u201cfind\u201d every part by marking everything",
    )


def _overall_table(ctx, rows: pd.DataFrame):
    """Per method, the mean over every condition of each obstacle score."""
    columns = [c for c in COLUMNS if c in rows.columns]
    flooded = rows["ground_false_rate"] > FLOODED_GROUND
    rows = rows.assign(usable_part_recall=rows["part_recall"].mask(flooded, 0.0))
    columns.insert(1, "usable_part_recall")
    per_condition = rows.groupby(["degradation", "level", "label"], sort=False)[columns].mean()
    overall = per_condition.groupby("label", sort=False).mean()
    overall = overall.reindex([lab for lab in ctx.labels if lab in overall.index])
    names = {
        "part_recall": "part recall",
        "usable_part_recall": f"part recall, flooded maps (> {FLOODED_GROUND:g}) none",
        "part_recall_horizontal": "horizontal parts",
        "part_recall_vertical": "vertical parts",
        "first_nosing_found": "first nosing found",
        "ground_false_rate": "false contours on the ground",
    }
    display = pd.DataFrame(
        {"method": overall.index, **{names[c]: [_cell(v) for v in overall[c]] for c in columns}}
    )
    return ctx.add_table(
        "wearable_overall",
        overall.reset_index(),
        display,
        "Obstacle scores per method, mean over the conditions (each condition's mean over "
        "the obstacles and seeds); the second column counts the parts of a map that takes "
        f"more than {FLOODED_GROUND:g} of the ground for contour as not found",
    )


def _distance_blocks(ctx) -> list:
    parts = read_side_table(ctx.results_dir, "sequence_parts")
    frames = read_side_table(ctx.results_dir, "sequences")
    if parts is None or frames is None:
        return [
            Paragraph(
                "No walking sequences in this results directory (`sequences.csv`, "
                "`sequence_parts.csv`): the distance at which the first step is found, and "
                "flicker, are not measured here."
            )
        ]
    blocks = []
    walks = flicker_summary(frames)
    distances = first_step_distances(parts)

    def metres(value) -> str:
        return "never" if value is None or not np.isfinite(value) else f"{value:.2f} m"

    if not distances.empty:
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
                "found at": [metres(v) for v in distances["found_distance_m"]],
                "kept from": [metres(v) for v in distances["kept_distance_m"]],
            }
        )
        blocks.append(
            ctx.add_table(
                "wearable_first_step",
                distances,
                display,
                "The first step's nosing on each walk: the camera's distance to the obstacle "
                "when a method first finds it, and from which it finds it in every later frame",
            )
        )
    span = "; ".join(
        f"{o}: {a:.2f} m to {b:.2f} m in {n} frames"
        for (o, a, b, n) in walks.drop_duplicates(["obstacle"])[
            ["obstacle", "from_m", "to_m", "frames"]
        ].itertuples(index=False)
    )
    blocks.insert(
        0,
        Paragraph(
            "Walks towards an obstacle at 1.4 m/s with bob, sway and roll, every frame with "
            f"exact ground truth ({span}). A part is found in a frame by the rule above; "
            "\u201ckept\u201d is the first frame from which it is found in every later frame. "
            "Flicker is the share of detected contour pixels that appear or vanish between "
            "consecutive frames beyond what the known motion explains."
        ),
    )
    keys = ["obstacle", "degradation", "level"]
    wide = _wide(walks, keys, "flicker")
    flooded = _wide(walks, keys, "ground_false_rate") > FLOODED_GROUND
    labels = [lab for lab in ctx.labels if lab in wide.columns]
    display = pd.DataFrame(
        {
            "walk": [f"{o}, {_condition(d, lv)}" for o, d, lv in wide.index],
            **{
                lab: [
                    _cell(v) + ("\u2020" if f else "")
                    for v, f in zip(wide[lab], flooded[lab], strict=True)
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
            f"steadier); \u2020: the maps take more than {FLOODED_GROUND:g} of the ground for "
            "contour (mean over the frames): steady because they mark everything",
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
    fast, slow = speed[speed["real_time"]], speed[~speed["real_time"]]
    blocks = [
        Paragraph(
            f"Speed at {SPEED_SIZE} on one core, from the timing benchmarks (`timing.json`: "
            "median time per frame, single-threaded, on its slowest of the frames timed). "
            f"Reaching {REAL_TIME_FPS:g} fps: "
            + (", ".join(fast["method"]) if len(fast) else "none")
            + "; below: "
            + (
                ", ".join(f"{m} ({f:.3g} fps)" for m, f in zip(slow["method"], slow["fps"]))
                if len(slow)
                else "none"
            )
            + "."
        )
    ]
    if len(fast):
        display = pd.DataFrame(
            {
                "method": fast["method"],
                "frames timed": fast["frames"],
                "slowest frame (ms)": [f"{v:.3f}" for v in fast["slowest_ms"]],
                "fps": [f"{v:.0f}" for v in fast["fps"]],
            }
        )
        blocks.append(
            ctx.add_table(
                "wearable_speed",
                speed,
                display,
                f"Methods that reach {REAL_TIME_FPS:g} fps at {SPEED_SIZE} on one core",
            )
        )
    return blocks


def wearable(ctx) -> list:
    """The section's blocks, none without obstacle scenes. ``ctx`` needs ``table``,
    ``metadata``, ``profile``, ``labels``, ``colors``, ``results_dir``, ``add_table`` and
    ``add_figure``, as :class:`reports.build._Context` has."""
    rows = wearable_rows(ctx.table)
    if rows.empty:
        return []
    from .build import _display_name

    summary = part_recall_summary(ctx.table)
    named = summary.assign(label=[_display_name(ctx.metadata, lab) for lab in summary["label"]])
    units = _units(ctx.metadata, rows["degradation"])
    blocks = [Heading(TITLE), _protocol(ctx, rows)]
    if units:
        blocks.append(Paragraph(f"Degradation levels are in these units: {units}."))
    blocks.append(_recall_table(ctx, summary))
    blocks.append(
        ctx.add_figure(
            "wearable_part_recall",
            _recall_figure(named, ctx.metadata, ctx.colors),
            "Part recall against the level of each degradation (0: clean), per method; "
            f"\u00d7: the maps take more than {FLOODED_GROUND:g} of the ground for contour",
        )
    )
    blocks.append(_overall_table(ctx, rows))
    lines = []
    for (degradation, level), frame in summary.groupby(["degradation", "level"], sort=False):
        usable = frame[frame["ground_false_rate"] <= FLOODED_GROUND]
        flooded = ", ".join(frame.loc[frame["ground_false_rate"] > FLOODED_GROUND, "label"])
        text = f"{_condition(degradation, level)}: "
        if usable.empty or usable["part_recall"].max() == 0:
            text += "no map that does not flood the ground finds a part"
        else:
            best = usable.loc[usable["part_recall"].idxmax()]
            text += f"highest part recall {best['label']} ({best['part_recall']:.3f})"
        lines.append(text + (f"; flooded: {flooded}." if flooded else "."))
    blocks.append(Bullets(tuple(lines)))
    blocks += _distance_blocks(ctx)
    blocks += _speed_blocks(ctx)
    blocks += _example_figures(ctx)
    return blocks
