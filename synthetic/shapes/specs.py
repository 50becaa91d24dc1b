"""What each flat shape's parameters default to: the drawn ranges, gray levels and fixed values.

The builders (:mod:`synthetic.shapes.builders`) draw from these, and
:func:`synthetic.describe_scenes` reports them.
"""

from __future__ import annotations

import types
from dataclasses import dataclass

__all__ = [
    "BACKGROUND",
    "DRAWN",
    "FEWEST_STEPS",
    "FIXED",
    "FOREGROUND",
    "LEVELS",
    "MARGIN",
    "MAX_LENGTH",
    "MAX_STEPS",
    "MIDTONE",
    "ROWS_PER_STEP",
    "STEP_CHOICES",
    "Draw",
]

#: Default gray levels. A bright object on a dark ground, contrast 150.
BACKGROUND = 50
FOREGROUND = 200
#: The darker middle tone of two-tone scenes (staircase risers, door frames).
MIDTONE = 120
#: Largest size (side, radius, frame) in pixels. A shape this large covers any image (at
#: most 8192 a side) wholly or across it, so more changes no pixel, and the squares of
#: its coordinates stay far from float overflow.
MAX_LENGTH = 10**6
#: Most steps a staircase may have (the drawn ones have 3 to 8).
MAX_STEPS = 256
#: Drawn shapes keep this many pixels between their extent and the image border.
MARGIN = 1.0


@dataclass(frozen=True)
class Draw:
    """A drawn parameter: ``(low + span * u) * scale`` for ``u`` uniform in ``[0, 1)``.

    ``scale`` names what the fraction is of: ``"room"``
    (:func:`synthetic.shapes.geometry.room`, the largest diameter that fits),
    ``"half_room"``, ``"width-3"``/``"height-3"`` (an image side less the margins),
    ``"door_height"`` and ``"door_width"`` (the drawn door's own height and width), or
    ``"degrees"`` (no scale).
    """

    low: float
    span: float
    scale: str

    def value(self, u: float, scale: float = 1.0) -> float:
        return (self.low + self.span * u) * scale


#: The drawn parameters of each generator. The builders draw from these, and
#: :func:`synthetic.describe_scenes` reports them.
DRAWN = types.MappingProxyType(
    {
        "rectangle": {
            "width": Draw(0.3, 0.4, "room"),
            "height": Draw(0.3, 0.4, "room"),
            "rotation": Draw(0.0, 90.0, "degrees"),
        },
        "triangle": {
            "radius": Draw(0.6, 0.4, "half_room"),
            "rotation": Draw(0.0, 120.0, "degrees"),
        },
        "circle": {"radius": Draw(0.3, 0.6, "half_room")},
        "staircase": {
            "width": Draw(0.5, 0.4, "width-3"),
            "height": Draw(0.5, 0.4, "height-3"),
        },
        "door": {
            "height": Draw(0.6, 0.3, "height-3"),
            "width": Draw(0.3, 0.2, "door_height"),
            "frame_width": Draw(0.08, 0.07, "door_width"),
        },
    }
)
#: Drawn staircases have FEWEST_STEPS + int(STEP_CHOICES * u) steps (3 to 8), at most
#: one per 4 rows of height.
FEWEST_STEPS = 3
STEP_CHOICES = 6
ROWS_PER_STEP = 4
#: The gray level of every region and of the ground, per generator (given values may
#: replace them; nothing draws them).
LEVELS = types.MappingProxyType(
    {
        "rectangle": {"foreground": FOREGROUND, "background": BACKGROUND},
        "triangle": {"foreground": FOREGROUND, "background": BACKGROUND},
        "circle": {"foreground": FOREGROUND, "background": BACKGROUND},
        "staircase": {"tread": FOREGROUND, "riser": MIDTONE, "background": BACKGROUND},
        "door": {"door": FOREGROUND, "frame": MIDTONE, "background": BACKGROUND},
    }
)
#: Fixed defaults of parameters that nothing draws.
FIXED = types.MappingProxyType(
    {"staircase": {"riser_fraction": 0.5, "tilt": 0.0}, "door": {"rotation": 0.0}}
)
