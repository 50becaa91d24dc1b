"""The image of a street scene: sun and sky light, shadows, supersampling and gamma.

The image is rendered in linear light: reflectance (:mod:`synthetic.materials`) times a
Lambert shading by a sun and the sky, ``AMBIENT * (1 + n_z) / 2 + DIRECT * max(0, n . sun)``
for a surface of unit normal ``n`` (``n_z`` its up component: a horizontal surface sees
the whole sky dome, a vertical one half of it; the light the ground reflects back is left
out) with the direct part removed in shadows, averaged over ``antialias**2`` samples per
pixel (:data:`ANTIALIAS` by default) and encoded with the display gamma of
:mod:`synthetic.sensor`.
"""

from __future__ import annotations

import math

import numpy as np

from .. import raycast
from ..sensor import GAMMA

__all__ = ["AMBIENT", "ANTIALIAS", "DIRECT", "SKY", "WHITE", "render_image"]

#: Share of the light that comes from the sky on a horizontal surface, shadows included; a
#: surface of unit normal ``n`` sees ``(1 + n_z) / 2`` of the sky dome, so of this light.
AMBIENT = 0.4
#: Share that comes straight from the sun.
DIRECT = 0.6
#: Reflectance that is rendered white when fully lit.
WHITE = 0.9
#: Linear brightness of the sky (pixels that meet no surface).
SKY = 1.0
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


def render_image(items, textures, view, centre_cast, *, sun, shadows, antialias) -> np.ndarray:
    """The 8-bit image of a scene's surfaces.

    Parameters
    ----------
    items : sequence
        The scene's surfaces (:attr:`synthetic.obstacles.Layout.items`).
    textures : sequence of callable
        Each item's reflectance at surface coordinates.
    view : synthetic.raycast.View
        The cameras of the exposure.
    centre_cast : tuple
        :func:`synthetic.raycast.cast` at the pixel centres (labels, distances, rays).
    sun : (float, float)
        Elevation and azimuth of the sun, degrees (checked).
    shadows : bool
        Whether surfaces out of the sun's line of sight get the sky's light only.
    antialias : int
        Samples per axis and pixel.

    Returns
    -------
    ndarray of uint8, shape (H, W)
    """
    sun_vector = _sun(*sun)
    centre = None
    if shadows:
        centre = (centre_cast[0], _shadow_map(*centre_cast, items, view, sun_vector))
    offsets = (np.arange(antialias) + 0.5) / antialias - 0.5
    light = np.zeros(view.size)
    for dy in offsets:
        for dx in offsets:
            sample = centre_cast if antialias == 1 else raycast.cast(items, view, (dx, dy))
            light += _light(*sample, items, textures, view, sun_vector, centre)
    return np.rint(255 * np.clip(light / antialias**2, 0, 1) ** (1 / GAMMA)).astype(np.uint8)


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
