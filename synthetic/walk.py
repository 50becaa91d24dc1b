"""Walking sequences: a chest camera approaching an obstacle, frame by frame, with exact truth.

The camera moves forward at ``speed`` and sways as a walk makes it: the chest bobs up
and down once per step and sways left and right once per stride (two steps), and the
camera rolls with the sway. Each frame is a :func:`synthetic.street.make_street` scene
seen from that frame's camera, with the same textures in every frame (one seed), so what
changes between frames is what the motion explains.

The gait figures are typical of an adult walking at 1.4 m/s: about 1.9 steps per second,
a vertical excursion of the trunk of about 4 cm peak to peak and a lateral one of about
4 cm.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, replace

import numpy as np

from bench_common.checks import is_finite_real
from bench_common.naming import unknown_name_error

from .obstacles import OBSTACLES
from .pinhole import Camera
from .scene import check_scene_params
from .street import StreetScene, make_street

__all__ = [
    "Gait",
    "check_sequence_params",
    "distance_ahead",
    "iter_sequence",
    "make_sequence",
    "motion",
    "walking_cameras",
]


@dataclass(frozen=True)
class Gait:
    """How a walk moves a chest-worn camera.

    Parameters
    ----------
    speed : float
        Forward speed, m/s.
    cadence : float
        Steps per second.
    bob : float
        Vertical amplitude (half the peak-to-peak excursion), metres.
    sway : float
        Lateral amplitude, metres.
    roll : float
        Roll amplitude, degrees.
    """

    speed: float = 1.4
    cadence: float = 1.9
    bob: float = 0.02
    sway: float = 0.02
    roll: float = 1.5

    def __post_init__(self):
        for name, low, high in (
            ("speed", 0.0, 5.0),
            ("cadence", 0.1, 5.0),
            ("bob", 0.0, 0.2),
            ("sway", 0.0, 0.3),
            ("roll", 0.0, 20.0),
        ):
            value = getattr(self, name)
            if not (is_finite_real(value) and low <= value <= high):
                raise ValueError(
                    f"Invalid gait {name}. Should be a number in [{low}, {high}]. Got: {value!r}"
                )


def walking_cameras(frames, *, fps=30.0, gait=None, start=None) -> list[Camera]:
    """The camera of each frame of a walk straight ahead (along +Y).

    Parameters
    ----------
    frames : int
        Number of frames, >= 1.
    fps : float, optional
        Frames per second.
    gait : Gait, optional
        The walk (default :class:`Gait()`).
    start : synthetic.pinhole.Camera, optional
        The camera of frame 0 (its pose is the walk's mean pose; default ``Camera()``).

    Returns
    -------
    list of Camera
        Frame ``k`` is at time ``k / fps``: ``y = start.y + speed * t``,
        ``height = start.height + bob * sin(2 pi cadence t)``,
        ``x = start.x + sway * sin(pi cadence t)`` and
        ``roll = start.roll + roll * sin(pi cadence t)``.

    Examples
    --------
    >>> cameras = walking_cameras(31, fps=30)
    >>> round(cameras[-1].y - cameras[0].y, 6)  # one second at 1.4 m/s
    1.4
    """
    if not (isinstance(frames, int | np.integer) and not isinstance(frames, bool) and frames >= 1):
        raise ValueError(f"Invalid frames. Should be an integer >= 1. Got: {frames!r}")
    if not (is_finite_real(fps) and 1.0 <= fps <= 1000.0):
        raise ValueError(f"Invalid fps. Should be a number in [1, 1000]. Got: {fps!r}")
    gait = Gait() if gait is None else gait
    start = Camera() if start is None else start
    if not isinstance(gait, Gait):
        raise ValueError(f"Invalid gait. Should be a synthetic.walk.Gait. Got: {gait!r}")
    if not isinstance(start, Camera):
        raise ValueError(f"Invalid start. Should be a synthetic.pinhole.Camera. Got: {start!r}")
    end = start.y + gait.speed * (int(frames) - 1) / fps
    try:  # the last position first: it grows with frames, past the camera's range
        replace(start, y=end)
    except ValueError:
        raise ValueError(
            f"Invalid frames. {frames} frames at {fps} fps end the walk at y = {end:g} m, "
            f"outside the camera's range (synthetic.pinhole.Camera's y). Got: {frames!r}"
        ) from None
    cameras = []
    for k in range(int(frames)):
        t = k / fps
        step, stride = (
            math.sin(2 * math.pi * gait.cadence * t),
            math.sin(math.pi * gait.cadence * t),
        )
        cameras.append(
            replace(
                start,
                y=start.y + gait.speed * t,
                height=start.height + gait.bob * step,
                x=start.x + gait.sway * stride,
                roll=start.roll + gait.roll * stride,
            )
        )
    return cameras


def make_sequence(shape, *, frames, fps=30.0, gait=None, start=None, **scene) -> list[StreetScene]:
    """Render a walk towards an obstacle: one :class:`~synthetic.street.StreetScene` per frame.

    Parameters
    ----------
    shape : str
        A key of :data:`synthetic.obstacles.OBSTACLES`.
    frames, fps, gait, start
        As for :func:`walking_cameras`.
    **scene
        Passed to :func:`synthetic.street.make_street` for every frame (size, texture,
        sun, shadows, antialias, contour, seed and the obstacle's parameters). The
        obstacle stays where it is: its ``distance`` is from the world's origin, where the
        default ``start`` camera stands.

    Returns
    -------
    list of StreetScene
        Frame ``k`` at time ``k / fps``; its camera is ``params["camera"]`` and
        :func:`distance_ahead` gives its distance to the obstacle.

    Raises
    ------
    ValueError
        For bad arguments, or a walk that would reach the obstacle (the camera's last
        position must stay at least 0.5 m before its front).
    """
    return list(iter_sequence(shape, frames=frames, fps=fps, gait=gait, start=start, **scene))


def iter_sequence(shape, *, frames, fps=30.0, gait=None, start=None, **scene) -> Iterator:
    """The frames of :func:`make_sequence`, rendered one at a time as they are asked for.

    The arguments are checked at once (the same errors as :func:`make_sequence`); a frame is
    rendered only when the iterator reaches it, so a consumer that keeps no frame holds one
    in memory whatever ``frames`` is.

    Parameters
    ----------
    shape, frames, fps, gait, start, **scene
        As for :func:`make_sequence`.

    Yields
    ------
    StreetScene
        The frames of ``make_sequence(shape, frames=frames, ...)``, in order.

    Raises
    ------
    ValueError
        At the call, as :func:`make_sequence` for the same argument.

    Examples
    --------
    >>> frames = iter_sequence("pole", frames=3, size=(24, 32), antialias=1)
    >>> [round(f.params["camera"]["y"], 3) for f in frames]
    [0.0, 0.047, 0.093]
    """
    cameras = _walk(shape, frames, fps, gait, start, scene)
    return (make_street(shape, camera=camera, **scene) for camera in cameras)


def check_sequence_params(shape, *, frames, fps=30.0, gait=None, start=None, **scene) -> None:
    """Check the arguments of :func:`make_sequence` without rendering a frame: the walk,
    that it stops short of the obstacle, and the scene's parameters
    (:func:`synthetic.check_scene_params`).

    Raises
    ------
    ValueError
        The message :func:`make_sequence` gives for the same argument.
    """
    _walk(shape, frames, fps, gait, start, scene)
    check_scene_params(shape, **scene)


def _walk(shape, frames, fps, gait, start, scene: dict) -> list[Camera]:
    """The cameras of a walk towards ``shape``, checked (:func:`make_sequence`)."""
    if "camera" in scene:
        raise ValueError("Invalid camera. A sequence moves its own camera: give start= instead.")
    cameras = walking_cameras(frames, fps=fps, gait=gait, start=start)
    if not isinstance(shape, str) or shape not in OBSTACLES:
        raise unknown_name_error("shape", shape, OBSTACLES)
    distance = scene.get("distance", OBSTACLES[shape].params["distance"][0])
    if is_finite_real(distance) and distance - cameras[-1].y < 0.5:
        raise ValueError(
            f"Invalid frames for shape {shape!r}: {frames} frames at {fps} fps end "
            f"{distance - cameras[-1].y:.2f} m before the obstacle, closer than 0.5 m. "
            f"Got: {frames!r}"
        )
    return cameras


def distance_ahead(frame: StreetScene) -> float:
    """Metres from a frame's camera to the obstacle's front (along the walk)."""
    return float(frame.params["distance"]) - float(frame.params["camera"]["y"])


def motion(previous: StreetScene, camera: Camera) -> np.ndarray:
    """Where each pixel of ``previous`` is seen by ``camera``: ``(x, y)`` per pixel, NaN for
    the sky and for points behind the camera.

    Parameters
    ----------
    previous : StreetScene
        A frame, with its world points.
    camera : Camera
        The next frame's camera.

    Returns
    -------
    ndarray of float64, shape (H, W, 2)
    """
    size = previous.image.shape
    points = previous.points.reshape(-1, 3)
    out = np.full((len(points), 2), np.nan)
    known = np.isfinite(points).all(axis=1) & (camera.depth(np.nan_to_num(points)) > 0)
    out[known] = camera.project(points[known], size)
    return out.reshape(*size, 2)
