"""The ground truth of a street scene: the contour across surface boundaries, and its parts.

Every pixel shows some surface, so each boundary is between two surfaces: the contour
(:func:`street_contour`) marks, across each one, the pixel of the nearer surface (the
occluder's side, as the flat shapes mark the object's side against the ground), the
farther one (``"outer"``) or both (``"band2"``); the frame's border is no edge.

The critical parts of an obstacle (the nosing of each step, the curb's edge, a pole's
sides...) are 3-D polylines; a part's pixels are the contour pixels within
:data:`PART_TOLERANCE` pixels of its image, each given to the nearest part only (the
earlier part of the obstacle's order on a tie), so that no pixel counts for two parts
(:func:`part_pixels`).
"""

from __future__ import annotations

import numpy as np

from .. import raycast

__all__ = ["PART_TOLERANCE", "part_pixels", "street_contour"]

#: Contour pixels within this many pixels of a part's image belong to the part.
PART_TOLERANCE = 1.0

_FOUR = ((0, 1), (1, 0))
_EIGHT = (*_FOUR, (1, 1), (1, -1))


def street_contour(surfaces, distance, definition="inner4") -> np.ndarray:
    """The ground truth of a street scene: one side, or both, of each surface boundary.

    Every pixel shows some surface, so each boundary separates two surfaces (never "the
    object" from "the ground", as in the flat shapes). Of the two pixels across it, the
    one that shows the nearer surface (smaller ray distance; the upper or left pixel of
    an exact tie) is the occluder's side.

    Parameters
    ----------
    surfaces : ndarray of int, shape (H, W)
        The surface each pixel shows (0 for the sky).
    distance : ndarray of float, shape (H, W)
        The ray distance of each pixel centre's point (inf for the sky).
    definition : str
        ``"inner4"``: the nearer pixel of each pair of 4-neighbours on different surfaces;
        ``"perim8"``: the same over 8-neighbours; ``"outer"``: the farther pixel of each
        4-neighbour pair; ``"band2"``: both. The frame's border is no boundary.

    Returns
    -------
    ndarray of bool, shape (H, W)
        One pixel wide along each boundary for ``inner4`` and ``outer``.
    """
    h, w = surfaces.shape
    out = np.zeros((h, w), bool)
    far_side = definition == "outer"
    for dr, dc in _EIGHT if definition == "perim8" else _FOUR:
        # Pixel p = (r, c) and its neighbour q = (r + dr, c + dc), both inside the frame.
        rows = slice(0, h - dr)
        cols = slice(max(0, -dc), w - max(0, dc))
        q_rows = slice(dr, h)
        q_cols = slice(max(0, dc), w - max(0, -dc))
        differs = surfaces[rows, cols] != surfaces[q_rows, q_cols]
        p_nearer = distance[rows, cols] <= distance[q_rows, q_cols]
        if definition == "band2":
            out[rows, cols] |= differs
            out[q_rows, q_cols] |= differs
            continue
        mark_p = differs & (p_nearer != far_side)
        out[rows, cols] |= mark_p
        out[q_rows, q_cols] |= differs & ~mark_p
    return out


def part_pixels(contour, parts, view) -> dict:
    """Each part's contour pixels: those within :data:`PART_TOLERANCE` of its image and
    nearer to it than to any other part's (the earlier part on a tie)."""
    rows, cols = np.nonzero(contour)
    centres = np.stack([cols, rows], axis=1).astype(float)
    distance = np.full((len(parts), len(centres)), np.inf)
    for k, polylines in enumerate(parts.values()):
        for polyline in polylines:
            distance[k] = np.minimum(
                distance[k], raycast.polyline_distance(centres, polyline, view)
            )
    nearest = distance.argmin(axis=0)
    near = distance.min(axis=0) <= PART_TOLERANCE
    out = {}
    for k, name in enumerate(parts):
        mask = np.zeros(contour.shape, bool)
        chosen = near & (nearest == k)
        mask[rows[chosen], cols[chosen]] = True
        out[name] = mask
    return out
