"""Exact rasterisation of analytic regions onto the pixel grid.

Coordinates are ``(x, y)`` with x the column and y the row; pixel ``(row, col)`` has
its centre at ``(x, y) = (col, row)``. A pixel belongs to a region iff its centre lies
inside the region or on its boundary. Polygons are convex and tested with half-plane
(cross product) tests, circles with ``(x - cx)**2 + (y - cy)**2 <= r**2``; both in
float64 with no tolerance, so they are exact whenever the coordinates are exactly
representable (e.g. axis-aligned shapes at integer or half-integer positions). For a
rotated edge a centre within ~1e-12 px of the edge may fall on either side.
"""

from __future__ import annotations

import types
from dataclasses import dataclass

import numpy as np

from bench_common.naming import unknown_name_error

__all__ = [
    "CONTOURS",
    "Circle",
    "Polygon",
    "contour_map",
    "label_map",
    "one_sided_contour_map",
    "region_contour",
    "render",
]


@dataclass(frozen=True)
class Polygon:
    """A convex polygon, vertices ``((x, y), ...)`` in either winding order."""

    vertices: tuple[tuple[float, float], ...]

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        v = np.asarray(self.vertices, dtype=np.float64)
        a, b = v, np.roll(v, -1, axis=0)
        # Twice the signed area fixes the winding, so "inside" is one sign of the
        # cross products whichever order the vertices were given in.
        area2 = np.sum(a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1])
        sign = 1.0 if area2 >= 0 else -1.0
        inside = np.ones(np.broadcast(x, y).shape, dtype=bool)
        for (ax, ay), (bx, by) in zip(a, b, strict=True):
            inside &= sign * ((bx - ax) * (y - ay) - (by - ay) * (x - ax)) >= 0
        return inside


@dataclass(frozen=True)
class Circle:
    """A closed disk of centre ``(x, y)`` and radius ``radius``."""

    center: tuple[float, float]
    radius: float

    def contains(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        cx, cy = self.center
        return (x - cx) ** 2 + (y - cy) ** 2 <= self.radius**2


def label_map(regions, size, *, offset=(0.0, 0.0)) -> np.ndarray:
    """Index (1-based) of the last region containing each sample point, 0 for none.

    Sample points are the pixel centres shifted by ``offset = (dx, dy)``; later regions
    are painted over earlier ones, so a point shared by two regions takes the later.
    """
    h, w = size
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    x += offset[0]
    y += offset[1]
    labels = np.zeros((h, w), dtype=np.int32)
    for index, region in enumerate(regions, start=1):
        labels[region.contains(x, y)] = index
    return labels


def region_contour(labels: np.ndarray) -> np.ndarray:
    """Pixels of a region (label > 0) with a 4-neighbour of another label or off the image.

    With one region this is the mask pixels having a 4-neighbour outside the mask or
    lying on the image border: :func:`contour_map` with ``"inner4"``.
    """
    return _inner(labels, _FOUR)


#: The ground-truth contour definitions of :func:`contour_map`, by name.
CONTOURS = types.MappingProxyType(
    {
        "inner4": "region pixels with a 4-neighbour in another region, the ground or off the image",
        "perim8": "region pixels with an 8-neighbour in another region, the ground or off the "
        "image (MATLAB bwperim(BW, 8), off-image pixels being zero)",
        "outer": "pixels with a 4-neighbour in a region other than their own (ground pixels "
        "next to the object; both sides of an edge between two regions)",
        "band2": "inner4 | outer: the two pixels across each 4-neighbour boundary edge",
    }
)

_FOUR = ((-1, 0), (1, 0), (0, -1), (0, 1))
_EIGHT = (*_FOUR, (-1, -1), (-1, 1), (1, -1), (1, 1))


def _neighbours(labels: np.ndarray, offsets):
    """Each neighbour's label map at ``offsets`` (drow, dcol); -1 off the image."""
    padded = np.pad(labels, 1, constant_values=-1)
    h, w = labels.shape
    return [padded[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w] for dr, dc in offsets]


def _inner(labels: np.ndarray, offsets) -> np.ndarray:
    # -1 is no label, so every border pixel of a region differs from its padding.
    differs = np.zeros(labels.shape, dtype=bool)
    for neighbour in _neighbours(labels, offsets):
        differs |= neighbour != labels
    return differs & (labels > 0)


def _outer(labels: np.ndarray) -> np.ndarray:
    # Off the image (-1) and the ground (0) are no region, so neither marks a pixel.
    across = np.zeros(labels.shape, dtype=bool)
    for neighbour in _neighbours(labels, _FOUR):
        across |= (neighbour > 0) & (neighbour != labels)
    return across


def contour_map(labels: np.ndarray, definition: str = "inner4") -> np.ndarray:
    """The ground-truth contour of a label map under one of :data:`CONTOURS`.

    Parameters
    ----------
    labels : ndarray of int, shape (H, W)
        0 for the ground, ``k > 0`` for region ``k`` (:func:`label_map`).
    definition : {"inner4", "perim8", "outer", "band2"}, optional
        ``"inner4"`` (the default): pixels of a region with a 4-neighbour of another label
        or off the image. ``"perim8"``: the same with 8-neighbours; for one region this
        is MATLAB's ``bwperim(mask, 8)``, which erodes the zero-padded mask with a 3 x 3
        square, so a pixel whose only ground neighbour is diagonal counts and the image
        border is ground. ``"outer"``: pixels having a 4-neighbour in a region other than
        their own; the image border adds none. ``"band2"``: ``inner4 | outer``.

    Returns
    -------
    ndarray of bool, shape (H, W)

    Notes
    -----
    Every definition treats each boundary between two labels alike: at an edge between
    two regions both sides are marked by all four; against the ground ``inner4`` and
    ``perim8`` mark the object side, ``outer`` the ground side and ``band2`` both.

    Examples
    --------
    >>> labels = np.zeros((5, 5), int); labels[1:4, 1:4] = 1
    >>> int(contour_map(labels).sum()), int(contour_map(labels, "outer").sum())
    (8, 12)
    """
    if definition == "inner4":
        return _inner(labels, _FOUR)
    if definition == "perim8":
        return _inner(labels, _EIGHT)
    if definition == "outer":
        return _outer(labels)
    if definition == "band2":
        return _inner(labels, _FOUR) | _outer(labels)
    raise unknown_name_error("contour", definition, CONTOURS)


def one_sided_contour_map(labels: np.ndarray) -> np.ndarray:
    """``"inner4"`` with every boundary between two regions marked on one side only.

    A region pixel counts when a 4-neighbour has a lower label: an earlier-painted region,
    the ground (0) or off the image. Against the ground this is ``"inner4"`` (the object
    side); between two regions only the later one's side is marked, as a 1-px detector
    would mark one side of the step. Always a subset of ``contour_map(labels)``.
    """
    lower = np.zeros(labels.shape, dtype=bool)
    for neighbour in _neighbours(labels, _FOUR):
        lower |= neighbour < labels
    return lower & (labels > 0)


def render(regions, intensities, background, size, *, antialias: int = 1) -> np.ndarray:
    """Gray image of the painted regions, uint8.

    With ``antialias = k > 1`` each pixel averages ``k x k`` samples on a regular grid
    centred on the pixel centre (offsets ``(i + 0.5) / k - 0.5``), then rounds.
    """
    lut = np.asarray([background, *intensities], dtype=np.float64)
    offsets = (np.arange(antialias) + 0.5) / antialias - 0.5
    total = np.zeros(size, dtype=np.float64)
    for dy in offsets:
        for dx in offsets:
            total += lut[label_map(regions, size, offset=(dx, dy))]
    return np.clip(np.rint(total / antialias**2), 0, 255).astype(np.uint8)
