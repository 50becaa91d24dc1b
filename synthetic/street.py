"""Urban obstacles in perspective, with exact ground truth and labelled critical parts.

:func:`make_street` renders an obstacle of :data:`synthetic.obstacles.OBSTACLES` (stairs
up and down, a curb, a pole, a bollard, a door, a pillar) through a chest-height
:class:`~synthetic.pinhole.Camera`. Each pixel shows the surface its centre's ray meets
first (:func:`synthetic.raycast.cast`). Every pixel shows some surface, so each boundary
is between two surfaces: the contour (:func:`street_contour`) marks, across each one, the
pixel of the nearer surface (the occluder's side, as the flat shapes mark the object's
side against the ground), the farther one (``"outer"``) or both (``"band2"``); the
frame's border is no edge.

The image is rendered in linear light: reflectance (:mod:`synthetic.materials`) times a
Lambert shading by a sun and the sky, ``AMBIENT * (1 + n_z) / 2 + DIRECT * max(0, n . sun)``
for a surface of unit normal ``n`` (``n_z`` its up component: a horizontal surface sees
the whole sky dome, a vertical one half of it; the light the ground reflects back is left
out) with the direct part removed in shadows, averaged over ``antialias**2`` samples per
pixel (:data:`ANTIALIAS` by default) and encoded with the display gamma of
:mod:`synthetic.sensor`.

The critical parts of an obstacle (the nosing of each step, the curb's edge, a pole's
sides...) are 3-D polylines; a part's pixels are the contour pixels within
:data:`PART_TOLERANCE` pixels of its image, each given to the nearest part only (the
earlier part of the obstacle's order on a tie), so that no pixel counts for two parts.
"""

from __future__ import annotations

import math
import types
from dataclasses import dataclass, field

import numpy as np

from bench_common.checks import is_finite_real
from bench_common.naming import unknown_name_error

from . import raycast
from .checks import check_seed
from .materials import MATERIALS
from .obstacles import OBSTACLES, Cylinder, Obstacle
from .pinhole import Camera
from .raster import CONTOURS
from .scene import Scene, _check_size
from .sensor import GAMMA

__all__ = [
    "AMBIENT",
    "ANTIALIAS",
    "DIRECT",
    "PART_TOLERANCE",
    "SKY",
    "WHITE",
    "StreetScene",
    "check_street_params",
    "make_street",
    "street_contour",
]

#: Share of the light that comes from the sky on a horizontal surface, shadows included; a
#: surface of unit normal ``n`` sees ``(1 + n_z) / 2`` of the sky dome, so of this light.
AMBIENT = 0.4
#: Share that comes straight from the sun.
DIRECT = 0.6
#: Reflectance that is rendered white when fully lit.
WHITE = 0.9
#: Linear brightness of the sky (pixels that meet no surface).
SKY = 1.0
#: Contour pixels within this many pixels of a part's image belong to the part.
PART_TOLERANCE = 1.0
#: The fields of a camera as ``params["camera"]`` records them.
CAMERA_FIELDS = ("height", "pitch", "hfov", "x", "y", "roll")
#: Largest rolling-shutter skew, in pixels.
MAX_SKEW = 200.0
#: Samples per axis and pixel of every street image by default: static scenes (through
#: ``make_scene`` too), walks and ``csm-bench generate`` alike. The smallest at which the
#: flicker of Canny, Sobel (thinned or not) and CSM on a stairs_up walk (from 10 m, 8 fps)
#: and a pole walk (from 4 m, 30 fps) at 240 x 320 is within 0.02 of 12 and 16 samples':
#: fewer samples alias the sub-pixel texture, which then flickers (Canny's stairs_up
#: flicker is 0.30 at 2, 0.17 at 4, 0.14 at 7, 0.13 at 8, 0.11-0.12 at 12-16). Part recall
#: (7 obstacles, 3 seeds) moves by single parts, up to 0.035 between any two sample counts
#: from 3 on for Canny and Sobel and up to 0.07 for CSM, whose parts sit at the found
#: fraction.
ANTIALIAS = 8


def _sun(elevation: float, azimuth: float) -> np.ndarray:
    """Unit vector towards the sun; azimuth 0 is behind the camera, positive to its left."""
    e, a = math.radians(elevation), math.radians(azimuth)
    return np.array([-math.sin(a) * math.cos(e), -math.cos(a) * math.cos(e), math.sin(e)])


def _light(labels, t, rays, items, textures, view, sun, centre) -> np.ndarray:
    """Linear brightness of one sample per pixel.

    ``centre`` is ``(labels, shadow map)`` at the pixel centres, or None without shadows:
    a sample on the same item as its pixel's centre shares the centre's shadow (the shadow
    test is the costly part), the others are tested on their own.
    """
    light = np.full(labels.shape, SKY)
    for index, item in enumerate(items):
        where = labels == index + 1
        if not where.any():
            continue
        points = view.camera.centre + t[where][:, None] * rays[where]
        normal = raycast.normals(points, item)
        sky = AMBIENT * (1 + normal[:, 2]) / 2
        lambert = np.maximum(0.0, normal @ sun)
        if centre is not None:
            shadow = centre[1][where]
            other = centre[0][where] != index + 1
            if other.any():
                shadow[other] = raycast.shadowed(points[other], index, items, sun)
            lambert = np.where(shadow, 0.0, lambert)
        s, t_coord = raycast.surface_coordinates(points, item)
        light[where] = textures[index](s, t_coord) * (sky + DIRECT * lambert) / WHITE
    return light


def _shadow_map(labels, t, rays, items, view, sun) -> np.ndarray:
    shadow = np.zeros(labels.shape, bool)
    for index in range(len(items)):
        where = labels == index + 1
        if where.any():
            points = view.camera.centre + t[where][:, None] * rays[where]
            shadow[where] = raycast.shadowed(points, index, items, sun)
    return shadow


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


def _part_pixels(contour, parts, view) -> dict:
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


@dataclass(frozen=True, eq=False)
class StreetScene(Scene):
    """A rendered obstacle scene and its ground truth: a :class:`synthetic.Scene` with the
    obstacle's parts. Arrays are read-only.

    Attributes
    ----------
    shape, image, params, degradations, degradation_seed
        As for :class:`synthetic.Scene`; ``params`` holds the camera and the sun too, and
        ``make_scene(shape, size=scene.size, **scene.params)`` rebuilds the clean scene.
    mask : ndarray of bool, shape (H, W)
        Pixels of the obstacle's surfaces (not the ground, the facade or the sky).
    contour : ndarray of bool, shape (H, W)
        The ground truth under ``params["contour"]`` from the surfaces' regions.
    geometry : None
        The outline is not one set of polygons; distance metrics use ``contour``.
    parts : mapping of str to ndarray of bool
        Each critical part's contour pixels (subsets of ``contour``), nearest part first.
    ground : ndarray of bool, shape (H, W)
        The walking surfaces that are not the obstacle (ground, road, sidewalk, the landing
        one stands on): where texture is taken for contour.
    surfaces : ndarray of int32, shape (H, W)
        Index into ``surface_names`` of the surface each pixel shows, 0 for the sky.
    surface_names : tuple of str
        ``("sky", ...)`` in the order of their labels.
    points : ndarray of float64, shape (H, W, 3)
        The world point (metres) each pixel centre shows, NaN for the sky: what moves
        where between two frames of a sequence.
    """

    parts: types.MappingProxyType = field(
        default_factory=lambda: types.MappingProxyType({}), repr=False
    )
    ground: np.ndarray | None = field(default=None, repr=False)
    surfaces: np.ndarray | None = field(default=None, repr=False)
    surface_names: tuple = ()
    points: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self):
        super().__post_init__()
        arrays = (self.ground, self.surfaces, self.points, *self.parts.values())
        for array in arrays:
            if array is not None:
                array.setflags(write=False)


def _check_params(shape: str, spec: Obstacle, given: dict) -> dict:
    for name in given:
        if name not in spec.params:
            raise unknown_name_error(
                "parameter", name, spec.params, context=f" for shape {shape!r}"
            )
    used = {}
    for name, (default, low, high, _) in spec.params.items():
        value = given.get(name, default)
        integer = isinstance(default, int)
        ok = is_finite_real(value) and low <= value <= high
        if integer:
            ok = ok and float(value).is_integer()
        if not ok:
            kind = "an integer" if integer else "a number"
            raise ValueError(
                f"Invalid {name} for shape {shape!r}. Should be {kind} in [{low}, {high}]. "
                f"Got: {value!r}"
            )
        used[name] = int(value) if integer else float(value)
    return used


def _check_option(name, value, low, high) -> float:
    if not (is_finite_real(value) and low <= value <= high):
        raise ValueError(f"Invalid {name}. Should be a number in [{low}, {high}]. Got: {value!r}")
    return float(value)


def _check_camera(camera) -> Camera:
    if camera is None:
        return Camera()
    if isinstance(camera, dict):  # as recorded in params
        unknown = sorted(set(camera) - set(CAMERA_FIELDS))
        if unknown:
            raise ValueError(f"Invalid camera. Unknown fields {unknown}. Got: {camera!r}")
        camera = Camera(**camera)
    if not isinstance(camera, Camera):
        raise ValueError(f"Invalid camera. Should be a synthetic.pinhole.Camera. Got: {camera!r}")
    return camera


def _check_sun(sun) -> tuple[float, float]:
    if not (isinstance(sun, tuple | list) and len(sun) == 2):
        raise ValueError(f"Invalid sun. Should be (elevation, azimuth) in degrees. Got: {sun!r}")
    return _check_option("sun elevation", sun[0], 5.0, 90.0), _check_option(
        "sun azimuth", sun[1], -180.0, 180.0
    )


def _check_shadows(shadows) -> bool:
    if not isinstance(shadows, bool):
        raise ValueError(f"Invalid shadows. Should be True or False. Got: {shadows!r}")
    return shadows


def _check_antialias(antialias) -> int:
    if not (isinstance(antialias, int) and 1 <= antialias <= 8):
        raise ValueError(f"Invalid antialias. Should be an integer in [1, 8]. Got: {antialias!r}")
    return antialias


#: The checks of :func:`make_street`'s options besides the obstacle's own parameters (and
#: ``size``, ``seed`` and ``contour``), by name.
_OPTIONS = types.MappingProxyType(
    {
        "camera": _check_camera,
        "texture": lambda texture: _check_option("texture", texture, 0.0, 2.0),
        "sun": _check_sun,
        "shadows": _check_shadows,
        "antialias": _check_antialias,
        "rolling_shutter": lambda skew: _check_option("rolling_shutter", skew, -MAX_SKEW, MAX_SKEW),
    }
)


def check_street_params(shape, given: dict) -> None:
    """Check the given parameters of an obstacle scene without rendering it: the
    obstacle's own (each in its declared range, :data:`synthetic.obstacles.OBSTACLES`)
    and :func:`make_street`'s options (``camera``, ``texture``, ``sun``, ``shadows``,
    ``antialias``, ``rolling_shutter``).

    Raises
    ------
    ValueError
        The messages of :func:`make_street`.
    """
    if not isinstance(shape, str) or shape not in OBSTACLES:
        raise unknown_name_error("shape", shape, OBSTACLES)
    _check_params(shape, OBSTACLES[shape], {k: v for k, v in given.items() if k not in _OPTIONS})
    for name, value in given.items():
        if name in _OPTIONS:
            _OPTIONS[name](value)


def make_street(
    shape,
    *,
    size=(480, 640),
    camera=None,
    texture=1.0,
    sun=(45.0, 30.0),
    shadows=True,
    antialias=ANTIALIAS,
    contour="inner4",
    rolling_shutter=0.0,
    seed=0,
    **params,
) -> StreetScene:
    """Render an urban obstacle through a chest-height pinhole camera.

    Parameters
    ----------
    shape : str
        A key of :data:`synthetic.obstacles.OBSTACLES`: ``stairs_up``, ``stairs_down``, ``curb``, ``pole``,
        ``bollard``, ``wall_door`` or ``pillar``.
    size : (int, int), optional
        ``(H, W)`` in pixels.
    camera : synthetic.pinhole.Camera or dict, optional
        Height, pitch, field of view, position and roll (a dict of those fields, as
        ``params["camera"]`` records them, is accepted); the default stands at the origin
        at 1.3 m, pitched 15 degrees down, 60 degrees wide.
    texture : float, optional
        Contrast of the surface textures, in [0, 2] (0: uniform surfaces).
    sun : (float, float), optional
        Elevation (degrees above the horizon, in [5, 90]) and azimuth (degrees, 0 behind
        the camera, positive to its left) of the sun.
    shadows : bool, optional
        Whether surfaces out of the sun's line of sight get the sky's light only.
    antialias : int, optional
        Samples per axis and pixel for the image, in [1, 8] (default :data:`ANTIALIAS`,
        the fewest at which the detectors' flicker no longer measures texture aliasing).
        The ground truth is the pixel centres'.
    contour : str, optional
        The ground-truth definition (:data:`synthetic.raster.CONTOURS`).
    rolling_shutter : float, optional
        Rolling-shutter skew in pixels, in [-200, 200]: how far the camera's yaw during
        the frame's readout moves a point at the image centre between the first row and
        the last (positive: turning right). It bends the geometry, so the ground truth
        is that of each row's camera (:class:`synthetic.raycast.View`).
    seed : int, optional
        Seed of the textures' generator.
    **params
        The obstacle's parameters (:data:`synthetic.obstacles.OBSTACLES`, each with a
        default and a range).

    Returns
    -------
    StreetScene

    Examples
    --------
    >>> scene = make_street("stairs_up", size=(120, 160), steps=3, texture=0)
    >>> list(scene.parts)
    ['nosing_1', 'nosing_2', 'nosing_3']
    >>> bool(scene.parts["nosing_1"].any())
    True
    """
    if not isinstance(shape, str) or shape not in OBSTACLES:
        raise unknown_name_error("shape", shape, OBSTACLES)
    spec = OBSTACLES[shape]
    used = _check_params(shape, spec, params)
    camera = _check_camera(camera)
    size = _check_size(size)
    texture = _OPTIONS["texture"](texture)
    elevation, azimuth = _OPTIONS["sun"](sun)
    shadows = _OPTIONS["shadows"](shadows)
    antialias = _OPTIONS["antialias"](antialias)
    if not isinstance(contour, str) or contour not in CONTOURS:
        raise unknown_name_error("contour", contour, CONTOURS)
    seed = check_seed(seed)
    skew = _OPTIONS["rolling_shutter"](rolling_shutter)

    layout = spec.build(used, camera)
    items = layout.items
    rng = np.random.default_rng(seed)
    textures = [MATERIALS[item.material].build(rng, texture) for item in items]
    view = raycast.View(camera, size, sweep=skew / camera.focal(size[1]))
    sun_vector = _sun(elevation, azimuth)
    centre_cast = raycast.cast(items, view, (0.0, 0.0))
    centre_labels = centre_cast[0]
    centre = None
    if shadows:
        centre = (centre_labels, _shadow_map(*centre_cast, items, view, sun_vector))
    offsets = (np.arange(antialias) + 0.5) / antialias - 0.5
    light = np.zeros(size)
    for dy in offsets:
        for dx in offsets:
            sample = centre_cast if antialias == 1 else raycast.cast(items, view, (dx, dy))
            light += _light(*sample, items, textures, view, sun_vector, centre)
    image = np.rint(255 * np.clip(light / antialias**2, 0, 1) ** (1 / GAMMA)).astype(np.uint8)

    names = ["sky"]
    for item in layout.items:
        if item.surface not in names:
            names.append(item.surface)
    item_surface = np.asarray([0, *[names.index(item.surface) for item in items]], np.int32)
    obstacle = np.asarray([False, *[item.obstacle for item in items]])
    surfaces = item_surface[centre_labels]
    truth = street_contour(surfaces, centre_cast[1], contour)
    parts = _part_pixels(truth, layout.parts, view)
    _, t, rays = centre_cast
    points = np.where(
        np.isfinite(t)[..., None], camera.centre + np.nan_to_num(t)[..., None] * rays, np.nan
    )
    walkable = np.asarray([False, *[not item.obstacle and _horizontal(item) for item in items]])
    return StreetScene(
        shape=shape,
        image=image,
        mask=obstacle[centre_labels],
        contour=truth,
        geometry=None,
        params={
            **used,
            "camera": {f: getattr(camera, f) for f in CAMERA_FIELDS},
            "texture": texture,
            "sun": [elevation, azimuth],
            "shadows": shadows,
            "antialias": antialias,
            "contour": contour,
            "rolling_shutter": skew,
            "seed": seed,
        },
        parts=types.MappingProxyType(parts),
        ground=walkable[centre_labels],
        surfaces=surfaces,
        surface_names=tuple(names),
        points=points,
    )


def _horizontal(item) -> bool:
    return not isinstance(item, Cylinder) and abs(float(item.normal[2])) == 1.0
