"""Argument checks shared by the modules of :mod:`synthetic`."""

from __future__ import annotations

import numbers

import numpy as np

__all__ = ["check_seed", "is_integer"]


def is_integer(value) -> bool:
    """True for Python and NumPy integers, False for bools and everything else."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool | np.bool_)


def check_seed(seed, *, name: str = "seed") -> int:
    """Return ``seed`` as an int, or raise ValueError unless it is an integer >= 0."""
    if not is_integer(seed) or seed < 0:
        raise ValueError(f"Invalid {name}. Should be an integer >= 0. Got: {seed!r}")
    return int(seed)
