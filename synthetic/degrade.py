"""Seeded, composable image degradations for robustness curves.

Each degradation maps a clean uint8 gray image and a level to a degraded uint8 image
(rounded to the nearest gray level and clipped to [0, 255]); level 0 returns an
unchanged copy. A kind may also take named options (:attr:`Degradation.options`, e.g.
the ``angle`` of ``motion_blur``), checked by :func:`check_options`.
:func:`apply_degradations` composes several, each drawing from its own child of
``np.random.SeedSequence(seed)``, so adding a step leaves earlier ones alone.
"""

from __future__ import annotations

import types
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import cv2
import numpy as np

from bench_common.checks import is_finite_real
from bench_common.naming import unknown_name_error

from . import sensor
from .checks import check_seed

__all__ = [
    "DEGRADATIONS",
    "Degradation",
    "DegradationOption",
    "apply_degradations",
    "check_level",
    "check_options",
    "check_steps",
    "degrade",
]


@dataclass(frozen=True)
class DegradationOption:
    """Spec of one named option of a degradation kind (:attr:`Degradation.options`).

    Attributes
    ----------
    name : str
        The keyword of :func:`degrade`, e.g. ``"angle"``.
    unit : str
        The unit of its values, for text and metadata, e.g. ``"degrees"``.
    default : float
        The value when the option is not given.
    minimum, maximum : float
        A valid value is a finite number from ``minimum`` to ``maximum``, ``maximum``
        included unless ``maximum_exclusive``.
    maximum_exclusive : bool
        Whether ``maximum`` itself is refused (the angle 180 is the angle 0).
    description : str
        What the option does, for text and metadata.
    """

    name: str
    unit: str
    default: float
    minimum: float
    maximum: float
    maximum_exclusive: bool
    description: str

    def admits(self, value) -> bool:
        """Whether ``value`` is a valid value of the option."""
        if not (is_finite_real(value) and value >= self.minimum):
            return False
        return value < self.maximum if self.maximum_exclusive else value <= self.maximum

    @property
    def range_text(self) -> str:
        """The valid values, ``"[0, 180)"`` or ``"[0, 1]"``."""
        return f"[{self.minimum:g}, {self.maximum:g}{')' if self.maximum_exclusive else ']'}"


@dataclass(frozen=True)
class Degradation:
    """Spec of one degradation kind.

    Attributes
    ----------
    name : str
        Its key in :data:`DEGRADATIONS`.
    unit : str
        The unit of its levels, for text and metadata.
    levels : tuple of float
        Default levels for a robustness curve, 0 first.
    description : str
        What it does, for text and metadata.
    maximum : float or None
        Largest valid level (included), None for no bound.
    integer : bool
        Whether levels must be integers.
    apply : callable
        ``(float image, level, rng, **options) -> float image``.
    option_specs : tuple of DegradationOption
        Its named options, most kinds take none; :attr:`options` by name.
    """

    name: str
    unit: str
    levels: tuple
    description: str
    maximum: float | None
    integer: bool
    apply: Callable
    option_specs: tuple = ()

    @property
    def options(self) -> Mapping:
        """Option name -> :class:`DegradationOption`, read-only."""
        return types.MappingProxyType({o.name: o for o in self.option_specs})


def _to_uint8(values: np.ndarray) -> np.ndarray:
    return np.clip(np.rint(values), 0, 255).astype(np.uint8)


def _gaussian_noise(image, sigma, rng):
    return image + rng.normal(0.0, sigma, size=image.shape)


def _salt_pepper(image, density, rng):
    hit = rng.random(image.shape) < density
    salt = rng.random(image.shape) < 0.5
    out = image.copy()
    out[hit] = np.where(salt[hit], 255.0, 0.0)
    return out


#: Largest blur sigma in pixels. OpenCV's kernel spans about 8 sigma, so time grows with
#: sigma and kernels of huge sigmas do not fit in memory (1e300). Sigma 100 flattens any
#: scene of the suite; it takes 0.04 s on 256 x 256 pixels and 211 s on 8192 x 8192 (one
#: core); sigma 1e5 took 110 s on 256 x 256.
MAX_BLUR = 100.0


#: Largest Gaussian noise sigma in gray levels: the whole 8-bit range, beyond which the
#: clipped image is salt and pepper at any sigma.
MAX_NOISE = 255.0


def _blur(image, sigma, rng):
    # Float input avoids OpenCV's fixed-point uint8 path; borders are mirrored
    # (BORDER_REFLECT_101), the kernel spans about 4 sigma each side.
    return cv2.GaussianBlur(
        image.astype(np.float32),
        (0, 0),
        sigmaX=sigma,
        sigmaY=sigma,
        borderType=cv2.BORDER_REFLECT_101,
    ).astype(np.float64)


def _illumination(image, amplitude, rng):
    h, w = image.shape
    y = np.linspace(0.0, 1.0, h) if h > 1 else np.full(1, 0.5)
    x = np.linspace(0.0, 1.0, w) if w > 1 else np.full(1, 0.5)
    # A diagonal ramp from -A/2 at the top-left to +A/2 at the bottom-right corner:
    # it tilts rows and columns alike and keeps the mean brightness.
    ramp = amplitude * ((y[:, None] + x[None, :]) / 2 - 0.5)
    return image + ramp


def _jpeg(image, level, rng):
    quality = 100 - int(level)
    ok, buffer = cv2.imencode(".jpg", image.astype(np.uint8), [cv2.IMWRITE_JPEG_QUALITY, quality])
    if not ok:  # pragma: no cover - OpenCV always encodes a valid uint8 image
        raise RuntimeError("OpenCV failed to encode JPEG")
    return cv2.imdecode(buffer, cv2.IMREAD_GRAYSCALE).astype(np.float64)


#: Every degradation by name (read-only).
DEGRADATIONS = types.MappingProxyType(
    {
        spec.name: spec
        for spec in [
            Degradation(
                "gaussian_noise",
                "gray levels (sigma)",
                (0, 5, 10, 20, 30, 40, 50),
                "Additive zero-mean Gaussian noise of standard deviation sigma.",
                MAX_NOISE,
                False,
                _gaussian_noise,
            ),
            Degradation(
                "salt_pepper",
                "fraction of pixels",
                (0, 0.01, 0.02, 0.05, 0.1, 0.2),
                "Each pixel independently set to 0 or 255 (equally likely) with this probability.",
                1.0,
                False,
                _salt_pepper,
            ),
            Degradation(
                "blur",
                "pixels (sigma)",
                (0, 0.5, 1, 1.5, 2, 3),
                "Gaussian blur (OpenCV) of standard deviation sigma, mirrored borders.",
                MAX_BLUR,
                False,
                _blur,
            ),
            Degradation(
                "illumination",
                "gray levels (amplitude)",
                (0, 25, 50, 100, 150, 200),
                "Linear ramp added from -A/2 at the top-left corner to +A/2 at the "
                "bottom-right, constant along anti-diagonals.",
                None,
                False,
                _illumination,
            ),
            Degradation(
                "jpeg",
                "100 - JPEG quality",
                (0, 50, 70, 80, 90, 95),
                "JPEG compression (OpenCV) at quality 100 - level.",
                99,
                True,
                _jpeg,
            ),
            # Body-camera degradations (synthetic.sensor): optics and sensor, in linear light.
            Degradation(
                "motion_blur_vertical",
                "pixels (streak length)",
                (0, 3, 5, 9, 15, 25),
                "Vertical motion blur from the bob of a walk: a box streak of this length, "
                "in linear light.",
                sensor.MAX_MOTION,
                False,
                sensor.motion_blur_vertical,
            ),
            Degradation(
                "motion_blur_horizontal",
                "pixels (streak length)",
                (0, 3, 5, 9, 15, 25),
                "Horizontal motion blur from the sway of a walk: a box streak of this length, "
                "in linear light.",
                sensor.MAX_MOTION,
                False,
                sensor.motion_blur_horizontal,
            ),
            Degradation(
                "motion_blur",
                "pixels (streak length)",
                (0, 3, 5, 9, 15, 25),
                "Motion blur along any direction (option angle): the exact line integral of "
                "a centred streak of this length over each pixel, in linear light.",
                sensor.MAX_MOTION,
                False,
                sensor.motion_blur,
                (
                    DegradationOption(
                        "angle",
                        "degrees",
                        0.0,
                        0.0,
                        180.0,
                        True,
                        "Direction of the streak, counter-clockwise as seen in the image: "
                        "0 horizontal, 90 vertical, 45 from bottom-left to top-right.",
                    ),
                ),
            ),
            Degradation(
                "defocus",
                "pixels (disk radius)",
                (0, 1, 2, 3, 5, 8),
                "Defocus: a uniform disk of this radius (area-weighted edges), in linear light.",
                sensor.MAX_DEFOCUS,
                False,
                sensor.defocus,
            ),
            Degradation(
                "low_light",
                f"EV below a {sensor.FULL_WELL:,.0f} e- exposure",
                (0, 4, 6, 8, 10, 12),
                f"Poisson photon noise at {sensor.FULL_WELL:,.0f} x 2^-level electrons at white "
                f"plus {sensor.READ_NOISE:g} e- Gaussian read noise, gain back to full scale, "
                f"gamma {sensor.GAMMA:g}, 8 bits.",
                24,
                False,
                sensor.low_light,
            ),
            Degradation(
                "over_exposure",
                "EV above a full exposure",
                (0, 0.5, 1, 1.5, 2, 3),
                "Linear light times 2^level, clipped at white (highlights burn out).",
                16,
                False,
                sensor.over_exposure,
            ),
            Degradation(
                "vignetting",
                "fraction of light lost at the corners (the renders have none)",
                (0, 0.2, 0.4, 0.6, 0.8),
                "Vignetting, cos^4 law, with the focal length that loses this fraction of light "
                "at the corner pixels; a bare lens at the street camera's 60 deg (4:3) loses "
                "0.57 by cos^4 alone.",
                0.99,
                False,
                sensor.vignetting,
            ),
        ]
    }
)


def _check_image(image) -> np.ndarray:
    if not isinstance(image, np.ndarray) or image.dtype != np.uint8 or image.ndim != 2:
        got = (
            f"dtype {image.dtype}, shape {image.shape}"
            if isinstance(image, np.ndarray)
            else type(image).__name__
        )
        raise ValueError(f"Invalid image. Should be a 2-D uint8 array. Got: {got}")
    return image


def check_level(kind, level) -> float:
    """``level`` as a float if it is a valid level of the degradation ``kind`` (its
    declared range, :data:`DEGRADATIONS`), else a ValueError naming the kind and the
    level; no image is degraded.

    Examples
    --------
    >>> check_level("jpeg", 50)
    50.0
    """
    if not isinstance(kind, str) or kind not in DEGRADATIONS:
        raise unknown_name_error("degradation", kind, DEGRADATIONS)
    return _check_level(DEGRADATIONS[kind], level)


def _check_level(spec: Degradation, level) -> float:
    ok = is_finite_real(level) and level >= 0
    ok = ok and (spec.maximum is None or level <= spec.maximum)
    ok = ok and (not spec.integer or float(level).is_integer())
    if not ok:
        kind = "an integer" if spec.integer else "a finite number"
        bound = f" and <= {spec.maximum}" if spec.maximum is not None else ""
        raise ValueError(
            f"Invalid level for {spec.name}. Should be {kind} >= 0{bound} ({spec.unit}). "
            f"Got: {level!r}"
        )
    return float(level)


def check_options(kind, options) -> dict:
    """``options`` of the degradation ``kind`` checked against its specs
    (:attr:`Degradation.options`), as plain floats (-0.0 as 0.0) with the defaults filled
    in; no image is degraded.

    Parameters
    ----------
    kind : str
        A key of :data:`DEGRADATIONS`.
    options : mapping of str to float
        Option name -> value; may be empty.

    Returns
    -------
    dict of str to float
        Every option of ``kind``, in the order of its specs.

    Raises
    ------
    ValueError
        For an unknown kind or option name (an option given to a kind that takes none),
        or a value that is not a finite number in the option's range, naming the option,
        the kind and the value.

    Examples
    --------
    >>> check_options("motion_blur", {"angle": 30})
    {'angle': 30.0}
    >>> check_options("motion_blur", {})
    {'angle': 0.0}
    >>> check_options("blur", {})
    {}
    """
    if not isinstance(kind, str) or kind not in DEGRADATIONS:
        raise unknown_name_error("degradation", kind, DEGRADATIONS)
    spec = DEGRADATIONS[kind]
    if not isinstance(options, Mapping):
        raise ValueError(
            f"Invalid options of degradation {kind!r}. Should be a mapping of option name "
            f"to value. Got: {options!r}"
        )
    for name, value in options.items():
        if not spec.options:
            raise ValueError(
                f"Invalid option {name!r} of degradation {kind!r}. It takes no options. "
                f"Got: {name}={value!r}"
            )
        if not isinstance(name, str) or name not in spec.options:
            raise unknown_name_error(
                "option", name, spec.options, context=f" of degradation {kind!r}"
            )
        option = spec.options[name]
        if not option.admits(value):
            raise ValueError(
                f"Invalid option {name!r} of degradation {kind!r}. Should be a finite number "
                f"in {option.range_text} ({option.unit}). Got: {value!r}"
            )
    # + 0.0 makes -0.0 a plain 0.0: one value, one cache key, one text.
    return {name: float(options.get(name, o.default)) + 0.0 for name, o in spec.options.items()}


def _check_seed(seed):
    # degrade() also takes a SeedSequence: apply_degradations passes child streams.
    if isinstance(seed, np.random.SeedSequence):
        return seed
    return check_seed(seed)


def degrade(image, kind, level, *, seed=0, **options) -> np.ndarray:
    """Apply one degradation.

    Parameters
    ----------
    image : ndarray of uint8, shape (H, W)
        Gray image.
    kind : str
        A key of :data:`DEGRADATIONS`: ``gaussian_noise`` (sigma, gray levels),
        ``salt_pepper`` (density in [0, 1]), ``blur`` (sigma in pixels, at most
        :data:`MAX_BLUR`), ``illumination`` (ramp amplitude, gray levels), ``jpeg``
        (100 - quality, integer in [0, 99]), or a body-camera kind of
        :mod:`synthetic.sensor`: ``motion_blur_vertical`` and ``motion_blur_horizontal``
        (streak length in pixels), ``motion_blur`` (streak length in pixels, option
        ``angle`` in degrees), ``defocus`` (disk radius in pixels), ``low_light`` (EV
        below a full exposure), ``over_exposure`` (EV above) or ``vignetting`` (fraction
        of light lost at the corners, below 1).
    level : float
        Strength in the kind's unit; 0 is the clean image.
    seed : int or numpy.random.SeedSequence, optional
        Seed of the generator of the random kinds.
    **options : float
        The kind's named options (:attr:`Degradation.options`, checked by
        :func:`check_options`); those not given take their defaults.

    Returns
    -------
    ndarray of uint8, shape (H, W)
        A new array; at level 0 (or for an empty image) an unchanged copy.

    Examples
    --------
    >>> flat = np.full((32, 32), 128, dtype=np.uint8)
    >>> noisy = degrade(flat, "gaussian_noise", 10, seed=1)
    >>> bool(8 < noisy.astype(float).std() < 12)
    True
    >>> dot = np.zeros((9, 9), dtype=np.uint8)
    >>> dot[4, 4] = 255
    >>> streak = degrade(dot, "motion_blur", 5, angle=90)  # a vertical streak
    >>> [int(c) for c in np.flatnonzero(streak[:, 4])], int(np.count_nonzero(streak[4]))
    ([2, 3, 4, 5, 6], 1)
    """
    image = _check_image(image)
    level = check_level(kind, level)
    options = check_options(kind, options)
    spec = DEGRADATIONS[kind]
    seed = _check_seed(seed)
    if level == 0 or image.size == 0:  # nothing to degrade
        return image.copy()
    rng = np.random.default_rng(seed)
    return _to_uint8(spec.apply(image.astype(np.float64), level, rng, **options))


def apply_degradations(image, steps, *, seed=0) -> np.ndarray:
    """Apply several degradations in order.

    Parameters
    ----------
    image : ndarray of uint8, shape (H, W)
        Gray image.
    steps : sequence of (str, float) or (str, float, mapping)
        ``(kind, level)`` pairs or ``(kind, level, options)`` triples (options as for
        :func:`degrade`), applied first to last.
    seed : int, optional
        Step ``i`` uses child ``i`` of ``np.random.SeedSequence(seed)``.

    Returns
    -------
    ndarray of uint8, shape (H, W)

    Examples
    --------
    >>> flat = np.full((16, 16), 100, dtype=np.uint8)
    >>> out = apply_degradations(flat, [("blur", 1.0), ("gaussian_noise", 5)], seed=3)
    >>> out.shape, out.dtype
    ((16, 16), dtype('uint8'))
    >>> out = apply_degradations(flat, [("motion_blur", 9, {"angle": 30}), ("jpeg", 50)])
    """
    image = _check_image(image)
    steps = check_steps(steps)
    children = np.random.SeedSequence(check_seed(seed)).spawn(len(steps))
    out = image.copy()
    for (kind, level, *options), child in zip(steps, children, strict=True):
        out = degrade(out, kind, level, seed=child, **(options[0] if options else {}))
    return out


def check_steps(steps) -> list:
    """``steps`` of :func:`apply_degradations`, checked and normalised: a list of
    ``(kind, level, options)`` triples for the kinds that take options (their options
    those of :func:`check_options`: floats, defaults filled in) and ``(kind, level)``
    pairs for the others, each kind a name of :data:`DEGRADATIONS` and each level, a
    float, valid for it.

    Raises
    ------
    ValueError
        For a value that is not such a sequence, naming the step and the value.

    Examples
    --------
    >>> check_steps([("blur", 1), ("motion_blur", 5, {"angle": 45}), ("jpeg", 50, {})])
    [('blur', 1.0), ('motion_blur', 5.0, {'angle': 45.0}), ('jpeg', 50.0)]
    >>> check_steps([("motion_blur", 5)])
    [('motion_blur', 5.0, {'angle': 0.0})]
    """
    if isinstance(steps, str | bytes) or not hasattr(steps, "__iter__"):
        raise ValueError(
            "Invalid steps. Should be a sequence of (kind, level) pairs or (kind, level, "
            f"options) triples. Got: {steps!r}"
        )
    checked = []
    for step in steps:
        if not isinstance(step, tuple | list) or len(step) not in (2, 3):
            raise ValueError(
                "Invalid step. Should be a (kind, level) pair or a (kind, level, options) "
                f"triple. Got: {step!r}"
            )
        kind, level, *options = step
        if not isinstance(kind, str) or kind not in DEGRADATIONS:
            raise unknown_name_error("degradation", kind, DEGRADATIONS)
        level = _check_level(DEGRADATIONS[kind], level)
        options = check_options(kind, options[0] if options else {})
        checked.append((kind, level, options) if DEGRADATIONS[kind].options else (kind, level))
    return checked
