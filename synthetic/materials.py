"""Procedural surface textures of a street: asphalt, concrete, brick, paint and metal.

A texture is a reflectance (albedo, in [0, 1]) as a function of coordinates ``(s, t)`` in
metres on a surface. Its random parts are periodic lattices drawn once per surface from the
scene's :class:`numpy.random.Generator` and read with bilinear interpolation, so a surface
looks the same from every viewpoint and every frame of a sequence. Texture edges (joints,
mortar, aggregate) are not object contours: they are the distractors of a real street.

The mean reflectances are plausible values inside the ranges of urban-albedo tables:
fresh to aged asphalt 0.05-0.20, concrete 0.25-0.40, red brick 0.20-0.40. ``strength``
scales every texture's contrast: 0 gives uniform surfaces, 1 the stated textures.
"""

from __future__ import annotations

import types
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

__all__ = ["MATERIALS", "NOSING_REFLECTANCE", "Material", "Texture", "with_strip"]

_PERIOD = 128  # lattice cells per side; two octaves of unrelated cell sizes hide the period


class _Lattice:
    """Value noise in [-1, 1] with cells of ``cell`` metres, periodic over the lattice."""

    def __init__(self, rng: np.random.Generator, cell: float):
        self.values = rng.random((_PERIOD, _PERIOD)) * 2 - 1
        self.cell = cell

    def __call__(self, s, t):
        coords = np.stack([np.ravel(t) / self.cell, np.ravel(s) / self.cell])
        out = ndimage.map_coordinates(self.values, coords, order=1, mode="grid-wrap")
        return out.reshape(np.shape(s))


@dataclass(frozen=True)
class Material:
    """A surface kind: its mean reflectance, what it looks like and its texture builder."""

    name: str
    reflectance: float
    description: str
    build: Callable  # (rng, strength) -> Texture


class Texture:
    """The reflectance of one surface at ``(s, t)`` metres: ``texture(s, t) -> ndarray``."""

    def __init__(self, function):
        self._function = function

    def __call__(self, s, t) -> np.ndarray:
        return np.clip(self._function(np.asarray(s, float), np.asarray(t, float)), 0.005, 1.0)


def _asphalt(rng, strength):
    grain, patches = _Lattice(rng, 0.015), _Lattice(rng, 0.23)
    base = MATERIALS["asphalt"].reflectance
    return Texture(lambda s, t: base * (1 + strength * (0.25 * grain(s, t) + 0.12 * patches(s, t))))


def _joint(coordinate, spacing, width):
    """Whether ``coordinate`` lies in a joint ``width`` wide every ``spacing`` metres."""
    return np.mod(coordinate + width / 2, spacing) < width


def _concrete(rng, strength):
    fine, broad = _Lattice(rng, 0.03), _Lattice(rng, 0.41)
    base = MATERIALS["concrete"].reflectance
    darken = 1 - 0.4 * min(strength, 1.0)  # slab joints, 1 cm wide every 1.2 m

    def texture(s, t):
        value = base * (1 + strength * (0.05 * fine(s, t) + 0.07 * broad(s, t)))
        joints = _joint(s, 1.2, 0.01) | _joint(t, 1.2, 0.01)
        return np.where(joints, value * darken, value)

    return Texture(texture)


#: Brick (215 x 65 mm) and mortar joint (10 mm) sizes of a running bond.
BRICK = (0.215, 0.065)
MORTAR = 0.010


def _brick(rng, strength):
    shades = rng.random((_PERIOD, _PERIOD)) * 2 - 1  # one reflectance per brick
    base = MATERIALS["brick"].reflectance
    pitch_s, pitch_t = BRICK[0] + MORTAR, BRICK[1] + MORTAR

    def texture(s, t):
        row = np.floor(t / pitch_t).astype(np.int64)
        shifted = s + (row % 2) * pitch_s / 2  # each course offset by half a brick
        col = np.floor(shifted / pitch_s).astype(np.int64)
        mortar = (np.mod(t, pitch_t) < MORTAR) | (np.mod(shifted, pitch_s) < MORTAR)
        brick = base * (1 + 0.15 * strength * shades[row % _PERIOD, col % _PERIOD])
        return np.where(mortar, base * (1 + 0.6 * strength), brick)

    return Texture(texture)


#: Reflectance of a stair's contrasting nosing strip (an aluminium or painted anti-slip
#: insert): 30 points of light-reflectance value above concrete's 0.35, the least
#: difference that UK guidance (Approved Document M; BS 8300's visual contrast) counts as
#: a visual contrast.
NOSING_REFLECTANCE = 0.65


def with_strip(texture: Texture, band: tuple[float, float]) -> Texture:
    """``texture`` with a uniform nosing strip where the surface's ``t`` lies in ``band``.

    Parameters
    ----------
    texture : Texture
        The surface's own texture.
    band : (float, float)
        ``(t0, t1)``, in metres of the surface's ``t`` coordinate, both ends included.

    Returns
    -------
    Texture
        :data:`NOSING_REFLECTANCE` inside the band, ``texture`` elsewhere. It draws
        nothing at random, so the other surfaces' textures stay as they were.

    Examples
    --------
    >>> plain = Texture(lambda s, t: np.full(np.shape(s), 0.35))
    >>> striped = with_strip(plain, (0.0, 0.05))
    >>> striped(np.zeros(3), np.array([0.01, 0.05, 0.2])).tolist()
    [0.65, 0.65, 0.35]
    """
    t0, t1 = band
    return Texture(lambda s, t: np.where((t >= t0) & (t <= t1), NOSING_REFLECTANCE, texture(s, t)))


def _smooth(name, amplitude, cell):
    def build(rng, strength):
        noise = _Lattice(rng, cell)
        base = MATERIALS[name].reflectance
        return Texture(lambda s, t: base * (1 + amplitude * strength * noise(s, t)))

    return build


#: Every material by name (read-only).
MATERIALS = types.MappingProxyType(
    {
        m.name: m
        for m in [
            Material(
                "asphalt", 0.12, "aged asphalt: fine aggregate grain and wider patches", _asphalt
            ),
            Material(
                "concrete", 0.35, "concrete slabs: mottled, 1 cm joints every 1.2 m", _concrete
            ),
            Material("brick", 0.25, "red brick in running bond, light mortar joints", _brick),
            Material(
                "paint", 0.60, "painted wood or metal: a faint mottle", _smooth("paint", 0.02, 0.05)
            ),
            Material(
                "metal", 0.45, "galvanised steel: a faint mottle", _smooth("metal", 0.03, 0.02)
            ),
        ]
    }
)
