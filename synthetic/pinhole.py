"""A pinhole camera worn at chest height: exact projection of 3-D points, segments and faces.

World coordinates are metres: ``X`` to the right, ``Y`` forward along the ground, ``Z``
up, with the ground at ``Z = 0``. The camera stands at ``(x, y, height)`` and looks
forward, pitched down by ``pitch`` degrees and rolled by ``roll`` degrees (the sway of a
walk). Image coordinates follow :mod:`synthetic.raster`: ``(x, y)`` = (column, row), pixel
centres at integers, the principal point at the centre of the image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bench_common.checks import is_finite_real

__all__ = ["NEAR", "Camera"]

#: Points closer than this to the camera plane (metres) are clipped away.
NEAR = 0.01


def _check_real(name, value, low, high):
    if not (is_finite_real(value) and low <= value <= high):
        raise ValueError(
            f"Invalid camera {name}. Should be a number in [{low}, {high}]. Got: {value!r}"
        )
    return float(value)


@dataclass(frozen=True)
class Camera:
    """A pinhole camera on a walking person.

    Parameters
    ----------
    height : float
        Height of the optical centre above the ground, metres (1.3: the chest of an adult).
    pitch : float
        Downward tilt of the optical axis, degrees (15: the ground from about 1.6 m ahead
        is in view at the default field of view).
    hfov : float
        Horizontal field of view, degrees (60: a typical body or phone camera).
    x, y : float
        Position on the ground, metres.
    roll : float
        Rotation about the optical axis, degrees, positive clockwise in the image.
    """

    height: float = 1.3
    pitch: float = 15.0
    hfov: float = 60.0
    x: float = 0.0
    y: float = 0.0
    roll: float = 0.0

    def __post_init__(self):
        _check_real("height", self.height, 0.1, 10.0)
        _check_real("pitch", self.pitch, -60.0, 80.0)
        _check_real("hfov", self.hfov, 10.0, 150.0)
        _check_real("x", self.x, -1e3, 1e3)
        _check_real("y", self.y, -1e3, 1e3)
        _check_real("roll", self.roll, -45.0, 45.0)

    @property
    def centre(self) -> np.ndarray:
        return np.array([self.x, self.y, self.height])

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Unit vectors of the image's right, the image's down and the optical axis."""
        p, r = math.radians(self.pitch), math.radians(self.roll)
        forward = np.array([0.0, math.cos(p), -math.sin(p)])
        right0 = np.array([1.0, 0.0, 0.0])
        down0 = np.cross(forward, right0)  # right x down = forward
        right = math.cos(r) * right0 + math.sin(r) * down0
        down = -math.sin(r) * right0 + math.cos(r) * down0
        return right, down, forward

    def focal(self, width: int) -> float:
        """Focal length in pixels for an image ``width`` pixels wide."""
        return (width / 2) / math.tan(math.radians(self.hfov) / 2)

    def depth(self, points) -> np.ndarray:
        """Distance of each point in front of the camera plane, metres."""
        return (np.asarray(points, float) - self.centre) @ self.basis()[2]

    def project(self, points, size) -> np.ndarray:
        """Image coordinates ``(x, y)`` of points in front of the camera, shape (N, 2)."""
        h, w = size
        right, down, forward = self.basis()
        rel = np.asarray(points, float).reshape(-1, 3) - self.centre
        z = rel @ forward
        f = self.focal(w)
        return np.stack(
            [(w - 1) / 2 + f * (rel @ right) / z, (h - 1) / 2 + f * (rel @ down) / z], axis=1
        )

    def rays(self, x, y, size) -> np.ndarray:
        """Directions (not unit) through image points ``(x, y)``, shape ``x.shape + (3,)``."""
        h, w = size
        right, down, forward = self.basis()
        f = self.focal(w)
        u = (np.asarray(x, float) - (w - 1) / 2) / f
        v = (np.asarray(y, float) - (h - 1) / 2) / f
        return forward + u[..., None] * right + v[..., None] * down

    def clip_polygon(self, vertices) -> np.ndarray:
        """The part of a convex 3-D polygon at depth >= :data:`NEAR` (Sutherland-Hodgman)."""
        vertices = np.asarray(vertices, float)
        depth = self.depth(vertices) - NEAR
        out = []
        for i in range(len(vertices)):
            a, b = vertices[i], vertices[(i + 1) % len(vertices)]
            da, db = depth[i], depth[(i + 1) % len(vertices)]
            if da >= 0:
                out.append(a)
            if (da >= 0) != (db >= 0):
                out.append(a + (b - a) * (da / (da - db)))
        return np.array(out).reshape(-1, 3)

    def clip_segment(self, a, b) -> np.ndarray | None:
        """The part of segment ``ab`` at depth >= :data:`NEAR`, as a (2, 3) array, or None."""
        a, b = np.asarray(a, float), np.asarray(b, float)
        da, db = self.depth([a, b]) - NEAR
        if da < 0 and db < 0:
            return None
        if da < 0:
            a = a + (b - a) * (da / (da - db))
        elif db < 0:
            b = a + (b - a) * (da / (da - db))
        return np.stack([a, b])
