"""The checks of a street scene's arguments: the obstacle's own parameters and the options.

:func:`check_obstacle_params` checks an obstacle's parameters against their declared
ranges (:data:`synthetic.obstacles.OBSTACLES`), :data:`OPTIONS` the options of
:func:`synthetic.street.make_street` (camera, texture, sun, shadows, antialias, rolling
shutter); :func:`check_street_params` runs both without rendering.
"""

from __future__ import annotations

import types

from bench_common.checks import is_finite_real
from bench_common.naming import unknown_name_error

from ..obstacles import OBSTACLES, Obstacle
from ..pinhole import Camera

__all__ = ["CAMERA_FIELDS", "MAX_SKEW", "OPTIONS", "check_obstacle_params", "check_street_params"]

#: The fields of a camera as ``params["camera"]`` records them.
CAMERA_FIELDS = ("height", "pitch", "hfov", "x", "y", "roll")
#: Largest rolling-shutter skew, in pixels.
MAX_SKEW = 200.0


def check_obstacle_params(shape: str, spec: Obstacle, given: dict) -> dict:
    """Every parameter of obstacle ``spec``: the given value, else its default, each in its
    declared range (an int for an integer default, else a float)."""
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


#: The checks of :func:`synthetic.street.make_street`'s options besides the obstacle's own
#: parameters (and ``size``, ``seed`` and ``contour``), by name: each returns the value
#: checked (a :class:`~synthetic.pinhole.Camera` for ``camera``).
OPTIONS = types.MappingProxyType(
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
    and :func:`synthetic.street.make_street`'s options (``camera``, ``texture``, ``sun``,
    ``shadows``, ``antialias``, ``rolling_shutter``).

    Raises
    ------
    ValueError
        The messages of :func:`synthetic.street.make_street`.
    """
    if not isinstance(shape, str) or shape not in OBSTACLES:
        raise unknown_name_error("shape", shape, OBSTACLES)
    check_obstacle_params(
        shape, OBSTACLES[shape], {k: v for k, v in given.items() if k not in OPTIONS}
    )
    for name, value in given.items():
        if name in OPTIONS:
            OPTIONS[name](value)
