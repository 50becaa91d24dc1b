"""The declared range of every flat-shape parameter, and the gray levels that must differ.

:data:`BOUNDS` holds each parameter's range, :func:`param_bound` the one that applies in a given
image (a centre lies in it), :data:`ADJACENT` and :func:`distinct` the pairs of regions
whose gray levels must differ. Both the builders and
:func:`synthetic.shapes.check_shape_params` check against these.
"""

from __future__ import annotations

import types
from dataclasses import dataclass, replace

from bench_common.checks import is_finite_real

from .specs import LEVELS, MAX_LENGTH, MAX_STEPS

__all__ = ["ADJACENT", "BOUNDS", "LEVEL", "Bound", "distinct", "param_bound"]


@dataclass(frozen=True)
class Bound:
    """The declared range of a scene parameter: a finite number (an integer with
    ``integer``) within ``low`` and ``high`` (each open or closed, None for none)."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    integer: bool = False
    why: str = ""

    def check(self, shape: str, name: str, value):
        """``value`` as a float (an int for an integer), else the ValueError
        ``Invalid <name> for shape <shape>. Should be <rule>. Got: <value>``."""
        ok = is_finite_real(value)
        if ok and self.integer:
            ok = float(value).is_integer()
        if ok and self.low is not None:
            ok = value > self.low if self.low_open else value >= self.low
        if ok and self.high is not None:
            ok = value < self.high if self.high_open else value <= self.high
        if not ok:
            kind = "an integer" if self.integer else "a finite number"
            bounds = []
            if self.low is not None:
                bounds.append(f"{'>' if self.low_open else '>='} {self.low}")
            if self.high is not None:
                bounds.append(f"{'<' if self.high_open else '<='} {self.high}")
            rule = f"{kind} {' and '.join(bounds)}".strip() + (f" ({self.why})" if self.why else "")
            raise ValueError(
                f"Invalid {name} for shape {shape!r}. Should be {rule}. Got: {value!r}"
            )
        return int(value) if self.integer else float(value)


_LENGTH = Bound(low=0, low_open=True, high=MAX_LENGTH)
_ANGLE = Bound()
#: The range of every gray level.
LEVEL = Bound(low=0, high=255)
# The upper bound is the image's last column (cx) or row (cy): see param_bound.
_IN_IMAGE = Bound(low=0, why="the shape's centre lies in the image")
_PLACED = {"cx": _IN_IMAGE, "cy": _IN_IMAGE}
#: The declared range of every parameter of each generator (read-only). A staircase's
#: steps are also at most one per pixel of its height, a door's frame narrower than half
#: its width and lower than its height: relations to drawn values, checked when the
#: scene is made.
BOUNDS = types.MappingProxyType(
    {
        "rectangle": {"width": _LENGTH, "height": _LENGTH, "rotation": _ANGLE, **_PLACED},
        "triangle": {"radius": _LENGTH, "rotation": _ANGLE, **_PLACED},
        "circle": {"radius": _LENGTH, **_PLACED},
        "staircase": {
            "width": _LENGTH,
            "height": _LENGTH,
            "steps": Bound(
                low=1,
                high=MAX_STEPS,
                integer=True,
                why=f"at most {MAX_STEPS}, and one per pixel of height",
            ),
            "riser_fraction": Bound(low=0, high=1, low_open=True, high_open=True),
            "tilt": Bound(low=0, high=1, high_open=True),
            **_PLACED,
        },
        "door": {
            "width": _LENGTH,
            "height": _LENGTH,
            "frame_width": Bound(low=0, high=MAX_LENGTH),
            "rotation": _ANGLE,
            **_PLACED,
        },
    }
)
#: The pairs of gray levels of adjacent regions, which must differ (a door's frame pairs
#: only when it has a frame).
ADJACENT = types.MappingProxyType(
    {
        "rectangle": (("foreground", "background"),),
        "triangle": (("foreground", "background"),),
        "circle": (("foreground", "background"),),
        "staircase": (("tread", "riser"), ("tread", "background"), ("riser", "background")),
        "door": (("door", "background"), ("door", "frame"), ("frame", "background")),
    }
)


def param_bound(shape: str, name: str, size) -> Bound:
    """The range of ``name`` for ``shape`` in an image of ``size``."""
    if name in LEVELS[shape]:
        return LEVEL
    declared = BOUNDS[shape][name]
    if declared is _IN_IMAGE:
        h, w = size
        return replace(declared, high=(w if name == "cx" else h) - 1)
    return declared


def distinct(shape: str, levels: dict, *, frame: bool = True) -> None:
    """The gray levels of adjacent regions (:data:`ADJACENT`) differ: else contour pixels
    would lie on no visible step. ``frame``: the door has a frame."""
    for a, b in ADJACENT[shape]:
        if not frame and "frame" in (a, b):
            continue
        if levels[a] == levels[b]:
            raise ValueError(
                f"Invalid intensities for shape {shape!r}: {a} and {b} must differ "
                f"(adjacent regions). Got: {a}={levels[a]!r}, {b}={levels[b]!r}"
            )
