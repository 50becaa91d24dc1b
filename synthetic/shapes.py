"""The scene generators: parameters, their defaults and the regions they paint.

Every generator draws the same uniform numbers from the scene's generator in the
same order whether or not a parameter is given, so giving one parameter (say
``rotation``) leaves every other drawn value unchanged: an orientation sweep is
``make_scene("rectangle", rotation=angle)`` over angles with a fixed seed.

Drawn shapes fit inside the image with a margin of one pixel: every vertex (or the
whole circle) lies in ``[1, W - 2] x [1, H - 2]``. Given sizes are used as given; when
they leave no room, a drawn centre falls back to the image centre. A given centre must
lie in the image, and a scene whose shape shows no edge (it covers no pixel centre, or
the whole image) is refused, so that no scene has an empty contour.
"""

from __future__ import annotations

import math
import types
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from bench_common.checks import is_finite_real
from bench_common.naming import unknown_name_error

from .raster import Circle, Polygon, label_map

__all__ = ["BOUNDS", "SHAPES", "Bound", "ShapeSpec", "build_shape", "check_shape_params"]

#: Default gray levels. A bright object on a dark ground, contrast 150.
BACKGROUND = 50
FOREGROUND = 200
#: The darker middle tone of two-tone scenes (staircase risers, door frames).
MIDTONE = 120
#: Largest size (side, radius, frame) in pixels. A shape this large covers any image (at
#: most 8192 a side) wholly or across it, so more changes no pixel, and the squares of
#: its coordinates stay far from float overflow.
MAX_LENGTH = 10**6
#: Most steps a staircase may have (the drawn ones have 3 to 8).
MAX_STEPS = 256
#: Drawn shapes keep this many pixels between their extent and the image border.
MARGIN = 1.0


@dataclass(frozen=True)
class Draw:
    """A drawn parameter: ``(low + span * u) * scale`` for ``u`` uniform in ``[0, 1)``.

    ``scale`` names what the fraction is of: ``"room"`` (:func:`_room`, the largest
    diameter that fits), ``"half_room"``, ``"width-3"``/``"height-3"`` (an image side
    less the margins), ``"door_height"`` and ``"door_width"`` (the drawn door's own
    height and width), or ``"degrees"`` (no scale).
    """

    low: float
    span: float
    scale: str

    def value(self, u: float, scale: float = 1.0) -> float:
        return (self.low + self.span * u) * scale


#: The drawn parameters of each generator. The builders draw from these, and
#: :func:`synthetic.describe_scenes` reports them.
DRAWN = types.MappingProxyType(
    {
        "rectangle": {
            "width": Draw(0.3, 0.4, "room"),
            "height": Draw(0.3, 0.4, "room"),
            "rotation": Draw(0.0, 90.0, "degrees"),
        },
        "triangle": {
            "radius": Draw(0.6, 0.4, "half_room"),
            "rotation": Draw(0.0, 120.0, "degrees"),
        },
        "circle": {"radius": Draw(0.3, 0.6, "half_room")},
        "staircase": {
            "width": Draw(0.5, 0.4, "width-3"),
            "height": Draw(0.5, 0.4, "height-3"),
        },
        "door": {
            "height": Draw(0.6, 0.3, "height-3"),
            "width": Draw(0.3, 0.2, "door_height"),
            "frame_width": Draw(0.08, 0.07, "door_width"),
        },
    }
)
#: Drawn staircases have FEWEST_STEPS + int(STEP_CHOICES * u) steps (3 to 8), at most
#: one per 4 rows of height.
FEWEST_STEPS = 3
STEP_CHOICES = 6
ROWS_PER_STEP = 4
#: The gray level of every region and of the ground, per generator (given values may
#: replace them; nothing draws them).
LEVELS = types.MappingProxyType(
    {
        "rectangle": {"foreground": FOREGROUND, "background": BACKGROUND},
        "triangle": {"foreground": FOREGROUND, "background": BACKGROUND},
        "circle": {"foreground": FOREGROUND, "background": BACKGROUND},
        "staircase": {"tread": FOREGROUND, "riser": MIDTONE, "background": BACKGROUND},
        "door": {"door": FOREGROUND, "frame": MIDTONE, "background": BACKGROUND},
    }
)
#: Fixed defaults of parameters that nothing draws.
FIXED = types.MappingProxyType(
    {"staircase": {"riser_fraction": 0.5, "tilt": 0.0}, "door": {"rotation": 0.0}}
)


@dataclass(frozen=True)
class Bound:
    """The declared range of a scene parameter: a finite number (an integer with
    ``integer``) within ``low`` and ``high`` (each open or closed, None for none)."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    why: str = ""

    def check(self, shape: str, name: str, value):
        """``value`` as a float (an int for an integer), else the ValueError
        ``Invalid <name> for shape <shape>. Should be <rule>. Got: <value>``."""
        ok = is_finite_real(value)
        if ok and self.integer:
            ok = float(value).is_integer()
        if ok and self.low is not None:
            ok = value > self.low if self.low_open else value >= self.low
        if ok and self.high is not None:
            ok = value < self.high if self.high_open else value <= self.high
        if not ok:
            kind = "an integer" if self.integer else "a finite number"
            bounds = []
            if self.low is not None:
                bounds.append(f"{'>' if self.low_open else '>='} {self.low}")
            if self.high is not None:
                bounds.append(f"{'<' if self.high_open else '<='} {self.high}")
            rule = f"{kind} {' and '.join(bounds)}".strip() + (f" ({self.why})" if self.why else "")
            raise ValueError(
                f"Invalid {name} for shape {shape!r}. Should be {rule}. Got: {value!r}"
            )
        return int(value) if self.integer else float(value)


_LENGTH = Bound(low=0, low_open=True, high=MAX_LENGTH)
_ANGLE = Bound()
_LEVEL = Bound(low=0, high=255)
# The upper bound is the image's last column (cx) or row (cy): see _bound.
_IN_IMAGE = Bound(low=0, why="the shape's centre lies in the image")
_PLACED = {"cx": _IN_IMAGE, "cy": _IN_IMAGE}
#: The declared range of every parameter of each generator (read-only). A staircase's
#: steps are also at most one per pixel of its height, a door's frame narrower than half
#: its width and lower than its height: relations to drawn values, checked when the
#: scene is made.
BOUNDS = types.MappingProxyType(
    {
        "rectangle": {"width": _LENGTH, "height": _LENGTH, "rotation": _ANGLE, **_PLACED},
        "triangle": {"radius": _LENGTH, "rotation": _ANGLE, **_PLACED},
        "circle": {"radius": _LENGTH, **_PLACED},
        "staircase": {
            "width": _LENGTH,
            "height": _LENGTH,
            "steps": Bound(
                low=1,
                high=MAX_STEPS,
                integer=True,
                why=f"at most {MAX_STEPS}, and one per pixel of height",
            ),
            "riser_fraction": Bound(low=0, high=1, low_open=True, high_open=True),
            "tilt": Bound(low=0, high=1, high_open=True),
            **_PLACED,
        },
        "door": {
            "width": _LENGTH,
            "height": _LENGTH,
            "frame_width": Bound(low=0, high=MAX_LENGTH),
            "rotation": _ANGLE,
            **_PLACED,
        },
    }
)
#: The pairs of gray levels of adjacent regions, which must differ (a door's frame pairs
#: only when it has a frame).
ADJACENT = types.MappingProxyType(
    {
        "rectangle": (("foreground", "background"),),
        "triangle": (("foreground", "background"),),
        "circle": (("foreground", "background"),),
        "staircase": (("tread", "riser"), ("tread", "background"), ("riser", "background")),
        "door": (("door", "background"), ("door", "frame"), ("frame", "background")),
    }
)


def _bound(shape: str, name: str, size) -> Bound:
    """The range of ``name`` for ``shape`` in an image of ``size``."""
    if name in LEVELS[shape]:
        return _LEVEL
    bound = BOUNDS[shape][name]
    if bound is _IN_IMAGE:
        h, w = size
        return replace(bound, high=(w if name == "cx" else h) - 1)
    return bound


@dataclass(frozen=True)
class ShapeSpec:
    """One scene generator: its name, description, parameters and builder."""

    name: str
    description: str
    params: dict  # parameter name -> one-line description
    build: Callable


@dataclass
class Built:
    """What a generator returns: the regions in paint order and their gray levels."""

    regions: list
    intensities: list
    background: float
    geometry: dict


class _Params:
    """Reads, validates and records the parameters of one scene."""

    def __init__(self, shape: str, given: dict):
        self.shape = shape
        self.given = given
        self.used: dict = {}
        self.levels: set = set()  # the gray-level parameters

    def number(self, name, default, bound: Bound = _ANGLE):
        """The given value of ``name`` (else ``default``), checked against ``bound``."""
        value = bound.check(self.shape, name, self.given.get(name, default))
        self.used[name] = value
        return value

    def declared(self, name, default, size=None):
        """A parameter in its declared range (:data:`BOUNDS`), or ``default``."""
        return self.number(name, default, _bound(self.shape, name, size))

    def intensity(self, name):
        self.levels.add(name)
        return self.number(name, LEVELS[self.shape][name], _LEVEL)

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


def _distinct(shape: str, levels: dict, *, frame: bool = True) -> None:
    """The gray levels of adjacent regions (:data:`ADJACENT`) differ: else contour pixels
    would lie on no visible step. ``frame``: the door has a frame."""
    for a, b in ADJACENT[shape]:
        if not frame and "frame" in (a, b):
            continue
        if levels[a] == levels[b]:
            raise ValueError(
                f"Invalid intensities for shape {shape!r}: {a} and {b} must differ "
                f"(adjacent regions). Got: {a}={levels[a]!r}, {b}={levels[b]!r}"
            )


def _cos_sin(degrees: float) -> tuple[float, float]:
    # Exact values at multiples of 90 degrees keep axis-aligned edges on exact coordinates.
    quarter = degrees / 90.0
    if quarter.is_integer():
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][int(quarter) % 4]
    rad = math.radians(degrees)
    return math.cos(rad), math.sin(rad)


def _rotate(points, center, degrees):
    """Rotate ``(x, y)`` points counter-clockwise on screen (y down) about ``center``."""
    c, s = _cos_sin(degrees)
    cx, cy = center
    return [(cx + (x - cx) * c + (y - cy) * s, cy - (x - cx) * s + (y - cy) * c) for x, y in points]


def _box(cx, cy, width, height):
    """Axis-aligned rectangle corners, clockwise on screen from the top-left."""
    return _corners(cx - width / 2, cy - height / 2, cx + width / 2, cy + height / 2)


def _corners(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def _place(u: float, extent: float, dim: int) -> float:
    """A centre coordinate such that ``centre +- extent`` lies in ``[1, dim - 2]``."""
    low, high = MARGIN + extent, dim - 1 - MARGIN - extent
    return low + u * (high - low) if high >= low else (dim - 1) / 2.0


def _room(size) -> float:
    """Largest diameter a drawn shape may have: the span of ``[1, min(H, W) - 2]``."""
    return min(size) - 1 - 2 * MARGIN


def _rectangle(rng, size, p: _Params) -> Built:
    h, w = size
    u = rng.random(5)
    width = p.drawn("width", u[0], _room(size))
    height = p.drawn("height", u[1], _room(size))
    rotation = p.drawn("rotation", u[2])
    # Placing by the circumradius makes the centre independent of the rotation.
    radius = math.hypot(width, height) / 2
    cx, cy = p.centre((_place(u[3], radius, w), _place(u[4], radius, h)), size)
    fg, bg = p.intensity("foreground"), p.intensity("background")
    _distinct(p.shape, {"foreground": fg, "background": bg})
    vertices = _rotate(_box(cx, cy, width, height), (cx, cy), rotation)
    return Built([Polygon(tuple(vertices))], [fg], bg, {"kind": "polygon", "vertices": vertices})


def _triangle(rng, size, p: _Params) -> Built:
    h, w = size
    u = rng.random(4)
    radius = p.drawn("radius", u[0], _room(size) / 2)
    rotation = p.drawn("rotation", u[1])
    cx, cy = p.centre((_place(u[2], radius, w), _place(u[3], radius, h)), size)
    fg, bg = p.intensity("foreground"), p.intensity("background")
    _distinct(p.shape, {"foreground": fg, "background": bg})
    apex = [(cx, cy - radius)]
    vertices = [_rotate(apex, (cx, cy), rotation + k * 120.0)[0] for k in range(3)]
    return Built([Polygon(tuple(vertices))], [fg], bg, {"kind": "polygon", "vertices": vertices})


def _circle(rng, size, p: _Params) -> Built:
    h, w = size
    u = rng.random(3)
    radius = p.drawn("radius", u[0], _room(size) / 2)
    cx, cy = p.centre((_place(u[1], radius, w), _place(u[2], radius, h)), size)
    fg, bg = p.intensity("foreground"), p.intensity("background")
    _distinct(p.shape, {"foreground": fg, "background": bg})
    geometry = {"kind": "circle", "center": (cx, cy), "radius": radius}
    return Built([Circle((cx, cy), radius)], [fg], bg, geometry)


def _staircase(rng, size, p: _Params) -> Built:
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
    cx, cy = p.centre((_place(u[3], width / 2, w), _place(u[4], height / 2, h)), size)
    tread, riser, bg = p.intensity("tread"), p.intensity("riser"), p.intensity("background")
    _distinct(p.shape, {"tread": tread, "riser": riser, "background": bg})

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


def _door(rng, size, p: _Params) -> Built:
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
        ex, ey = _extents(width, height, rotation)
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
    ex, ey = _extents(width, height, rotation)
    cx, cy = p.centre((_place(u[3], ex, w), _place(u[4], ey, h)), size)
    door, frame, bg = p.intensity("door"), p.intensity("frame"), p.intensity("background")
    _distinct(p.shape, {"door": door, "frame": frame, "background": bg}, frame=frame_width > 0)
    outer = _box(cx, cy, width, height)
    (x0, y0), (x1, y1) = outer[0], outer[2]
    # The leaf stands on the floor (the frame's own bottom edge): jambs and a head, no sill.
    leaf = _corners(x0 + frame_width, y0 + frame_width, x1 - frame_width, y1)
    polygons, intensities = [leaf], [door]
    if frame_width > 0:
        polygons, intensities = [outer, leaf], [frame, door]
    polygons = [_rotate(q, (cx, cy), rotation) for q in polygons]
    geometry = {"kind": "polygons", "polygons": polygons, "intensities": intensities}
    return Built([Polygon(tuple(q)) for q in polygons], intensities, bg, geometry)


def _extents(width, height, rotation):
    """Half extents along x and y of a ``width x height`` box rotated by ``rotation``."""
    c, s = (abs(t) for t in _cos_sin(rotation))
    return (width * c + height * s) / 2, (width * s + height * c) / 2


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
                _rectangle,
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
                _triangle,
            ),
            ShapeSpec(
                "circle",
                "A filled disk.",
                {"radius": "radius (px)", **_CENTRE, **_CONTRAST},
                _circle,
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
                _staircase,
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
                _door,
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
    params = _Params(shape, given)
    built = SHAPES[shape].build(rng, size, params)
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

    Each against its declared range (:data:`BOUNDS`, the gray levels in [0, 255]), and
    the gray levels of adjacent regions, which must differ (:data:`ADJACENT`). What
    depends on drawn values is checked by :func:`build_shape` only: a staircase's steps
    per pixel of its height, a door's frame against its size, and a shape that shows no
    edge.

    Raises
    ------
    ValueError
        The messages of :func:`build_shape`.
    """
    _check_names(shape, given)
    for name, value in given.items():
        _bound(shape, name, size).check(shape, name, value)
    levels = {**LEVELS[shape], **{k: v for k, v in given.items() if k in LEVELS[shape]}}
    _distinct(shape, levels, frame=given.get("frame_width", 1) != 0)
