"""Ray casting of an obstacle layout: which surface each sample sees, its light and its truth.

A sample point of the image belongs to the first item its ray meets (a z-buffer over the
items the camera faces; on a tie, as for coplanar faces such as a door on its wall, the
later item of the layout wins, as if painted last). This is the rule of the 2-D shapes of
:mod:`synthetic.raster`, a pixel centre inside the projected outline, applied to each
surface's visible part.

Under a rolling shutter the rows of a frame are read one after another while the camera
turns (the yaw of a walking body), so each row has its own camera: :class:`View` turns the
rays of row ``y`` about the vertical through the optical centre by
``sweep * (y / (H - 1) - 1/2)`` (``y`` within the rows read, ``[-1/2, H - 1/2]``), and
projects a point where the camera of the row it lands in sees it (:meth:`View.project`,
checked exact up to :data:`synthetic.street.MAX_SKEW` at 240 x 320 and 480 x 640). The geometry each row sees, hence
the ground truth, is exact for that row's camera.
"""

from __future__ import annotations

import numpy as np

from .obstacles import Cylinder, Face
from .pinhole import Camera
from .raster import Polygon

__all__ = ["View", "cast", "hit_cylinder", "hit_face", "shadowed"]


def _turn(vectors: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotate vectors about the world's vertical axis by ``angle`` radians (to the right)."""
    c, s = np.cos(angle), np.sin(angle)
    x, y = vectors[..., 0], vectors[..., 1]
    return np.stack([c * x + s * y, -s * x + c * y, vectors[..., 2]], axis=-1)


class View:
    """The cameras of one exposure: ``camera`` at mid-readout, and a yaw ``sweep`` (radians)
    from the first row to the last.

    Rows are read from ``y = -1/2`` to ``H - 1/2`` (the pixels' extent); a point above or
    below the frame is taken with the first or last row's camera.
    """

    #: Bisection steps of :meth:`project`: the row to ``H * 2**-50`` of a pixel.
    STEPS = 50
    #: Largest residual of :meth:`project`'s row, pixels.
    RESIDUAL = 1e-6

    def __init__(self, camera: Camera, size, sweep: float = 0.0):
        self.camera, self.size, self.sweep = camera, tuple(size), float(sweep)

    def _angle(self, y) -> np.ndarray:
        h = self.size[0]
        rows = np.clip(np.asarray(y, float), -0.5, h - 0.5)
        return self.sweep * (rows / max(h - 1, 1) - 0.5)

    def rays(self, x, y) -> np.ndarray:
        rays = self.camera.rays(x, y, self.size)
        return rays if self.sweep == 0 else _turn(rays, self._angle(y))

    def clip_segment(self, a, b) -> np.ndarray | None:
        """The part of segment ``ab`` in front of the near planes of the middle, first and
        last rows' cameras (:meth:`synthetic.pinhole.Camera.clip_segment`), or None."""
        piece = self.camera.clip_segment(a, b)
        centre = self.camera.centre
        for row in (-0.5, self.size[0] - 0.5) if self.sweep else ():
            if piece is None:
                return None
            angle = self._angle(row)
            # A row's camera is the middle one turned about its centre: clip the segment
            # turned the other way by the middle camera, and turn the piece back.
            clipped = self.camera.clip_segment(*(_turn(piece - centre, -angle) + centre))
            piece = None if clipped is None else _turn(clipped - centre, angle) + centre
        return piece

    def _seen_from(self, rel, row) -> np.ndarray:
        """Image ``(x, y)`` of points (relative to the centre) in the camera of ``row``."""
        turned = _turn(rel, -self._angle(row)) + self.camera.centre
        return self.camera.project(turned, self.size)

    def project(self, points) -> np.ndarray:
        """Image ``(x, y)`` of world points, each seen by the camera of the row it lands in.

        The row ``y`` of a point is the root of ``Y(y) = y``, ``Y(y)`` being its row in row
        ``y``'s camera; it is found by bisection over the rows read (to :attr:`RESIDUAL`
        pixels, checked), so it is exact at any skew that keeps ``Y`` continuous: a point
        that some row's camera has behind it gets NaN rather than a wrong position
        (:meth:`clip_segment` keeps segments in front of them).
        """
        points = np.asarray(points, float).reshape(-1, 3)
        if self.sweep == 0:
            return self.camera.project(points, self.size)
        rel = points - self.camera.centre
        h = self.size[0]
        low, high = np.full(len(rel), -0.5), np.full(len(rel), h - 0.5)
        above = self._seen_from(rel, low)[:, 1] <= low  # seen above the first row
        below = self._seen_from(rel, high)[:, 1] >= high
        for _ in range(self.STEPS):
            mid = (low + high) / 2
            ahead = self._seen_from(rel, mid)[:, 1] > mid
            low, high = np.where(ahead, mid, low), np.where(ahead, high, mid)
        row = np.where(above, -0.5, np.where(below, h - 0.5, (low + high) / 2))
        xy = self._seen_from(rel, row)
        inside = ~above & ~below
        residual = np.where(inside, np.abs(xy[:, 1] - row), 0.0)
        xy[~(residual <= self.RESIDUAL)] = np.nan
        return xy


def hit_face(origin, direction, face: Face) -> np.ndarray:
    """Ray parameter of the hit inside the face (inf for none), for rays ``origin + t dir``."""
    shape = np.shape(direction)[:-1]
    direction = np.reshape(direction, (-1, 3))
    one_origin = np.ndim(origin) == 1  # every ray from one point (the camera): no copies
    if not one_origin:
        origin = np.broadcast_to(origin, np.shape(direction)).reshape(-1, 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((face.vertices[0] - origin) @ face.normal) / (direction @ face.normal)
    out = np.full(t.shape, np.inf)
    ahead = np.flatnonzero(np.isfinite(t) & (t > 1e-9))  # most rays miss the plane: skip them
    if len(ahead):
        start = origin if one_origin else origin[ahead]
        local = start + t[ahead, None] * direction[ahead] - face.vertices[0]
        rel = face.vertices - face.vertices[0]
        s_axis, t_axis = face.s_axis, face.t_axis
        polygon = Polygon(tuple(zip(rel @ s_axis, rel @ t_axis, strict=True)))
        inside = polygon.contains(local @ s_axis, local @ t_axis)
        out[ahead[inside]] = t[ahead[inside]]
    return out.reshape(shape)


def hit_cylinder(origin, direction, item: Cylinder, *, first: bool = True):
    """Ray parameter of the hit on the side or the top (inf for none), and the normals.

    ``first`` takes the nearer root of the side (rays from outside); otherwise a ray that
    starts on the cylinder may also leave through the far side (shadow rays).
    """
    cx, cy = item.centre
    ox, oy = origin[..., 0] - cx, origin[..., 1] - cy
    dx, dy, dz = direction[..., 0], direction[..., 1], direction[..., 2]
    a = dx * dx + dy * dy
    b = 2 * (ox * dx + oy * dy)
    c = ox * ox + oy * oy - item.radius**2
    disc = b * b - 4 * a * c
    with np.errstate(divide="ignore", invalid="ignore"):
        root = np.sqrt(np.maximum(disc, 0.0))
        t_side = (-b - root) / (2 * a)
        if not first:
            t_side = np.where(t_side > 1e-9, t_side, (-b + root) / (2 * a))
        z_side = origin[..., 2] + t_side * dz
        side_ok = (disc >= 0) & (a > 0) & (t_side > 1e-9) & (z_side >= 0) & (z_side <= item.height)
        t_top = (item.height - origin[..., 2]) / dz
        top_x, top_y = ox + t_top * dx, oy + t_top * dy
        top_ok = (t_top > 1e-9) & (top_x**2 + top_y**2 <= item.radius**2)
    t = np.where(side_ok, t_side, np.inf)
    t = np.where(top_ok & (t_top < t), t_top, t)
    on_top = top_ok & (t == t_top)
    hit = origin + np.where(np.isfinite(t), t, 0.0)[..., None] * direction
    normal = np.zeros(direction.shape)
    normal[..., 0] = np.where(on_top, 0.0, (hit[..., 0] - cx) / item.radius)
    normal[..., 1] = np.where(on_top, 0.0, (hit[..., 1] - cy) / item.radius)
    normal[..., 2] = np.where(on_top, 1.0, 0.0)
    return t, normal


def faces_camera(item, camera: Camera) -> bool:
    """Whether the camera sees the item's front (cylinders always show a side)."""
    if isinstance(item, Cylinder):
        return True
    return float(item.normal @ (camera.centre - item.vertices[0])) > 1e-12


def _hit(origin, rays, item) -> np.ndarray:
    if isinstance(item, Cylinder):
        return hit_cylinder(origin, rays, item)[0]
    return hit_face(origin, rays, item)


def cast(items, view: View, offset) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The first item each sample's ray meets.

    Returns ``labels`` (item index + 1, 0 for the sky), ``t`` (the ray parameter, inf for
    the sky) and ``rays``, each per pixel, for samples at the pixel centres + ``offset``.
    """
    h, w = view.size
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    rays = view.rays(x + offset[0], y + offset[1])
    origin = view.camera.centre
    labels = np.zeros((h, w), np.int32)
    nearest = np.full((h, w), np.inf)
    for index, item in enumerate(items):
        if not faces_camera(item, view.camera):
            continue
        t = _hit(origin, rays, item)
        # Ties go to the later item (a door painted on its wall); the factor absorbs the
        # rounding of two hits on one plane.
        closer = np.isfinite(t) & (t <= nearest * (1 + 1e-12))
        labels[closer] = index + 1
        nearest[closer] = t[closer]
    return labels, nearest, rays


def shadowed(points, item_index, items, sun) -> np.ndarray:
    """Whether the way from each point (on item ``item_index``) to the sun meets an item.

    Every item casts shadows, seen or not; a face does not shadow itself (a point on a
    plane leaves it), a cylinder's own far side is left to its Lambert term.
    """
    shade = np.zeros(len(points), bool)
    direction = np.broadcast_to(sun, points.shape)
    for k, other in enumerate(items):
        if k == item_index:
            continue
        if isinstance(other, Cylinder):
            t = hit_cylinder(points, direction, other, first=False)[0]
        else:
            t = hit_face(points, direction, other)
        shade |= np.isfinite(t)
    return shade


def normals(points, item) -> np.ndarray:
    """The outward normal of the item at points on it."""
    if isinstance(item, Cylinder):
        out = np.zeros(points.shape)
        on_top = np.abs(points[:, 2] - item.height) < 1e-9
        out[:, 0] = (points[:, 0] - item.centre[0]) / item.radius
        out[:, 1] = (points[:, 1] - item.centre[1]) / item.radius
        out[on_top] = (0.0, 0.0, 1.0)
        return out
    return np.broadcast_to(item.normal, points.shape)


def surface_coordinates(points, item) -> tuple[np.ndarray, np.ndarray]:
    """Texture coordinates ``(s, t)`` in metres on the item's surface."""
    if isinstance(item, Cylinder):
        angle = np.arctan2(points[:, 1] - item.centre[1], points[:, 0] - item.centre[0])
        return item.radius * angle, points[:, 2]
    rel = points - item.vertices[0]
    return rel @ item.s_axis, rel @ item.t_axis


def segment_distance(points, a, b) -> np.ndarray:
    """Distance of each 2-D point to the segment ``ab``."""
    ab = b - a
    denom = float(ab @ ab)
    u = np.zeros(len(points)) if denom == 0 else np.clip((points - a) @ ab / denom, 0, 1)
    return np.hypot(*(points - (a + u[:, None] * ab)).T)


#: Most pieces a segment is cut into under a rolling shutter (one reaching towards the
#: camera would need many more: the work is bounded).
MAX_PIECES = 4096


def polyline_distance(pixels, polyline, view: View) -> np.ndarray:
    """Distance of pixel centres (``(x, y)`` rows) to a 3-D polyline's image (inf for none).

    Each segment is clipped to the near planes of the view's cameras and, under a rolling
    shutter, cut into pieces of about a pixel, so that its bent image is followed too.
    """
    clipped = [view.clip_segment(a, b) for a, b in zip(polyline[:-1], polyline[1:], strict=True)]
    clipped = np.array([piece for piece in clipped if piece is not None]).reshape(-1, 2, 3)
    ends = view.project(clipped.reshape(-1, 3)).reshape(-1, 2, 2)
    if view.sweep == 0:
        starts, stops = ends[:, 0], ends[:, 1]
    else:
        length = np.hypot(*(ends[:, 1] - ends[:, 0]).T)
        counts = np.where(np.isfinite(length), np.ceil(np.nan_to_num(length)), MAX_PIECES)
        counts = np.clip(counts, 1, MAX_PIECES).astype(int)
        owner = np.repeat(np.arange(len(clipped)), counts + 1)
        first = np.repeat(np.cumsum(counts + 1) - (counts + 1), counts + 1)
        fraction = (np.arange(len(owner)) - first) / counts[owner]
        a, b = clipped[owner, 0], clipped[owner, 1]
        image = view.project(a + fraction[:, None] * (b - a))
        last = np.cumsum(counts + 1) - 1  # no piece from a segment's end to the next start
        keep = np.ones(len(image) - 1, bool)
        keep[last[:-1]] = False
        starts, stops = image[:-1][keep], image[1:][keep]
    out = np.full(len(pixels), np.inf)
    for p, q in zip(starts, stops, strict=True):
        if np.isfinite(p).all() and np.isfinite(q).all():
            out = np.minimum(out, segment_distance(pixels, p, q))
    return out
