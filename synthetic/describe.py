"""``describe_scenes``: the generators' actual parameters, for metadata and reports.

Every number comes from the constants the generators draw with (:mod:`synthetic.shapes`)
and the contour definitions of :mod:`synthetic.raster`, so the description cannot drift
from what :func:`synthetic.make_scene` does.
"""

from __future__ import annotations

from bench_common.naming import unknown_name_error

from . import street
from .materials import MATERIALS
from .obstacles import OBSTACLES
from .pinhole import Camera
from .raster import CONTOURS
from .scene import SCENES, check_size
from .shapes import SHAPES
from .shapes.geometry import room
from .shapes.specs import DRAWN, FEWEST_STEPS, FIXED, LEVELS, MARGIN, ROWS_PER_STEP, STEP_CHOICES

__all__ = ["describe_scenes"]


def _scales(size) -> dict:
    """The pixel length of each :class:`synthetic.shapes.specs.Draw` scale that the image fixes."""
    h, w = size
    return {
        "room": room(size),
        "half_room": room(size) / 2,
        "width-3": w - 1 - 2 * MARGIN,
        "height-3": h - 1 - 2 * MARGIN,
        "degrees": 1.0,
    }


def _drawn(shape: str, size) -> dict:
    scales = _scales(size)
    out = {}
    for name, draw in DRAWN[shape].items():
        entry = {
            "distribution": "uniform",
            "fraction": [draw.low, draw.low + draw.span],
            "of": draw.scale,
            "unit": "degrees" if draw.scale == "degrees" else "px",
        }
        if draw.scale in scales:  # the door's width and frame scale with its drawn sides
            scale = scales[draw.scale]
            entry["range"] = [draw.value(0.0, scale), draw.value(1.0, scale)]
        out[name] = entry
    return out


def _obstacle(name: str) -> dict:
    """An obstacle's parameters (default and range), camera, materials and lighting."""
    camera = Camera()
    return {
        "description": OBSTACLES[name].description,
        "params": {
            key: {"default": default, "range": [low, high], "description": text}
            for key, (default, low, high, text) in OBSTACLES[name].params.items()
        },
        "camera": {f: getattr(camera, f) for f in street.CAMERA_FIELDS},
        "materials": {
            m.name: {"reflectance": m.reflectance, "description": m.description}
            for m in MATERIALS.values()
        },
        "lighting": {
            "ambient": street.AMBIENT,
            "ambient_by_orientation": "ambient * (1 + n_z) / 2 on a surface of unit normal n "
            "(all of it on a horizontal surface, half on a vertical one)",
            "direct": street.DIRECT,
            "white_reflectance": street.WHITE,
            "sun_default": {"elevation": 45.0, "azimuth": 30.0},
        },
        "part_tolerance_px": street.PART_TOLERANCE,
        "antialias": street.ANTIALIAS,
    }


def describe_scenes(shapes=None, *, size=(256, 256), contour="inner4") -> dict:
    """The parameters :func:`synthetic.make_scene` draws or fixes, per generator.

    Parameters
    ----------
    shapes : iterable of str, optional
        Generator names (:data:`synthetic.SCENES`); all of :data:`synthetic.SHAPES` by
        default. An obstacle in perspective is described by its parameters' defaults and
        ranges, the default camera, the materials and the lighting.
    size : (int, int), optional
        ``(height, width)`` of the images, which fixes the pixel ranges.
    contour : str, optional
        The ground-truth definition (:data:`synthetic.CONTOURS`) to describe.

    Returns
    -------
    dict
        JSON-serialisable: ``size``, ``contour`` (``name`` and ``definition``),
        ``margin`` (drawn shapes lie in ``[margin, W - 1 - margin] x [margin, H - 1 -
        margin]``) and ``shapes``, each with its ``description``, ``gray_levels`` (fixed,
        never drawn), ``drawn`` (each drawn parameter: uniform ``fraction`` of the scale
        ``of``, and its pixel or degree ``range`` when the image size fixes it), ``fixed``
        (other defaults), ``position`` (the range of the drawn centre) and, for the
        staircase, ``steps``.

    Examples
    --------
    >>> d = describe_scenes(["circle"], size=(64, 64))
    >>> d["shapes"]["circle"]["gray_levels"]
    {'foreground': 200, 'background': 50}
    """
    size = check_size(size)
    names = list(SHAPES) if shapes is None else list(shapes)
    for name in names:
        if not isinstance(name, str) or name not in SCENES:
            raise unknown_name_error("shape", name, SCENES)
    if not isinstance(contour, str) or contour not in CONTOURS:
        raise unknown_name_error("contour", contour, CONTOURS)
    h, w = size
    position = {
        "rule": "uniform, such that the drawn shape lies inside the margins",
        "x": [MARGIN, w - 1 - MARGIN],
        "y": [MARGIN, h - 1 - MARGIN],
    }
    described = {}
    for name in names:
        if name in OBSTACLES:
            described[name] = _obstacle(name)
            continue
        entry = {
            "description": SHAPES[name].description,
            "gray_levels": dict(LEVELS[name]),
            "drawn": _drawn(name, size),
            "fixed": dict(FIXED.get(name, {})),
            "position": position,
        }
        if name == "staircase":
            entry["steps"] = {
                "range": [FEWEST_STEPS, FEWEST_STEPS + STEP_CHOICES - 1],
                "at_most_one_per_rows": ROWS_PER_STEP,
            }
        described[name] = entry
    return {
        "size": [h, w],
        "contour": {"name": contour, "definition": CONTOURS[contour]},
        "margin": MARGIN,
        "shapes": described,
    }
