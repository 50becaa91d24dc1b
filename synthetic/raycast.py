"""Ray casting of an obstacle layout: which surface each sample sees, its light and its truth.

A sample point of the image belongs to the first item its ray meets (a z-buffer over the
items the camera faces; on a tie, as for coplanar faces such as a door on its wall, the
later item of the layout wins, as if painted last). This is the rule of the 2-D shapes of
:mod:`synthetic.raster`, a pixel centre inside the projected outline, applied to each
surface's visible part.

Under a rolling shutter the rows of a frame are read one after another while the camera
turns (the yaw of a walking body), so each row has its own camera: :class:`View` turns the
rays of row ``y`` about the vertical through the optical centre by
``sweep * (y / (H - 1) - 1/2)``, and projects points the same way. The geometry each row
sees, hence the ground truth, is exact for that row's camera.
"""

from __future__ import annotations

import math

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
    from the first row to the last."""

    def __init__(self, camera: Camera, size, sweep: float = 0.0):
        self.camera, self.size, self.sweep = camera, tuple(size), float(sweep)

    def _angle(self, y) -> np.ndarray:
        return self.sweep * (np.asarray(y, float) / max(self.size[0] - 1, 1) - 0.5)

    def rays(self, x, y) -> np.ndarray:
        rays = self.camera.rays(x, y, self.size)
        return rays if self.sweep == 0 else _turn(rays, self._angle(y))

    def project(self, points) -> np.ndarray:
        """Image ``(x, y)`` of world points, each seen by the camera of the row it lands in."""
        points = np.asarray(points, float).reshape(-1, 3)
        xy = self.camera.project(points, self.size)
        if self.sweep == 0:
            return xy
        rel = points - self.camera.centre
        for _ in range(8):  # the row depends on the projection: a fixed point, fast to reach
            turned = _turn(rel, -self._angle(xy[:, 1])) + self.camera.centre
            xy = self.camera.project(turned, self.size)
        return xy


def hit_face(origin, direction, face: Face) -> np.ndarray:
    """Ray parameter of the hit inside the face (inf for none), for rays ``origin + t dir``."""
    shape = np.shape(direction)[:-1]
    origin = np.broadcast_to(origin, np.shape(direction)).reshape(-1, 3)
    direction = np.reshape(direction, (-1, 3))
    with np.errstate(divide="ignore", invalid="ignore"):
        t = ((face.vertices[0] - origin) @ face.normal) / (direction @ face.normal)
    out = np.full(t.shape, np.inf)
    ahead = np.flatnonzero(np.isfinite(t) & (t > 1e-9))  # most rays miss the plane: skip them
    if len(ahead):
        local = origin[ahead] + t[ahead, None] * direction[ahead] - face.vertices[0]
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
    origin = np.broadcast_to(view.camera.centre, rays.shape)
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


def near_polyline(pixels, polyline, view: View, tolerance: float) -> np.ndarray:
    """Which pixel centres (``(x, y)`` rows) lie within ``tolerance`` of a 3-D polyline's image.

    Each segment is clipped to the camera's near plane and cut into pieces of about a
    pixel, so that the image of a segment bent by a rolling shutter is followed too.
    """
    near = np.zeros(len(pixels), bool)
    for a, b in zip(polyline[:-1], polyline[1:], strict=True):
        piece = view.camera.clip_segment(a, b)
        if piece is None:
            continue
        ends = view.project(piece)
        pieces = 1 if view.sweep == 0 else max(1, math.ceil(np.hypot(*(ends[1] - ends[0]))))
        if pieces > 4096:  # a segment reaching towards the camera: bound the work
            pieces = 4096
        steps = np.linspace(0.0, 1.0, pieces + 1)[:, None]
        image = view.project(piece[0] + steps * (piece[1] - piece[0]))
        for p, q in zip(image[:-1], image[1:], strict=True):
            near |= segment_distance(pixels, p, q) <= tolerance
    return near
