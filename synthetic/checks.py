"""Argument checks shared by the modules of :mod:`synthetic`."""

from __future__ import annotations

from bench_common.checks import check_int

__all__ = ["check_seed"]


def check_seed(seed, *, name: str = "seed") -> int:
    """Return ``seed`` as an int, or raise ValueError unless it is an integer >= 0."""
    return check_int(seed, name=name, minimum=0)
