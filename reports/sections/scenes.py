"""Report section: the scenes, described from the generators' parameters the run recorded."""

from __future__ import annotations

import numpy as np

from ..claims import ONE_SIDED_F1, ONE_SIDED_RECALL
from ..document import Bullets, Heading, Paragraph
from .context import Context, chain_text, missing

__all__ = ["scenes"]


def _num(value) -> str:
    """A generator parameter for the text: pixels to 0.1, other numbers as they are."""
    return f"{round(value, 1):g}" if isinstance(value, float) else str(value)


def _drawn_text(name: str, draw: dict, group: dict) -> str:
    """One drawn parameter of a generator, or what the profile's group does with it."""
    sweep = group.get("sweep") or {}
    if name in sweep:
        return f"{name} swept over {sweep[name]} by the profile"
    if name in group.get("params", {}):
        return f"{name} = {group['params'][name]!r}, fixed by the profile"
    unit = draw.get("unit", "")
    unit = "\u00b0" if unit == "degrees" else f" {unit}"
    if "range" in draw:
        return f"{name} {_num(draw['range'][0])}-{_num(draw['range'][1])}{unit}"
    low, high = draw.get("fraction", [np.nan, np.nan])
    of = str(draw.get("of", "?")).replace("_", " ")
    return f"{name} {low:.3g}-{high:.3g} x the {of}"


def _street_text(entry: dict) -> Paragraph | None:
    """The camera, materials and light of a group of obstacle scenes, as recorded."""
    shape = next((s for s in entry.get("shapes", {}).values() if s.get("camera")), None)
    if shape is None:
        return None
    cam, light = shape["camera"], shape.get("lighting", {})
    width = (entry.get("size") or [0, 0])[1]
    focal = width / 2 / np.tan(np.radians(cam["hfov"]) / 2) if width else float("nan")
    materials = ", ".join(
        f"{k} {m['reflectance']:g} ({m.get('description', '')})"
        for k, m in shape.get("materials", {}).items()
    )
    sun = light.get("sun_default", {})
    return Paragraph(
        f"A pinhole camera {cam['height']:g} m above the ground, pitched {cam['pitch']:g}\u00b0 "
        f"down, roll {cam.get('roll', 0):g}\u00b0, {cam['hfov']:g}\u00b0 wide: a focal length "
        f"of {focal:.0f} px at {width} px wide. Surfaces and their reflectances: {materials}. "
        f"Light: {light.get('ambient', '?')} of it from the sky on a level surface "
        f"({light.get('ambient_by_orientation', 'the same on every surface')}; shadows "
        "included), "
        f"{light.get('direct', '?')} from the sun; a reflectance of "
        f"{light.get('white_reflectance', '?')} fully lit is white; the sun "
        f"{sun.get('elevation', '?')}\u00b0 high "
        f"at azimuth {sun.get('azimuth', '?')}\u00b0 unless the profile sets it, casting "
        "shadows. A critical part's pixels are those of the contour within "
        f"{shape.get('part_tolerance_px', '?')} px of its projected polyline."
    )


def _obstacle_text(name: str, shape: dict, group: dict) -> str:
    """An obstacle's description and parameters (the profile's, else the defaults)."""
    given = group.get("params", {})
    values = []
    for key, p in shape.get("params", {}).items():
        value = given.get(key, p.get("default"))
        source = "the profile's" if key in given else "default"
        values.append(f"{key} {value!r} ({p.get('description', '')}; {source})")
    description = shape.get("description", "").rstrip(".")
    return f"`{name}`: {description}; " + ", ".join(values) + "."


def _shape_text(name: str, shape: dict, group: dict) -> str:
    """A generator's description from the parameters the run recorded."""
    if shape.get("camera"):
        return _obstacle_text(name, shape, group)
    levels = ", ".join(f"{k} {v}" for k, v in shape.get("gray_levels", {}).items())
    drawn = [_drawn_text(k, d, group) for k, d in shape.get("drawn", {}).items()]
    description = shape.get("description", "").rstrip(".")
    parts = [f"`{name}`: {description}", f"gray levels fixed ({levels})"]
    if drawn:
        parts.append("drawn uniformly from the seed: " + ", ".join(drawn))
    steps = shape.get("steps")
    if steps:
        low, high = steps.get("range", ["?", "?"])
        parts.append(
            f"steps {low}-{high} (at most one per {steps.get('at_most_one_per_rows', '?')} rows)"
        )
    position = shape.get("position")
    if position:
        parts.append(
            f"centre {position.get('rule', 'drawn')}: x in {position.get('x')}, "
            f"y in {position.get('y')}"
        )
    fixed = {k: v for k, v in shape.get("fixed", {}).items() if k not in group.get("params", {})}
    if fixed:
        parts.append("fixed: " + ", ".join(f"{k} = {v!r}" for k, v in fixed.items()))
    return "; ".join(parts) + "."


def _one_sided_text(name: str, entry: dict) -> list:
    """The cap that ``inner4`` puts on a 1-px detector's recall in multi-region scenes."""
    shapes = [s for s in entry.get("shapes", {}) if s in ONE_SIDED_RECALL]
    if entry.get("contour", {}).get("name") != "inner4" or not shapes:
        return []
    caps = " and ".join(
        f"{ONE_SIDED_RECALL[s]:.2f} on the {s} (F1 about {ONE_SIDED_F1[s]:.2f})" for s in shapes
    )
    return [
        Paragraph(
            f"In group `{name}` several regions meet ({', '.join(shapes)}), and under "
            "`inner4` both sides of every internal boundary are truth pixels, while "
            "against the ground only the object side is. A thin detector that marks each "
            "step on one side only is therefore capped: with one-to-one matching its 1-px "
            "recall is about that of the truth's one-sided version (each internal boundary "
            f"on one side, `synthetic.one_sided_contour`): {caps}, at full precision, "
            "measured on seeds 0-2 at 256 x 256 (other seeds and sizes differ by a few "
            "thousandths). A detector marking both sides, or a thicker line, is not capped."
        )
    ]


def scenes(ctx: Context) -> list:
    blocks = [Heading("Scenes")]
    described = ctx.metadata.get("scenes")
    if not described:
        return blocks + [missing("the scene generators' parameters (`scenes` in metadata.json)")]
    groups = {g.get("group"): g for g in ctx.profile.get("scenes", [])}
    order = [g for g in groups if g in described] + [g for g in described if g not in groups]
    blocks.append(
        Paragraph(
            "Every scene is drawn by `synthetic.make_scene` from its seed, one per evaluation "
            "seed; the parameters below are the generators' own, as the run recorded them. "
            "Degradations are applied to the drawn image; the ground truth is exact from the "
            "geometry."
        )
    )
    for name in order:
        entry, group = described[name], groups.get(name, {})
        contour = entry.get("contour", {})
        size = "x".join(str(v) for v in entry.get("size", []))
        chain = chain_text(group, ctx.metadata)
        blocks.append(
            Paragraph(
                f"Group `{name}`, {size} images. Ground truth `{contour.get('name', '?')}`: "
                f"{contour.get('definition', 'not recorded')}."
                + (f" {chain[0].upper()}{chain[1:]}." if chain else "")
            )
        )
        street = _street_text(entry)
        if street is not None:
            blocks.append(street)
        shapes = entry.get("shapes", {})
        blocks.append(Bullets(tuple(_shape_text(k, v, group) for k, v in shapes.items())))
        blocks += _one_sided_text(name, entry)
    return blocks
