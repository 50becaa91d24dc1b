"""Declared detector parameters: a name, a kind, a range or choices, and a default.

Each detector class lists its parameters as :class:`Param` specs in ``PARAMS``. Its
constructor checks its arguments through them (:meth:`Detector.check_params
<baselines.base.Detector.check_params>`), and so does a profile, from the class alone:
no detector is built and no model is loaded to check one.

>>> Param("fraction", "number", minimum=0, maximum=1).check(0.5)
0.5
>>> Param("fraction", "number", minimum=0, maximum=1).check(2)
Traceback (most recent call last):
...
ValueError: Invalid fraction. Should be in [0, 1]. Got: 2
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bench_common.checks import is_finite_real, is_integer

__all__ = ["KINDS", "REQUIRED", "Param"]

#: The kinds a :class:`Param` checks itself; any other kind names a value that its
#: ``coerce`` function checks (e.g. ``"configs"``, a list of CSM configurations).
KINDS = ("number", "integer", "bool", "choice", "path")


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


#: The default of a parameter that must be given.
REQUIRED = _Required()


@dataclass(frozen=True)
class Param:
    """One parameter of a detector.

    Parameters
    ----------
    name : str
        The keyword argument.
    kind : str
        ``"number"`` (a finite real, given back as float), ``"integer"``, ``"bool"``,
        ``"choice"`` (one of ``choices`` only), ``"path"`` (a str or path-like, given back
        as str), or the name of a kind that ``coerce`` checks.
    minimum, maximum : float, optional
        The range of a number or integer (``maximum`` may be ``inf``); closed unless
        ``open_minimum`` / ``open_maximum``.
    choices : tuple of str, optional
        Names accepted besides a value of ``kind`` (``"matlab"`` or a number, say).
    coerce : callable, optional
        For a kind not in :data:`KINDS`: ``value -> checked value``, raising a
        ValueError that names the parameter and the value; it gets every value but
        ``choices`` (another string too, to name the choices its own way).
    rule : str, optional
        What a valid value is, for the error message, when the kind's own wording does
        not say it (``"the path of a TOML description"``).
    default : object, optional
        :data:`REQUIRED`, or the value used when the parameter is not given; None means
        "resolved by the detector" (from a preset, say) and is always accepted. The
        detector's constructor signature supplies it (:meth:`with_default`).

    Examples
    --------
    >>> Param("threshold", "number", minimum=0, choices=("matlab", "otsu")).check("otsu")
    'otsu'
    >>> Param("threads", "integer", minimum=1, maximum=256).check(0)
    Traceback (most recent call last):
    ...
    ValueError: Invalid threads. Should be an integer in [1, 256]. Got: 0
    """

    name: str
    kind: str
    minimum: float | None = None
    maximum: float | None = None
    open_minimum: bool = False
    open_maximum: bool = False
    choices: tuple = ()
    coerce: Callable | None = dataclasses.field(default=None, compare=False)
    rule: str = ""
    default: object = REQUIRED

    def __post_init__(self):
        if self.kind not in KINDS and self.coerce is None:
            raise TypeError(f"Param {self.name!r}: kind {self.kind!r} needs a coerce function")
        if self.kind == "choice" and not self.choices:
            raise TypeError(f"Param {self.name!r}: a choice needs choices")

    def with_default(self, default) -> Param:
        """This spec with ``default`` (the constructor's)."""
        return dataclasses.replace(self, default=default)

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def describe(self) -> str:
        """What a valid value is: ``"a number >= 0 or one of 'matlab', 'otsu'"``."""
        if self.rule:
            own = self.rule
        elif self.kind in ("number", "integer"):
            own = self._range()
        elif self.kind == "bool":
            own = "True or False"
        elif self.kind == "path":
            own = "a path"
        else:
            own = "" if self.kind == "choice" else f"a valid {self.kind}"
        names = f"one of {', '.join(map(repr, self.choices))}" if self.choices else ""
        return " or ".join(part for part in (own, names) if part)

    def _range(self) -> str:
        low, high = self.minimum, self.maximum
        noun = "an integer" if self.kind == "integer" else "a number"
        if low is not None and high is not None:
            left, right = "(" if self.open_minimum else "[", ")" if self.open_maximum else "]"
            interval = f"{left}{low:g}, {high:g}{right}"
            return f"an integer in {interval}" if self.kind == "integer" else f"in {interval}"
        if low is not None:
            return f"{noun} {'>' if self.open_minimum else '>='} {low:g}"
        if high is not None:
            return f"{noun} {'<' if self.open_maximum else '<='} {high:g}"
        return "an integer" if self.kind == "integer" else "a finite number"

    def check(self, value):
        """``value`` in its checked form (a float for a number...), else a ValueError
        ``Invalid <name>. Should be <rule>. Got: <value>``."""
        if value is None and self.default is None:
            return None
        if self.choices and isinstance(value, str) and value in self.choices:
            return value
        if self.kind == "choice" or (self.choices and isinstance(value, str) and not self.coerce):
            raise self.error(value)
        if self.coerce is not None:
            return self.coerce(value)
        if self.kind == "bool":
            if not isinstance(value, (bool, np.bool_)):
                raise self.error(value)
            return bool(value)
        if self.kind == "path":
            if not isinstance(value, (str, os.PathLike)):
                raise self.error(value)
            return str(value)
        number = is_integer(value) if self.kind == "integer" else is_finite_real(value)
        if not number or not self._in_range(value):
            raise self.error(value)
        return int(value) if self.kind == "integer" else float(value)

    def _in_range(self, value) -> bool:
        low, high = self.minimum, self.maximum
        above = low is None or (value > low if self.open_minimum else value >= low)
        below = high is None or (value < high if self.open_maximum else value <= high)
        return above and below

    def error(self, value) -> ValueError:
        return ValueError(f"Invalid {self.name}. Should be {self.describe()}. Got: {value!r}")
