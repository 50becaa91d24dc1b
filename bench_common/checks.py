"""Argument checks shared by every package of the suite but ``csm``.

Each raises a ``ValueError`` that names the parameter and shows the value received,
in the one format of the suite: ``Invalid <name>. Should be <rule>. Got: <value>``.
Bools are refused everywhere: ``True`` is not a count, a seed or a distance.
(``csm`` imports no other package, so it keeps its own ``check_block`` and
``check_threshold``.)
"""

from __future__ import annotations

import math
import numbers

import numpy as np

__all__ = ["check_int", "check_number", "check_size", "is_finite_real", "is_integer"]


def is_integer(value) -> bool:
    """True for Python and NumPy integers, False for bools and everything else."""
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def is_finite_real(value) -> bool:
    """True for a real number (not a bool) that is finite as a float.

    An int too large for a float (``10**400``) is not: arithmetic on it would overflow.

    Examples
    --------
    >>> is_finite_real(2.5), is_finite_real(10**400), is_finite_real(True)
    (True, False, False)
    """
    if not isinstance(value, numbers.Real) or isinstance(value, (bool, np.bool_)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def check_int(value, *, name: str, minimum: int = 1) -> int:
    """``value`` as an int, or a ValueError unless it is an integer >= ``minimum``.

    Examples
    --------
    >>> check_int(3, name="workers")
    3
    >>> check_int(0, name="workers")
    Traceback (most recent call last):
    ...
    ValueError: Invalid workers. Should be an integer >= 1. Got: 0
    """
    if not is_integer(value) or value < minimum:
        raise ValueError(f"Invalid {name}. Should be an integer >= {minimum}. Got: {value!r}")
    return int(value)


def check_number(value, *, name: str, positive: bool = False) -> float:
    """``value`` as a float, or a ValueError unless it is a finite real number
    (and > 0 when ``positive``).

    Examples
    --------
    >>> check_number(0.5, name="threshold")
    0.5
    >>> check_number(float("nan"), name="alpha", positive=True)
    Traceback (most recent call last):
    ...
    ValueError: Invalid alpha. Should be a finite number > 0. Got: nan
    """
    if not is_finite_real(value) or (positive and not value > 0):
        rule = "a finite number > 0" if positive else "a finite number"
        raise ValueError(f"Invalid {name}. Should be {rule}. Got: {value!r}")
    return float(value)


def check_size(size, *, minimum: int, max_pixels: int, name: str = "size") -> tuple[int, int]:
    """``size`` as ``(height, width)``, or a ValueError unless it is two integers >=
    ``minimum`` with at most ``max_pixels`` pixels.

    Examples
    --------
    >>> check_size([240, 320], minimum=8, max_pixels=2**26)
    (240, 320)
    >>> check_size((4, 320), minimum=8, max_pixels=2**26)
    Traceback (most recent call last):
    ...
    ValueError: Invalid size. Should be (height, width), integers >= 8. Got: (4, 320)
    """
    ok = isinstance(size, tuple | list) and len(size) == 2
    if not (ok and all(is_integer(n) and n >= minimum for n in size)):
        raise ValueError(
            f"Invalid {name}. Should be (height, width), integers >= {minimum}. Got: {size!r}"
        )
    if int(size[0]) * int(size[1]) > max_pixels:
        raise ValueError(f"Invalid {name}. Should have at most {max_pixels} pixels. Got: {size!r}")
    return int(size[0]), int(size[1])
