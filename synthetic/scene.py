"""``make_scene``: a synthetic image with its exact mask, contour and geometry."""

from __future__ import annotations

import types
from dataclasses import dataclass, field

import numpy as np

import bench_common.checks
from bench_common.checks import is_integer
from bench_common.naming import unknown_name_error

from .checks import check_seed
from .obstacles import OBSTACLES
from .raster import CONTOURS, contour_map, one_sided_contour_map, render
from .shapes import SHAPES, build_shape, check_shape_params

__all__ = [
    "MIN_SIZE",
    "SCENES",
    "Scene",
    "check_scene_params",
    "check_size",
    "make_scene",
    "one_sided_contour",
]

#: Every scene generator by name, with its description: the flat shapes of
#: :data:`synthetic.SHAPES` and the obstacles in perspective of
#: :data:`synthetic.obstacles.OBSTACLES` (read-only).
SCENES = types.MappingProxyType(
    {
        **{name: spec.description for name, spec in SHAPES.items()},
        **{name: spec.description for name, spec in OBSTACLES.items()},
    }
)

#: Smallest image side a scene is made for.
MIN_SIZE = 8


@dataclass(frozen=True, eq=False)
class Scene:
    """A rendered scene and its ground truth. Arrays are read-only.

    Attributes
    ----------
    shape : str
        Generator name, e.g. ``"circle"``.
    image : ndarray of uint8, shape (H, W)
        The gray image (degraded if ``degradations`` is not empty).
    mask : ndarray of bool, shape (H, W)
        Pixels whose centre lies in the object (any region).
    contour : ndarray of bool, shape (H, W)
        The ground-truth contour under ``params["contour"]`` (:data:`synthetic.CONTOURS`);
        by default object pixels with a 4-neighbour in another region, the ground or off
        the image.
    geometry : dict
        The analytic shape: ``{"kind": "polygon", "vertices": [(x, y), ...]}``,
        ``{"kind": "circle", "center": (x, y), "radius": r}`` or, for multi-region
        scenes, ``{"kind": "polygons", "polygons": [[(x, y), ...], ...],
        "intensities": [g, ...]}`` in paint order (later polygons cover earlier ones).
    params : dict
        Every parameter used, drawn or given, and the ``seed``; JSON-serialisable.
        ``make_scene(shape, size=scene.size, **scene.params)`` rebuilds the clean scene.
    degradations : tuple of (str, float)
        The degradations applied to ``image``, in order (empty for a clean scene).
    degradation_seed : int or None
        The seed of :func:`synthetic.apply_degradations`, None for a clean scene.
    """

    shape: str
    image: np.ndarray = field(repr=False)
    mask: np.ndarray = field(repr=False)
    contour: np.ndarray = field(repr=False)
    geometry: dict
    params: dict
    degradations: tuple = field(default=())
    degradation_seed: int | None = None

    def __post_init__(self):
        for name in ("image", "mask", "contour"):
            array = np.array(getattr(self, name))  # a private copy, then frozen
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def size(self) -> tuple[int, int]:
        """``(height, width)`` of the image."""
        return tuple(int(n) for n in self.image.shape)


MAX_ANTIALIAS = 16


# 8192 x 8192: the image, mask, contour and label maps then take about 1 GB; beyond,
# a scene would fail with MemoryError partway through instead of a clear error.
MAX_PIXELS = 2**26


def check_size(size) -> tuple[int, int]:
    """A scene's ``size`` as ``(height, width)``: two integers >= :data:`MIN_SIZE`, at
    most :data:`MAX_PIXELS` pixels.

    Raises
    ------
    ValueError
        For any other value, naming it.
    """
    return bench_common.checks.check_size(size, minimum=MIN_SIZE, max_pixels=MAX_PIXELS)


def _check_options(size, seed, antialias, contour) -> tuple:
    """A flat scene's ``size``, ``seed``, ``antialias`` and ``contour``, checked."""
    size = check_size(size)
    seed = check_seed(seed)
    # More samples than MAX_ANTIALIAS per axis change a gray level by well under one
    # step, and the supersampled canvas grows with its square: a typo like 10**6 would
    # exhaust memory instead of failing.
    antialias = 1 if antialias is None else antialias
    if not is_integer(antialias) or not 1 <= antialias <= MAX_ANTIALIAS:
        raise ValueError(
            f"Invalid antialias. Should be an integer in [1, {MAX_ANTIALIAS}]. Got: {antialias!r}"
        )
    if not isinstance(contour, str) or contour not in CONTOURS:
        raise unknown_name_error("contour", contour, CONTOURS)
    return size, seed, int(antialias), contour


def check_scene_params(
    shape, *, size=(256, 256), seed=0, antialias=None, contour="inner4", **params
) -> None:
    """Check the arguments of :func:`make_scene` without building or rendering the scene.

    Every parameter is checked against its declared range (the flat shapes'
    :data:`synthetic.shapes.BOUNDS`, the obstacles' :data:`synthetic.obstacles.OBSTACLES`,
    the street options of :func:`synthetic.street.check_street_params`), and the gray
    levels of adjacent regions must differ. What depends on the values the seed draws is
    checked by :func:`make_scene` only: a staircase's steps per pixel of its height, a
    door's frame against its size, and a shape that shows no edge.

    Raises
    ------
    ValueError
        The message :func:`make_scene` gives for the same argument.
    """
    if isinstance(shape, str) and shape in OBSTACLES:
        from .street import check_street_params  # street builds on Scene: not above

        check_size(size)
        check_seed(seed)
        if not isinstance(contour, str) or contour not in CONTOURS:
            raise unknown_name_error("contour", contour, CONTOURS)
        given = params if antialias is None else {**params, "antialias": antialias}
        check_street_params(shape, given)
        return
    if not isinstance(shape, str) or shape not in SHAPES:
        raise unknown_name_error("shape", shape, SCENES)
    size = _check_options(size, seed, antialias, contour)[0]
    check_shape_params(shape, params, size)


def make_scene(
    shape, *, size=(256, 256), seed=0, antialias=None, contour="inner4", **params
) -> Scene:
    """Render a synthetic scene with exact ground truth.

    Parameters
    ----------
    shape : str
        A key of :data:`SCENES`. A flat shape (``"rectangle"``, ``"triangle"``,
        ``"circle"``, ``"staircase"``, ``"door"``; ``synthetic.SHAPES[shape].params``
        lists its parameters) gives a :class:`Scene`; an obstacle in perspective
        (``"stairs_up"``, ``"stairs_down"``, ``"curb"``, ``"pole"``, ``"bollard"``,
        ``"wall_door"``... see :data:`synthetic.obstacles.OBSTACLES`) is rendered by
        :func:`synthetic.street.make_street`, which takes ``camera``, ``texture``,
        ``sun``, ``shadows`` and ``rolling_shutter`` too, and gives a
        :class:`synthetic.street.StreetScene` with the obstacle's critical parts.
    size : (int, int), optional
        ``(height, width)`` of the image, each at least 8.
    seed : int, optional
        Seed of ``np.random.default_rng``, which draws every parameter not given.
    antialias : int, optional
        Samples per axis for supersampled anti-aliasing of ``image``, in [1, 16]. By
        default 1 (none) for a flat shape and :data:`synthetic.street.ANTIALIAS` for an
        obstacle, the same as
        :func:`synthetic.street.make_street` and :func:`synthetic.walk.make_sequence`.
        ``mask`` and ``contour`` do not depend on it.
    contour : {"inner4", "perim8", "outer", "band2"}, optional
        The ground-truth contour definition (:func:`synthetic.raster.contour_map`):
        ``"inner4"``, the default, is described in Notes; ``"perim8"`` counts
        8-neighbours instead (MATLAB ``bwperim(mask, 8)``), ``"outer"`` marks the pixels
        across the boundary from the region instead, and ``"band2"`` both sides.
    **params
        Shape parameters (position, size, rotation, gray levels); see Notes.

    Returns
    -------
    Scene

    Notes
    -----
    Coordinates are ``(x, y)`` = (column, row) with pixel centres at integers. A pixel
    is in a region iff its centre is inside the analytic region or on its boundary
    (see :mod:`synthetic.raster`); overlapping regions go to the later one. ``mask`` is
    the union of the regions. The default ``contour`` (``"inner4"``) is the set of pixels
    of each region having a 4-neighbour in a different region, the ground, or outside the
    image; with a single region, the mask pixels with a 4-neighbour outside the mask or on
    the image border.
    In two-tone scenes both sides of an internal edge (tread/riser, frame/leaf) are
    contour pixels, while against the ground only the object side is.

    Defaults: ground 50, object 200 (contrast 150); risers and door frames 120.
    Adjacent regions must differ in gray level, so every contour pixel lies on a step.
    Drawn shapes lie inside ``[1, W - 2] x [1, H - 2]``; drawn rotations are uniform
    in ``[0, 90)`` degrees for rectangles and ``[0, 120)`` for triangles. Given
    geometry may cross the image border, but the centre ``(cx, cy)`` must lie in
    ``[0, W - 1] x [0, H - 1]``, sizes in ``(0, 10**6]`` pixels, and the scene must show an
    edge: a shape covering no pixel centre (an empty contour, which every metric would
    score as perfect for a detector that finds nothing) or the whole image is refused
    with a ValueError naming the geometry.

    Examples
    --------
    >>> scene = make_scene("circle", size=(64, 64), seed=1)
    >>> scene.image.dtype, scene.mask.shape
    (dtype('uint8'), (64, 64))
    >>> again = make_scene("circle", size=scene.size, **scene.params)
    >>> bool((again.image == scene.image).all())
    True
    """
    if isinstance(shape, str) and shape in OBSTACLES:
        from .street import ANTIALIAS, make_street  # street builds on Scene: not above

        antialias = ANTIALIAS if antialias is None else antialias
        return make_street(
            shape, size=size, seed=seed, antialias=antialias, contour=contour, **params
        )
    if not isinstance(shape, str) or shape not in SHAPES:
        raise unknown_name_error("shape", shape, SCENES)
    size, seed, antialias, contour = _check_options(size, seed, antialias, contour)
    built, used, labels = build_shape(shape, size, np.random.default_rng(seed), params)
    image = render(
        built.regions, built.intensities, built.background, size, antialias=int(antialias)
    )
    return Scene(
        shape=shape,
        image=image,
        mask=labels > 0,
        contour=contour_map(labels, contour),
        geometry=built.geometry,
        params={**used, "antialias": int(antialias), "contour": contour, "seed": seed},
    )


def one_sided_contour(shape, *, size=(256, 256), seed=0, **params) -> np.ndarray:
    """The default contour of a flat scene with each internal boundary marked on one side.

    The ``"inner4"`` ground truth of ``make_scene(shape, size=size, seed=seed, **params)``
    marks both sides of every boundary between two regions (tread and riser, frame and
    leaf); this marks only the later-painted region's side
    (:func:`synthetic.raster.one_sided_contour_map`). Scored against that truth it is
    what a 1-px detector finding every step on one side gets: its recall is the cap such
    a detector meets under one-to-one matching.

    Parameters
    ----------
    shape : str
        A flat shape of :data:`synthetic.SHAPES`.
    size, seed, **params
        As :func:`make_scene`.

    Returns
    -------
    ndarray of bool, shape (H, W)
    """
    if not isinstance(shape, str) or shape not in SHAPES:
        raise unknown_name_error("shape", shape, SHAPES)
    _, _, labels = build_shape(
        shape, check_size(size), np.random.default_rng(check_seed(seed)), params
    )
    return one_sided_contour_map(labels)
