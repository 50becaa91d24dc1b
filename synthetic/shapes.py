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
from dataclasses import dataclass

import numpy as np

from bench_common.checks import is_finite_real
from bench_common.naming import unknown_name_error

from .raster import Circle, Polygon, label_map

__all__ = ["SHAPES", "ShapeSpec", "build_shape"]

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

    def number(
        self,
        name,
        default,
        *,
        low=None,
        high=None,
        low_open=False,
        high_open=False,
        integer=False,
        why="",
    ):
        value = self.given.get(name, default)
        ok = is_finite_real(value)
        if ok and integer:
            ok = float(value).is_integer()
        if ok and low is not None:
            ok = value > low if low_open else value >= low
        if ok and high is not None:
            ok = value < high if high_open else value <= high
        if not ok:
            kind = "an integer" if integer else "a finite number"
            bounds = []
            if low is not None:
                bounds.append(f"{'>' if low_open else '>='} {low}")
            if high is not None:
                bounds.append(f"{'<' if high_open else '<='} {high}")
            rule = f"{kind} {' and '.join(bounds)}".strip() + (f" ({why})" if why else "")
            raise ValueError(
                f"Invalid {name} for shape {self.shape!r}. Should be {rule}. Got: {value!r}"
            )
        value = int(value) if integer else float(value)
        self.used[name] = value
        return value

    def length(self, name, default, *, zero=False):
        """A size in pixels: > 0 (>= 0 with ``zero``) and at most :data:`MAX_LENGTH`."""
        return self.number(name, default, low=0, low_open=not zero, high=MAX_LENGTH)

    def intensity(self, name):
        self.levels.add(name)
        return self.number(name, LEVELS[self.shape][name], low=0, high=255)

    def drawn(self, name, u, scale=1.0):
        """A drawn size or angle (:data:`DRAWN`), or the given value."""
        return self.number(name, DRAWN[self.shape][name].value(u, scale))

    def drawn_length(self, name, u, scale):
        return self.length(name, DRAWN[self.shape][name].value(u, scale))

    def centre(self, default, size) -> tuple[float, float]:
        """``(cx, cy)``, in the image: a shape centred outside it shows half of itself at
        most (the shapes are centrally symmetric; the triangle nearly so)."""
        h, w = size
        why = "the shape's centre lies in the image"
        cx = self.number("cx", default[0], low=0, high=w - 1, why=why)
        cy = self.number("cy", default[1], low=0, high=h - 1, why=why)
        return cx, cy

    def geometry(self) -> str:
        """The parameters that place and size the shape, as ``name=value, ...``."""
        return ", ".join(f"{k}={v!r}" for k, v in self.used.items() if k not in self.levels)

    def given_any(self, *names) -> bool:
        return any(name in self.given for name in names)


def _distinct(shape: str, **levels) -> None:
    # Adjacent regions of equal gray level would put contour pixels on no visible step.
    (a, va), (b, vb) = levels.items()
    if va == vb:
        raise ValueError(
            f"Invalid intensities for shape {shape!r}: {a} and {b} must differ "
            f"(adjacent regions). Got: {a}={va!r}, {b}={vb!r}"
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
    width = p.drawn_length("width", u[0], _room(size))
    height = p.drawn_length("height", u[1], _room(size))
    rotation = p.drawn("rotation", u[2])
    # Placing by the circumradius makes the centre independent of the rotation.
    radius = math.hypot(width, height) / 2
    cx, cy = p.centre((_place(u[3], radius, w), _place(u[4], radius, h)), size)
    fg, bg = p.intensity("foreground"), p.intensity("background")
    _distinct(p.shape, foreground=fg, background=bg)
    vertices = _rotate(_box(cx, cy, width, height), (cx, cy), rotation)
    return Built([Polygon(tuple(vertices))], [fg], bg, {"kind": "polygon", "vertices": vertices})


def _triangle(rng, size, p: _Params) -> Built:
    h, w = size
    u = rng.random(4)
    radius = p.drawn_length("radius", u[0], _room(size) / 2)
    rotation = p.drawn("rotation", u[1])
    cx, cy = p.centre((_place(u[2], radius, w), _place(u[3], radius, h)), size)
    fg, bg = p.intensity("foreground"), p.intensity("background")
    _distinct(p.shape, foreground=fg, background=bg)
    apex = [(cx, cy - radius)]
    vertices = [_rotate(apex, (cx, cy), rotation + k * 120.0)[0] for k in range(3)]
    return Built([Polygon(tuple(vertices))], [fg], bg, {"kind": "polygon", "vertices": vertices})


def _circle(rng, size, p: _Params) -> Built:
    h, w = size
    u = rng.random(3)
    radius = p.drawn_length("radius", u[0], _room(size) / 2)
    cx, cy = p.centre((_place(u[1], radius, w), _place(u[2], radius, h)), size)
    fg, bg = p.intensity("foreground"), p.intensity("background")
    _distinct(p.shape, foreground=fg, background=bg)
    geometry = {"kind": "circle", "center": (cx, cy), "radius": radius}
    return Built([Circle((cx, cy), radius)], [fg], bg, geometry)


def _staircase(rng, size, p: _Params) -> Built:
    h, w = size
    u = rng.random(5)
    width = p.drawn_length("width", u[0], w - 1 - 2 * MARGIN)
    height = p.drawn_length("height", u[1], h - 1 - 2 * MARGIN)
    # At most one step per 4 rows, so every tread and riser keeps pixels of its own.
    drawn_steps = FEWEST_STEPS + int(STEP_CHOICES * u[2])
    drawn_steps = min(drawn_steps, max(1, int(height // ROWS_PER_STEP)))
    # Each step adds two regions, each a pass over the image: the cap keeps a typo (10**9)
    # from running for hours. Steps thinner than a pixel would lose their rows.
    most = min(MAX_STEPS, max(1, math.floor(height)))
    why = f"at most {MAX_STEPS}, and one per pixel of height"
    steps = p.number("steps", drawn_steps, low=1, high=most, integer=True, why=why)
    fixed = FIXED[p.shape]
    riser_fraction = p.number(
        "riser_fraction", fixed["riser_fraction"], low=0, high=1, low_open=True, high_open=True
    )
    tilt = p.number("tilt", fixed["tilt"], low=0, high=1, high_open=True)
    cx, cy = p.centre((_place(u[3], width / 2, w), _place(u[4], height / 2, h)), size)
    tread, riser, bg = p.intensity("tread"), p.intensity("riser"), p.intensity("background")
    _distinct(p.shape, tread=tread, riser=riser)
    _distinct(p.shape, tread=tread, background=bg)
    _distinct(p.shape, riser=riser, background=bg)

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
    rotation = p.number("rotation", FIXED[p.shape]["rotation"])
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
    height = p.length("height", height)
    width = p.length("width", width)
    frame_width = p.length("frame_width", frame_width, zero=True)
    if not (frame_width < width / 2 and frame_width < height):
        raise ValueError(
            f"Invalid frame_width for shape 'door'. Should be < width / 2 and < height. "
            f"Got: {frame_width!r} (width={width!r}, height={height!r})"
        )
    ex, ey = _extents(width, height, rotation)
    cx, cy = p.centre((_place(u[3], ex, w), _place(u[4], ey, h)), size)
    door, frame, bg = p.intensity("door"), p.intensity("frame"), p.intensity("background")
    _distinct(p.shape, door=door, background=bg)
    outer = _box(cx, cy, width, height)
    (x0, y0), (x1, y1) = outer[0], outer[2]
    # The leaf stands on the floor (the frame's own bottom edge): jambs and a head, no sill.
    leaf = _corners(x0 + frame_width, y0 + frame_width, x1 - frame_width, y1)
    polygons, intensities = [leaf], [door]
    if frame_width > 0:
        _distinct(p.shape, door=door, frame=frame)
        _distinct(p.shape, frame=frame, background=bg)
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
    if shape not in SHAPES:
        raise unknown_name_error("shape", shape, SHAPES)
    spec = SHAPES[shape]
    for name in given:
        if name not in spec.params:
            raise unknown_name_error(
                "parameter", name, spec.params, context=f" for shape {shape!r}"
            )
    params = _Params(shape, given)
    built = spec.build(rng, size, params)
    labels = label_map(built.regions, size)
    if labels.min() == labels.max():  # one label everywhere: no step anywhere
        what = (
            "it covers no pixel centre of the {}x{} image, so the scene would have no contour"
            if labels.max() == 0
            else "it covers the whole {}x{} image, so the scene would show no edge"
        ).format(*size)
        raise ValueError(f"Invalid geometry for shape {shape!r}: {what}. Got: {params.geometry()}")
    return built, params.used, labels
