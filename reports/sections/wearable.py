"""Report section: the urban obstacles of a chest-worn camera, under body-camera conditions.

Every number comes from the results directory: the obstacle columns of ``results.csv``
(part recall, over all parts and over the horizontal and the vertical ones, the first
step's nosing, false contours on the ground: :mod:`benchmarks.metrics.parts`), the walking
sequences' ``sequences.csv`` and ``sequence_parts.csv`` (:mod:`bench_common.results.sequences`),
``timing.json`` (the timing benchmarks) and the example maps under ``maps/``. The section
appears only when the results hold obstacle scenes (rows with a part recall).

The results' part columns are raw (a part is found by its matched fraction); this section
applies the flood rule (:mod:`bench_common.results.rules`) map by map, and frame by frame
on the walks: a map that takes more than :data:`~bench_common.results.rules.FLOODED_GROUND` of
the walkable ground for contour finds no part.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from bench_common.results.rules import FLOODED_GROUND
from bench_common.results.sequences import UNFLOODED, read_sequences
from bench_common.results.timing import REFERENCE, SOBEL, TIMING_FILE, read_timing

from ..common import display_name
from ..document import Bullets, Heading, Paragraph
from ..tables import full_groups
from .context import chain_text, condition_text, degradation_unit
from .wearable_figures import example_figures, recall_figure
from .wearable_tables import (
    PART_SCORES,
    REAL_TIME_FPS,
    SPEED_SIZE,
    first_step_distances,
    flicker_summary,
    part_recall_summary,
    real_time_methods,
    wearable_rows,
)

__all__ = ["TITLE", "wearable"]


TITLE = "Wearable conditions"


def _units(metadata: dict, kinds) -> str:
    """The units of the degradations ``kinds``, as the run recorded them."""
    known = [(k, degradation_unit(metadata, k)) for k in dict.fromkeys(kinds) if k != "none"]
    return "; ".join(f"`{k}`: {u}" for k, u in known if u)


def _cell(value) -> str:
    return "\u2014" if value is None or not np.isfinite(value) else f"{value:.3f}"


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


#: A condition of the section: a group's degradation at a level.
CONDITION = ["group", "degradation", "level"]


def _condition_names(ctx) -> dict[str, tuple[str, bool]]:
    """Per group of the section: its name in a condition's text ("" when the section has
    one group and it has no chain; a chained group's is named with its chain's steps, as
    "`dusk` (low_light 4 + jpeg 25)"), and whether it has a chain."""
    groups = list(dict.fromkeys(ctx.table.loc[ctx.table["part_recall"].notna(), "group"]))
    records = {g.get("group"): g for g in ctx.profile.get("scenes", [])}
    names = {}
    for group in groups:
        record = records.get(group, {})
        steps = [*(record.get("before") or []), *(record.get("after") or [])]
        chain = " + ".join(f"{s.get('kind', '?')} {s.get('level', float('nan')):g}" for s in steps)
        name = f"`{group}` ({chain})" if chain else f"`{group}`" if len(groups) > 1 else ""
        names[group] = (name, bool(chain))
    return names


def _condition(names: dict, group: str, degradation: str, level: float) -> str:
    """A condition for the text: :func:`condition_text`, after its group's name from
    :func:`_condition_names`; in a chained group "chain only" (its clean case) or "chain
    and <degradation level>"."""
    text = condition_text(degradation, level)
    name, chained = names.get(group, (f"`{group}`", False))
    if chained:
        text = "chain only" if text == "clean" else f"chain and {text}"
    return f"{name}: {text}" if name else text


def _best(summary: pd.DataFrame, labels: list[str]) -> dict:
    """Per condition (:data:`CONDITION`): the labels with the highest part recall under
    the flood rule (ties within np.isclose), or [] when no method finds a part."""
    wide = _wide(summary, CONDITION, "part_recall" + UNFLOODED)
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
    wide = _wide(summary, CONDITION, "part_recall" + UNFLOODED)
    raw = _wide(summary, CONDITION, "part_recall")
    share = _wide(summary, CONDITION, "flooded")
    labels = [lab for lab in ctx.labels if lab in wide.columns]
    best = _best(summary, labels)
    names = _condition_names(ctx)
    display = pd.DataFrame(
        {
            "condition": [_condition(names, *key) for key in wide.index],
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
    """Per method, the mean over every condition of the groups that hold every obstacle
    (:func:`~reports.tables.full_groups`) of each obstacle score, the part scores under
    the flood rule per map, the raw part recall beside them."""
    groups = full_groups(rows)
    rows = rows[rows["group"].isin(groups)]
    scores = [c + UNFLOODED for c in PART_SCORES if c in rows.columns]
    columns = [*scores, "part_recall", "ground_false_rate", "flooded"]
    per_condition = rows.groupby([*CONDITION, "label"], sort=False)[columns].mean()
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
        "Obstacle scores per method, mean over the conditions of "
        f"{'group' if len(groups) == 1 else 'groups'} {', '.join(f'`{g}`' for g in groups)} "
        "(each condition's mean over the obstacles and seeds; a group of fewer obstacles is "
        "left out, its means would be over others). The part scores count every part of a "
        f"map that takes more than {FLOODED_GROUND:g} of the walkable ground for contour as "
        "not found (per map); the raw part recall does not",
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
                    f"{o}, {condition_text(d, lv)}, seed {s}"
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
            "walk": [f"{o}, {condition_text(d, lv)}" for o, d, lv in wide.index],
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
    path = ctx.results_dir / TIMING_FILE
    if not path.is_file():
        return [
            Paragraph(
                f"Speed at {SPEED_SIZE}: no `timing.json` (the timing benchmarks of `tox -e "
                "bench`) in this results directory, so which methods reach "
                f"{REAL_TIME_FPS:g} fps on one core is not stated here."
            )
        ]
    rows, _ = read_timing(path)
    speed = real_time_methods(rows, ctx.metadata.get("methods", {}))
    if speed.empty:
        return [Paragraph(f"Speed: `timing.json` has no {SPEED_SIZE} rows of these methods.")]
    size = "x".join(str(v) for v in reversed(ctx.profile.get("size", [])))
    labels = speed[~speed["method"].isin([REFERENCE, SOBEL])]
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
    ``add_figure``, as :class:`reports.sections.context.Context` has."""
    rows = wearable_rows(ctx.table)
    if rows.empty:
        return []
    summary = part_recall_summary(ctx.table)
    named = summary.assign(label=[display_name(ctx.metadata, lab) for lab in summary["label"]])
    units = _units(ctx.metadata, rows["degradation"])
    blocks = [Heading(TITLE), _protocol(ctx, rows)]
    if units:
        blocks.append(Paragraph(f"Degradation levels are in these units: {units}."))
    groups = set(rows["group"])
    for group in ctx.profile.get("scenes", []):
        chain = chain_text(group, ctx.metadata) if group.get("group") in groups else ""
        if chain:
            blocks.append(Paragraph(f"Group `{group['group']}`: {chain}."))
    blocks.append(_recall_table(ctx, summary))
    blocks.append(
        ctx.add_figure(
            "wearable_part_recall",
            recall_figure(named, ctx.metadata, ctx.colors),
            "Part recall against the level of each degradation (0: clean), per method, a map "
            f"that takes more than {FLOODED_GROUND:g} of the walkable ground for contour "
            "finding no part; \u00d7: some of the method's maps flooded there",
        )
    )
    blocks.append(_overall_table(ctx, rows))
    labels = [lab for lab in ctx.labels if lab in set(summary["label"])]
    lines, names = [], _condition_names(ctx)
    for key, best in _best(summary, labels).items():
        mine = np.logical_and.reduce([summary[c] == v for c, v in zip(CONDITION, key)])
        frame = summary[mine].set_index("label")
        some = [
            f"{lab} ({frame.loc[lab, 'flooded']:.0%})"
            for lab in labels
            if frame.loc[lab, "flooded"] > 0
        ]
        text = f"{_condition(names, *key)}: "
        if not best:
            text += "no method finds a part"
        else:
            value = frame.loc[best[0], "part_recall" + UNFLOODED]
            text += f"highest part recall {', '.join(best)} ({value:.3f})"
        lines.append(text + (f"; maps flooded: {', '.join(some)}." if some else "."))
    blocks.append(Bullets(tuple(lines)))
    blocks += _distance_blocks(ctx)
    blocks += _speed_blocks(ctx)
    blocks += example_figures(ctx)
    return blocks
