"""Plane geometry of the flat shapes: rotations, boxes, extents and placement in the image.

Coordinates are ``(x, y)`` = (column, row), y down; angles are degrees counter-clockwise
on screen.
"""

from __future__ import annotations

import math

from .specs import MARGIN

__all__ = ["box", "corners", "cos_sin", "extents", "place", "room", "rotate"]


def cos_sin(degrees: float) -> tuple[float, float]:
    # Exact values at multiples of 90 degrees keep axis-aligned edges on exact coordinates.
    quarter = degrees / 90.0
    if quarter.is_integer():
        return [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)][int(quarter) % 4]
    rad = math.radians(degrees)
    return math.cos(rad), math.sin(rad)


def rotate(points, center, degrees):
    """Rotate ``(x, y)`` points counter-clockwise on screen (y down) about ``center``."""
    c, s = cos_sin(degrees)
    cx, cy = center
    return [(cx + (x - cx) * c + (y - cy) * s, cy - (x - cx) * s + (y - cy) * c) for x, y in points]


def box(cx, cy, width, height):
    """Axis-aligned rectangle corners, clockwise on screen from the top-left."""
    return corners(cx - width / 2, cy - height / 2, cx + width / 2, cy + height / 2)


def corners(x0, y0, x1, y1):
    return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]


def extents(width, height, rotation):
    """Half extents along x and y of a ``width x height`` box rotated by ``rotation``."""
    c, s = (abs(t) for t in cos_sin(rotation))
    return (width * c + height * s) / 2, (width * s + height * c) / 2


def place(u: float, extent: float, dim: int) -> float:
    """A centre coordinate such that ``centre +- extent`` lies in ``[1, dim - 2]``."""
    low, high = MARGIN + extent, dim - 1 - MARGIN - extent
    return low + u * (high - low) if high >= low else (dim - 1) / 2.0


def room(size) -> float:
    """Largest diameter a drawn shape may have: the span of ``[1, min(H, W) - 2]``."""
    return min(size) - 1 - 2 * MARGIN
