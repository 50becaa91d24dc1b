"""Urban obstacles in 3-D: planar convex faces and upright cylinders, with critical parts.

World coordinates are metres (:mod:`synthetic.pinhole`): ``X`` right, ``Y`` forward, ``Z``
up, ground at ``Z = 0``. Each builder returns a :class:`Layout`: the items (faces and
cylinders, far to near, each with its surface name, material and whether it belongs to
the obstacle) and the critical parts as 3-D polylines, nearest first. Faces carry their
outward normal: a face whose back is to the camera is not seen, but it still casts
shadows (the risers of a flight going down, the sides of a flight going up).
"""

from __future__ import annotations

import functools
import math
import types
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .pinhole import Camera

__all__ = ["CIRCLE_SAMPLES", "OBSTACLES", "Cylinder", "Face", "Layout", "Obstacle", "circle"]

#: Points per end circle of a cylinder (its outline is within 1e-5 of the radius).
CIRCLE_SAMPLES = 720
#: Half-width of the ground and facade, metres: wider than any view of the suite.
_WIDE = 60.0


@dataclass(frozen=True)
class Face:
    """A planar convex polygon of one surface; ``normal`` points out of the solid."""

    surface: str
    material: str
    vertices: np.ndarray
    normal: np.ndarray
    obstacle: bool = True
    #: A contrasting nosing strip: the band ``(t0, t1)`` of the face's ``t`` coordinate, in
    #: metres (:func:`synthetic.materials.with_strip`); None for none.
    strip: tuple[float, float] | None = None

    @functools.cached_property
    def s_axis(self) -> np.ndarray:
        edge = self.vertices[1] - self.vertices[0]
        return edge / np.linalg.norm(edge)

    @functools.cached_property
    def t_axis(self) -> np.ndarray:
        return np.cross(self.normal, self.s_axis)


@dataclass(frozen=True)
class Cylinder:
    """An upright solid cylinder standing on the ground: its side and its top."""

    surface: str
    material: str
    centre: tuple[float, float]
    radius: float
    height: float
    obstacle: bool = True


@dataclass(frozen=True)
class Layout:
    items: list  # Face and Cylinder, far to near
    parts: dict  # part name -> list of (N, 3) polylines


def _box_face(surface, material, corner, u, v, normal, *, obstacle=True, strip=None) -> Face:
    """The rectangle ``corner, corner + u, corner + u + v, corner + v``."""
    c, u, v = (np.asarray(a, float) for a in (corner, u, v))
    return Face(
        surface,
        material,
        np.stack([c, c + u, c + u + v, c + v]),
        np.asarray(normal, float),
        obstacle,
        strip,
    )


def _ground(
    y0, y1, z, material, surface="ground", x0=-_WIDE, x1=_WIDE, *, obstacle=False, strip=None
):
    """A horizontal rectangle (normal +Z) at height ``z``; its ``t`` runs from ``y0``."""
    return _box_face(
        surface,
        material,
        (x0, y0, z),
        (x1 - x0, 0, 0),
        (0, y1 - y0, 0),
        (0, 0, 1),
        obstacle=obstacle,
        strip=strip,
    )


def _band(start, width):
    """The strip ``[start, start + width]`` of a face's ``t``, None without a strip."""
    return (start, start + width) if width > 0 else None


def _end_band(length, width):
    """The strip at the far end of a face whose ``t`` runs over ``[0, length]``: the last
    ``width`` metres of it (all of it if the face is narrower)."""
    width = min(width, length)
    return _band(length - width, width)


def _wall(y, z0, z1, material, surface="facade", x0=-_WIDE, x1=_WIDE, *, obstacle=False) -> Face:
    """A vertical wall facing the camera (normal -Y) at depth ``y``."""
    return _box_face(
        surface,
        material,
        (x0, y, z0),
        (x1 - x0, 0, 0),
        (0, 0, z1 - z0),
        (0, -1, 0),
        obstacle=obstacle,
    )


def _line(*points) -> np.ndarray:
    return np.asarray(points, float)


def _stairs_up(p) -> Layout:
    d, k, rise, going, width = p["distance"], p["steps"], p["rise"], p["going"], p["width"]
    strip = p["nosing_strip"]  # on each tread's front and each riser's top
    top = d + k * going
    half = width / 2
    items = [_wall(top + 2.0, 0.0, 20.0, "brick"), _ground(0.0, top + 2.0, 0.0, "concrete")]
    items.append(
        _ground(
            top - going,
            top + 2.0,
            k * rise,
            "concrete",
            "landing",
            -half,
            half,
            obstacle=True,
            strip=_band(0.0, strip),
        )
    )
    parts = {}
    for i in reversed(range(k)):  # far (top) to near
        y, z = d + i * going, i * rise
        if i < k - 1:
            items.append(
                _ground(
                    y,
                    y + going,
                    z + rise,
                    "concrete",
                    f"tread_{i + 1}",
                    -half,
                    half,
                    obstacle=True,
                    strip=_band(0.0, strip),
                )
            )
        items.append(
            _box_face(
                f"riser_{i + 1}",
                "concrete",
                (-half, y, z),
                (width, 0, 0),
                (0, 0, rise),
                (0, -1, 0),
                strip=_end_band(rise, strip),
            )
        )
        parts[f"nosing_{i + 1}"] = [_line((-half, y, z + rise), (half, y, z + rise))]
    # The flight is solid: its sides face away from a camera within its width, but they cast
    # the flight's shadow on the ground.
    for i in range(k):
        y, z = d + i * going, i * rise
        for x, normal in ((-half, -1), (half, 1)):
            items.insert(
                2,
                _box_face(
                    "flight_side",
                    "concrete",
                    (x, y, z),
                    (0, top + 2.0 - y, 0),
                    (0, 0, rise),
                    (normal, 0, 0),
                ),
            )
    return Layout(items, dict(sorted(parts.items(), key=lambda kv: int(kv[0].split("_")[1]))))


def _stairs_down(p) -> Layout:
    d, k, rise, going = p["distance"], p["steps"], p["rise"], p["going"]
    # The strip is on each walking surface, before the edge where it drops; the risers
    # face away from the camera, so theirs would never be seen.
    strip = p["nosing_strip"]
    bottom = -k * rise
    far = d + k * going + 6.0
    items = [
        _wall(far, bottom, 20.0, "brick"),
        _ground(d + (k - 1) * going, far, bottom, "concrete", "floor"),
    ]
    parts = {}
    for i in reversed(range(k - 1)):  # the deepest tread first
        y = d + i * going
        items.append(
            _ground(
                y,
                y + going,
                -(i + 1) * rise,
                "concrete",
                f"tread_{i + 1}",
                obstacle=True,
                strip=_end_band(going, strip),
            )
        )
    # Risers face away from the camera: never seen, but they cast the shadows of the steps.
    for i in range(k):
        y = d + i * going
        items.append(
            _box_face(
                f"riser_{i + 1}",
                "concrete",
                (-_WIDE, y, -(i + 1) * rise),
                (2 * _WIDE, 0, 0),
                (0, 0, rise),
                (0, 1, 0),
            )
        )
    items.append(
        _ground(
            0.0,
            d,
            0.0,
            "concrete",
            "landing",
            -_WIDE,
            _WIDE,
            strip=_end_band(d, strip),
        )
    )
    for i in range(k):
        # The edge where the walking surface drops, first the landing's own.
        parts[f"nosing_{i + 1}"] = [
            _line((-_WIDE, d + i * going, -i * rise), (_WIDE, d + i * going, -i * rise))
        ]
    return Layout(items, parts)


def _curb(p) -> Layout:
    d, h = p["distance"], p["curb_height"]
    far = d + 6.0
    items = [
        _wall(far, h, 20.0, "brick"),
        _ground(0.0, d, 0.0, "asphalt", "road"),
        _ground(d, far, h, "concrete", "sidewalk"),
        _box_face("curb", "concrete", (-_WIDE, d, 0.0), (2 * _WIDE, 0, 0), (0, 0, h), (0, -1, 0)),
    ]
    parts = {
        "curb_edge": [_line((-_WIDE, d, h), (_WIDE, d, h))],
        "curb_base": [_line((-_WIDE, d, 0.0), (_WIDE, d, 0.0))],
    }
    return Layout(items, parts)


def circle(centre, radius, z, start=0.0, stop=2 * math.pi, count=CIRCLE_SAMPLES) -> np.ndarray:
    angles = np.linspace(start, stop, count)
    return np.stack(
        [
            centre[0] + radius * np.cos(angles),
            centre[1] + radius * np.sin(angles),
            np.full(count, z),
        ],
        axis=1,
    )


def _post(p, camera: Camera, material: str) -> Layout:
    d, lateral, radius, height = p["distance"], p["lateral"], p["radius"], p["height"]
    centre = (lateral, d)
    items = [_wall(d + 8.0, 0.0, 20.0, "brick"), _ground(0.0, d + 8.0, 0.0, "concrete")]
    items.append(Cylinder("post", material, centre, radius, height))
    # The silhouette generators touch the circle where the camera's lines of sight do.
    to_camera = np.array([camera.x - centre[0], camera.y - centre[1]])
    dist = float(np.hypot(*to_camera))
    facing = math.atan2(to_camera[1], to_camera[0])
    spread = math.acos(min(1.0, radius / dist))
    lines = []
    for angle in (facing - spread, facing + spread):
        x, y = centre[0] + radius * math.cos(angle), centre[1] + radius * math.sin(angle)
        lines.append(_line((x, y, 0.0), (x, y, height)))
    # Each side is named by where it is in the image: the left one has the smaller x, where
    # both cross the camera's height (or the top, if lower), always in front of the camera.
    z = min(height, camera.height)
    xs = camera.project([(*line[0, :2], z) for line in lines], (2, 2))[:, 0]
    left, right = (lines[0], lines[1]) if xs[0] <= xs[1] else (lines[1], lines[0])
    parts = {
        "left_side": [left],
        "right_side": [right],
        "base": [circle(centre, radius, 0.0, facing - spread, facing + spread)],
    }
    if height < camera.height:  # the top is seen from above
        parts["top"] = [circle(centre, radius, height)]
    return Layout(items, parts)


def _door(p) -> Layout:
    d, lateral, width, height, frame = (
        p["distance"],
        p["lateral"],
        p["width"],
        p["height"],
        p["frame_width"],
    )
    x0 = lateral - width / 2
    items = [
        _ground(0.0, d, 0.0, "concrete"),
        _wall(d, 0.0, 20.0, "brick"),
        _box_face(
            "frame",
            "metal",
            (x0 - frame, d, 0.0),
            (width + 2 * frame, 0, 0),
            (0, 0, height + frame),
            (0, -1, 0),
        ),
        _box_face("leaf", "paint", (x0, d, 0.0), (width, 0, 0), (0, 0, height), (0, -1, 0)),
    ]
    parts = {
        "leaf_left": [_line((x0, d, 0.0), (x0, d, height))],
        "leaf_right": [_line((x0 + width, d, 0.0), (x0 + width, d, height))],
        "leaf_top": [_line((x0, d, height), (x0 + width, d, height))],
    }
    return Layout(items, parts)


def _pillar(p) -> Layout:
    d, lateral, side, height = p["distance"], p["lateral"], p["side"], p["height"]
    x0, x1 = lateral - side / 2, lateral + side / 2
    items = [_wall(d + 8.0, 0.0, 20.0, "brick"), _ground(0.0, d + 8.0, 0.0, "concrete")]
    items += [
        _box_face(
            "pillar_left",
            "concrete",
            (x0, d + side, 0.0),
            (0, -side, 0),
            (0, 0, height),
            (-1, 0, 0),
        ),
        _box_face(
            "pillar_right", "concrete", (x1, d, 0.0), (0, side, 0), (0, 0, height), (1, 0, 0)
        ),
        _box_face(
            "pillar_front", "concrete", (x0, d, 0.0), (side, 0, 0), (0, 0, height), (0, -1, 0)
        ),
    ]
    # The camera stands in front of the pillar's front face; its nearer side shows too.
    far_x = x0 if lateral > 0 else x1
    near_x = x1 if lateral > 0 else x0
    parts = {
        "near_edge": [_line((near_x, d, 0.0), (near_x, d, height))],
        "far_edge": [
            _line(
                (far_x, d + (side if lateral != 0 else 0), 0.0),
                (far_x, d + (side if lateral != 0 else 0), height),
            )
        ],
        "base": [_line((x0, d, 0.0), (x1, d, 0.0))],
    }
    return Layout(items, parts)


@dataclass(frozen=True)
class Obstacle:
    description: str
    params: dict  # name -> (default, low, high, description)
    build: Callable


_DISTANCE = (7.0, 1.0, 30.0, "distance from the camera to the obstacle's front, metres")
_STEPS = {
    "steps": (5, 2, 20, "number of steps"),
    "rise": (0.17, 0.08, 0.25, "height of a step, metres"),
    "going": (0.30, 0.2, 0.5, "depth of a tread, metres"),
    # Plain concrete by default: a flight seen from above shows tread after tread of one
    # material, so its nosings have almost no contrast. BS 8300-2:2018 (10.1.4) recommends
    # for every nosing a permanently contrasting strip 50-65 mm wide from the front edge
    # of the tread and 30-55 mm from the top of the riser; one width here serves both
    # (0.055 lies in both ranges).
    "nosing_strip": (
        0.0,
        0.0,
        0.1,
        "width of a contrasting strip along each nosing (reflectance 0.65 against the "
        "concrete's 0.35), on the tread and, going up, the riser, metres; 0 for none",
    ),
}
_LATERAL = (0.0, -5.0, 5.0, "offset to the right of the camera's line of sight, metres")

#: Every obstacle scene by name (read-only).
OBSTACLES = types.MappingProxyType(
    {
        "stairs_up": Obstacle(
            "A flight of concrete steps going up to a landing before a brick facade.",
            {
                # From 3 m the farthest tread of the default flight is 3 px tall at 240 x 320
                # (the nearest 8), so no nosing's pixels reach the next crease.
                "distance": (3.0, 1.0, 30.0, _DISTANCE[3]),
                **_STEPS,
                "width": (2.0, 0.5, 20.0, "width of the flight, metres"),
            },
            lambda p, camera: _stairs_up(p),
        ),
        "stairs_down": Obstacle(
            "Concrete steps going down from the camera's landing (as wide as the view).",
            # An outdoor flight, gentler than an indoor one (0.15 m rises, 0.40 m goings): the
            # treads show where the lines of sight are steeper than the flight. From 1.8 m the
            # first nosing is inside the default view (from 1.63 m on) and the farthest tread
            # is 6 px tall at 240 x 320 (at 2 m, a 0.17 / 0.30 flight's five nosings share
            # 8 rows).
            {
                "distance": (1.8, 1.0, 30.0, _DISTANCE[3]),
                **_STEPS,
                "rise": (0.15, *_STEPS["rise"][1:]),
                "going": (0.40, *_STEPS["going"][1:]),
            },
            lambda p, camera: _stairs_down(p),
        ),
        "curb": Obstacle(
            "An asphalt road up to a concrete curb and sidewalk.",
            {
                "distance": (3.0, 1.0, 30.0, _DISTANCE[3]),
                "curb_height": (0.15, 0.05, 0.3, "metres"),
            },
            lambda p, camera: _curb(p),
        ),
        "pole": Obstacle(
            "A steel sign pole on a concrete sidewalk.",
            {
                "distance": (3.0, 1.0, 30.0, _DISTANCE[3]),
                "lateral": (0.3, -5.0, 5.0, _LATERAL[3]),
                "radius": (0.04, 0.01, 0.5, "metres"),
                "height": (3.0, 0.3, 10.0, "metres"),
            },
            lambda p, camera: _post(p, camera, "metal"),
        ),
        "bollard": Obstacle(
            "A concrete bollard below eye level on a concrete sidewalk.",
            {
                "distance": (3.0, 1.0, 30.0, _DISTANCE[3]),
                "lateral": (0.3, -5.0, 5.0, _LATERAL[3]),
                "radius": (0.12, 0.01, 0.5, "metres"),
                "height": (0.9, 0.3, 1.2, "metres"),
            },
            lambda p, camera: _post(p, camera, "concrete"),
        ),
        "wall_door": Obstacle(
            "A painted door in a steel frame in a brick wall.",
            {
                # From 7 m the head of a 2.1 m door is inside the default view.
                "distance": _DISTANCE,
                "lateral": _LATERAL,
                "width": (0.9, 0.5, 3.0, "width of the leaf, metres"),
                "height": (2.1, 1.5, 4.0, "height of the leaf, metres"),
                "frame_width": (0.06, 0.0, 0.3, "metres"),
            },
            lambda p, camera: _door(p),
        ),
        "pillar": Obstacle(
            "A square concrete pillar in front of a brick facade.",
            {
                "distance": (3.0, 1.0, 30.0, _DISTANCE[3]),
                "lateral": (0.6, -5.0, 5.0, _LATERAL[3]),
                "side": (0.4, 0.1, 2.0, "metres"),
                "height": (4.0, 0.5, 10.0, "metres"),
            },
            lambda p, camera: _pillar(p),
        ),
    }
)
