"""The flat shapes by name, and the two ways in: build one, or check its parameters.

:data:`SHAPES` names each generator with its description, parameters and builder
(:mod:`synthetic.shapes.builders`). :func:`build_shape` builds and rasterises a shape;
:func:`check_shape_params` checks what it can of the given parameters without building.
"""

from __future__ import annotations

import types
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bench_common.naming import unknown_name_error

from ..raster import label_map
from .bounds import distinct, param_bound
from .builders import (
    Built,
    Params,
    build_circle,
    build_door,
    build_rectangle,
    build_staircase,
    build_triangle,
)
from .specs import BACKGROUND, FOREGROUND, LEVELS, MIDTONE

__all__ = ["SHAPES", "ShapeSpec", "build_shape", "check_shape_params"]


@dataclass(frozen=True)
class ShapeSpec:
    """One scene generator: its name, description, parameters and builder."""

    name: str
    description: str
    params: dict  # parameter name -> one-line description
    build: Callable


_CENTRE = {"cx": "centre column (x)", "cy": "centre row (y)"}
_CONTRAST = {
    "foreground": f"gray level of the shape (default {FOREGROUND})",
    "background": f"gray level of the ground (default {BACKGROUND})",
}

#: Every scene generator by name (read-only).
SHAPES = types.MappingProxyType(
    {
        spec.name: spec
        for spec in [
            ShapeSpec(
                "rectangle",
                "A filled rectangle, rotated about its centre.",
                {
                    "width": "side along x before rotation (px)",
                    "height": "side along y before rotation (px)",
                    "rotation": "degrees, counter-clockwise on screen (drawn in [0, 90))",
                    **_CENTRE,
                    **_CONTRAST,
                },
                build_rectangle,
            ),
            ShapeSpec(
                "triangle",
                "A filled equilateral triangle inscribed in a circle.",
                {
                    "radius": "circumradius (px)",
                    "rotation": "degrees counter-clockwise on screen; 0 = apex up (drawn in [0, 120))",
                    **_CENTRE,
                    **_CONTRAST,
                },
                build_triangle,
            ),
            ShapeSpec(
                "circle",
                "A filled disk.",
                {"radius": "radius (px)", **_CENTRE, **_CONTRAST},
                build_circle,
            ),
            ShapeSpec(
                "staircase",
                "A flight of stairs seen from the front: alternating riser and tread bands.",
                {
                    "width": "width at the bottom (px)",
                    "height": "height of the flight (px)",
                    "steps": "number of steps (riser + tread each)",
                    "riser_fraction": "share of each step's height that is riser (default 0.5)",
                    "tilt": "perspective: the top is narrower by this fraction (default 0)",
                    "tread": f"gray level of the treads (default {FOREGROUND})",
                    "riser": f"gray level of the risers (default {MIDTONE})",
                    "background": f"gray level of the ground (default {BACKGROUND})",
                    **_CENTRE,
                },
                build_staircase,
            ),
            ShapeSpec(
                "door",
                "A door in its frame (jambs and head); frame_width=0 gives a plain pillar.",
                {
                    "width": "outer width (px)",
                    "height": "outer height (px)",
                    "frame_width": "thickness of the frame (px); 0 for a pillar",
                    "rotation": "degrees counter-clockwise on screen (default 0: axis-aligned)",
                    "door": f"gray level of the leaf (default {FOREGROUND})",
                    "frame": f"gray level of the frame (default {MIDTONE})",
                    "background": f"gray level of the ground (default {BACKGROUND})",
                    **_CENTRE,
                },
                build_door,
            ),
        ]
    }
)


def build_shape(shape: str, size, rng, given: dict) -> tuple[Built, dict, np.ndarray]:
    """Validate ``given`` against the shape's parameters, build it and rasterise it.

    Returns the built regions, the dict of every parameter used and the label map
    (:func:`synthetic.raster.label_map`).

    Raises
    ------
    ValueError
        Also when the shape would show no edge: it covers no pixel centre (an empty
        contour, which every metric scores as perfect for a detector finding nothing),
        or one region covers the whole image.
    """
    _check_names(shape, given)
    params = Params(shape, given)
    built = SHAPES[shape].build(rng, size, params)
    # The message check_shape_params gives, from the given values the build checked.
    _check_not_covering(shape, {k: v for k, v in params.used.items() if k in given}, size)
    labels = label_map(built.regions, size)
    if labels.min() == labels.max():  # one label everywhere: no step anywhere
        what = (
            "it covers no pixel centre of the {}x{} image, so the scene would have no contour"
            if labels.max() == 0
            else "it covers the whole {}x{} image, so the scene would show no edge"
        ).format(*size)
        raise ValueError(f"Invalid geometry for shape {shape!r}: {what}. Got: {params.geometry()}")
    return built, params.used, labels


def _check_names(shape, given: dict) -> None:
    if shape not in SHAPES:
        raise unknown_name_error("shape", shape, SHAPES)
    for name in given:
        if name not in SHAPES[shape].params:
            raise unknown_name_error(
                "parameter", name, SHAPES[shape].params, context=f" for shape {shape!r}"
            )


def check_shape_params(shape: str, given: dict, size) -> None:
    """Check the given parameters of a flat shape without building it.

    Each against its declared range (:data:`synthetic.shapes.BOUNDS`, the gray levels in
    [0, 255]), and the gray levels of adjacent regions, which must differ
    (:data:`synthetic.shapes.bounds.ADJACENT`). What depends on drawn values is checked by
    :func:`build_shape` only: a staircase's steps per pixel of its height, a door's frame
    against its size, and a shape that shows no edge; but a one-region shape whose given
    size covers the whole image wherever its centre and whatever its rotation
    (:data:`_INRADIUS`) fails here.

    Raises
    ------
    ValueError
        The messages of :func:`build_shape`.
    """
    _check_names(shape, given)
    checked = {
        name: param_bound(shape, name, size).check(shape, name, value)
        for name, value in given.items()
    }
    levels = {**LEVELS[shape], **{k: v for k, v in given.items() if k in LEVELS[shape]}}
    distinct(shape, levels, frame=given.get("frame_width", 1) != 0)
    _check_not_covering(shape, checked, size)


def _check_not_covering(shape: str, given: dict, size) -> None:
    """Raise if the given size of a one-region shape covers the whole image wherever its
    centre and whatever its rotation: for every seed (:data:`_INRADIUS`)."""
    inradius, needs = _INRADIUS.get(shape, (None, ()))
    if needs and all(name in given for name in needs):
        # The centre lies in the image, so no pixel centre is farther from it than the
        # diagonal: a shape containing that disk covers every pixel.
        h, w = size
        if inradius(given) >= np.hypot(h - 1, w - 1):
            got = ", ".join(f"{name}={given[name]!r}" for name in needs)
            raise ValueError(
                f"Invalid geometry for shape {shape!r}: it covers the whole {h}x{w} image, "
                f"so the scene would show no edge (wherever its centre). Got: {got}"
            )


#: The radius of the disk each one-region shape contains about its centre, from its given
#: parameters (the names it needs): half the shorter side of a rectangle, half the
#: circumradius of an equilateral triangle, a circle's radius.
_INRADIUS = {
    "rectangle": (lambda p: min(p["width"], p["height"]) / 2, ("width", "height")),
    "triangle": (lambda p: p["radius"] / 2, ("radius",)),
    "circle": (lambda p: p["radius"], ("radius",)),
}
