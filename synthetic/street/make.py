"""Render an obstacle scene: :func:`make_street` and the :class:`StreetScene` it returns.

:func:`make_street` checks its arguments (:mod:`synthetic.street.checks`), lays the
obstacle out (:data:`synthetic.obstacles.OBSTACLES`), casts each pixel centre's ray
(:func:`synthetic.raycast.cast`), renders the image (:mod:`synthetic.street.lighting`) and
derives the ground truth from the surfaces the centres show
(:mod:`synthetic.street.contour`).
"""

from __future__ import annotations

import types
from dataclasses import dataclass, field

import numpy as np

from bench_common.naming import unknown_name_error

from .. import raycast
from ..checks import check_seed
from ..materials import MATERIALS, with_strip
from ..obstacles import OBSTACLES, Cylinder, Face
from ..raster import CONTOURS
from ..scene import Scene, check_size
from .checks import CAMERA_FIELDS, OPTIONS, check_obstacle_params
from .contour import part_pixels, street_contour
from .lighting import ANTIALIAS, render_image

__all__ = ["StreetScene", "make_street"]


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
    used = check_obstacle_params(shape, spec, params)
    camera = OPTIONS["camera"](camera)
    size = check_size(size)
    texture = OPTIONS["texture"](texture)
    elevation, azimuth = OPTIONS["sun"](sun)
    shadows = OPTIONS["shadows"](shadows)
    antialias = OPTIONS["antialias"](antialias)
    if not isinstance(contour, str) or contour not in CONTOURS:
        raise unknown_name_error("contour", contour, CONTOURS)
    seed = check_seed(seed)
    skew = OPTIONS["rolling_shutter"](rolling_shutter)

    layout = spec.build(used, camera)
    items = layout.items
    rng = np.random.default_rng(seed)
    textures = [MATERIALS[item.material].build(rng, texture) for item in items]
    textures = [
        with_strip(tex, item.strip) if isinstance(item, Face) and item.strip else tex
        for tex, item in zip(textures, items, strict=True)
    ]
    view = raycast.View(camera, size, sweep=skew / camera.focal(size[1]))
    centre_cast = raycast.cast(items, view, (0.0, 0.0))
    centre_labels = centre_cast[0]
    image = render_image(
        items,
        textures,
        view,
        centre_cast,
        sun=(elevation, azimuth),
        shadows=shadows,
        antialias=antialias,
    )

    names = ["sky"]
    for item in layout.items:
        if item.surface not in names:
            names.append(item.surface)
    item_surface = np.asarray([0, *[names.index(item.surface) for item in items]], np.int32)
    obstacle = np.asarray([False, *[item.obstacle for item in items]])
    surfaces = item_surface[centre_labels]
    truth = street_contour(surfaces, centre_cast[1], contour)
    parts = part_pixels(truth, layout.parts, view)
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
