"""One builder per flat shape: it draws the shape's values, reads the given ones and returns
its regions in paint order.

Every builder draws the same uniform numbers from the scene's generator in the same order
whether or not a parameter is given (see :mod:`synthetic.shapes`). :class:`Params` reads
each parameter, checks it against its declared range (:mod:`synthetic.shapes.bounds`) and
records the value used.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ..raster import Circle, Polygon
from .bounds import BOUNDS, LEVEL, Bound, distinct, param_bound
from .geometry import box, corners, extents, place, room, rotate
from .specs import (
    DRAWN,
    FEWEST_STEPS,
    FIXED,
    LEVELS,
    MARGIN,
    MAX_STEPS,
    ROWS_PER_STEP,
    STEP_CHOICES,
)

__all__ = [
    "Built",
    "Params",
    "build_circle",
    "build_door",
    "build_rectangle",
    "build_staircase",
    "build_triangle",
]


@dataclass
class Built:
    """What a generator returns: the regions in paint order and their gray levels."""

    regions: list
    intensities: list
    background: float
    geometry: dict


class Params:
    """Reads, validates and records the parameters of one scene."""

    def __init__(self, shape: str, given: dict):
        self.shape = shape
        self.given = given
        self.used: dict = {}
        self.levels: set = set()  # the gray-level parameters

    def number(self, name, default, bound: Bound):
        """The given value of ``name`` (else ``default``), checked against ``bound``."""
        value = bound.check(self.shape, name, self.given.get(name, default))
        self.used[name] = value
        return value

    def declared(self, name, default, size=None):
        """A parameter in its declared range (:data:`BOUNDS`), or ``default``."""
        return self.number(name, default, param_bound(self.shape, name, size))

    def intensity(self, name):
        self.levels.add(name)
        return self.number(name, LEVELS[self.shape][name], LEVEL)

    def drawn(self, name, u, scale=1.0):
        """A drawn size or angle (:data:`DRAWN`), or the given value."""
        return self.declared(name, DRAWN[self.shape][name].value(u, scale))

    def centre(self, default, size) -> tuple[float, float]:
        """``(cx, cy)``, in the image: a shape centred outside it shows half of itself at
        most (the shapes are centrally symmetric; the triangle nearly so)."""
        return self.declared("cx", default[0], size), self.declared("cy", default[1], size)

    def geometry(self) -> str:
        """The parameters that place and size the shape, as ``name=value, ...``."""
        return ", ".join(f"{k}={v!r}" for k, v in self.used.items() if k not in self.levels)

    def given_any(self, *names) -> bool:
        return any(name in self.given for name in names)


def build_rectangle(rng, size, p: Params) -> Built:
    h, w = size
    u = rng.random(5)
    width = p.drawn("width", u[0], room(size))
    height = p.drawn("height", u[1], room(size))
    rotation = p.drawn("rotation", u[2])
    # Placing by the circumradius makes the centre independent of the rotation.
    radius = math.hypot(width, height) / 2
    cx, cy = p.centre((place(u[3], radius, w), place(u[4], radius, h)), size)
    fg, bg = p.intensity("foreground"), p.intensity("background")
    distinct(p.shape, {"foreground": fg, "background": bg})
    vertices = rotate(box(cx, cy, width, height), (cx, cy), rotation)
    return Built([Polygon(tuple(vertices))], [fg], bg, {"kind": "polygon", "vertices": vertices})


def build_triangle(rng, size, p: Params) -> Built:
    h, w = size
    u = rng.random(4)
    radius = p.drawn("radius", u[0], room(size) / 2)
    rotation = p.drawn("rotation", u[1])
    cx, cy = p.centre((place(u[2], radius, w), place(u[3], radius, h)), size)
    fg, bg = p.intensity("foreground"), p.intensity("background")
    distinct(p.shape, {"foreground": fg, "background": bg})
    apex = [(cx, cy - radius)]
    vertices = [rotate(apex, (cx, cy), rotation + k * 120.0)[0] for k in range(3)]
    return Built([Polygon(tuple(vertices))], [fg], bg, {"kind": "polygon", "vertices": vertices})


def build_circle(rng, size, p: Params) -> Built:
    h, w = size
    u = rng.random(3)
    radius = p.drawn("radius", u[0], room(size) / 2)
    cx, cy = p.centre((place(u[1], radius, w), place(u[2], radius, h)), size)
    fg, bg = p.intensity("foreground"), p.intensity("background")
    distinct(p.shape, {"foreground": fg, "background": bg})
    geometry = {"kind": "circle", "center": (cx, cy), "radius": radius}
    return Built([Circle((cx, cy), radius)], [fg], bg, geometry)


def build_staircase(rng, size, p: Params) -> Built:
    h, w = size
    u = rng.random(5)
    width = p.drawn("width", u[0], w - 1 - 2 * MARGIN)
    height = p.drawn("height", u[1], h - 1 - 2 * MARGIN)
    # At most one step per 4 rows, so every tread and riser keeps pixels of its own.
    drawn_steps = FEWEST_STEPS + int(STEP_CHOICES * u[2])
    drawn_steps = min(drawn_steps, max(1, int(height // ROWS_PER_STEP)))
    # Each step adds two regions, each a pass over the image: the cap keeps a typo (10**9)
    # from running for hours. Steps thinner than a pixel would lose their rows.
    most = min(MAX_STEPS, max(1, math.floor(height)))
    steps = p.number("steps", drawn_steps, replace(BOUNDS[p.shape]["steps"], high=most))
    fixed = FIXED[p.shape]
    riser_fraction = p.declared("riser_fraction", fixed["riser_fraction"])
    tilt = p.declared("tilt", fixed["tilt"])
    cx, cy = p.centre((place(u[3], width / 2, w), place(u[4], height / 2, h)), size)
    tread, riser, bg = p.intensity("tread"), p.intensity("riser"), p.intensity("background")
    distinct(p.shape, {"tread": tread, "riser": riser, "background": bg})

    bottom, step = cy + height / 2, height / steps

    def half_width(y):  # perspective: the flight narrows linearly towards its top
        return width / 2 * (1 - tilt * (bottom - y) / height)

    def band(y_top, y_bottom):
        return [
            (cx - half_width(y_top), y_top),
            (cx + half_width(y_top), y_top),
            (cx + half_width(y_bottom), y_bottom),
            (cx - half_width(y_bottom), y_bottom),
        ]

    # Each shared boundary is one float, so neighbouring bands meet with no gap.
    levels = [bottom - k * step for k in range(steps + 1)]
    polygons, intensities = [], []
    for base, top in zip(levels[:-1], levels[1:], strict=True):  # from the floor up
        edge = base - riser_fraction * step
        polygons += [band(edge, base), band(top, edge)]
        intensities += [riser, tread]
    geometry = {"kind": "polygons", "polygons": polygons, "intensities": intensities}
    return Built([Polygon(tuple(q)) for q in polygons], intensities, bg, geometry)


def build_door(rng, size, p: Params) -> Built:
    h, w = size
    u = rng.random(5)
    drawn = DRAWN[p.shape]
    rotation = p.declared("rotation", FIXED[p.shape]["rotation"])
    height = drawn["height"].value(u[0], h - 1 - 2 * MARGIN)
    # Two columns at least, so that a drawn door is never lost between pixel centres.
    width = min(max(drawn["width"].value(u[1], height), 2.0), 0.9 * (w - 3))
    # At least a pixel, so the jambs show, and at most a quarter of the width.
    frame_width = min(max(1.0, drawn["frame_width"].value(u[2], width)), width / 4)
    if not p.given_any("width", "height", "frame_width"):
        # Shrink a drawn door so that it still fits when rotated.
        ex, ey = extents(width, height, rotation)
        scale = min(1.0, (w - 3) / (2 * ex), (h - 3) / (2 * ey))
        height, width, frame_width = height * scale, width * scale, frame_width * scale
    height = p.declared("height", height)
    width = p.declared("width", width)
    frame_width = p.declared("frame_width", frame_width)
    if not (frame_width < width / 2 and frame_width < height):
        raise ValueError(
            f"Invalid frame_width for shape 'door'. Should be < width / 2 and < height. "
            f"Got: {frame_width!r} (width={width!r}, height={height!r})"
        )
    ex, ey = extents(width, height, rotation)
    cx, cy = p.centre((place(u[3], ex, w), place(u[4], ey, h)), size)
    door, frame, bg = p.intensity("door"), p.intensity("frame"), p.intensity("background")
    distinct(p.shape, {"door": door, "frame": frame, "background": bg}, frame=frame_width > 0)
    outer = box(cx, cy, width, height)
    (x0, y0), (x1, y1) = outer[0], outer[2]
    # The leaf stands on the floor (the frame's own bottom edge): jambs and a head, no sill.
    leaf = corners(x0 + frame_width, y0 + frame_width, x1 - frame_width, y1)
    polygons, intensities = [leaf], [door]
    if frame_width > 0:
        polygons, intensities = [outer, leaf], [frame, door]
    polygons = [rotate(q, (cx, cy), rotation) for q in polygons]
    geometry = {"kind": "polygons", "polygons": polygons, "intensities": intensities}
    return Built([Polygon(tuple(q)) for q in polygons], intensities, bg, geometry)
