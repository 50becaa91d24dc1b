"""The checks every table of a profile shares: the error that names the file
(:func:`fail`), the allowed keys of a table (:func:`check_keys`) and a list of seeds
(:func:`int_list`)."""

from __future__ import annotations

__all__ = ["check_keys", "fail", "int_list"]


def fail(source: str, message: str) -> ValueError:
    """The error for an invalid profile ``source`` (its file, or its shipped name)."""
    return ValueError(f"Invalid profile {source}: {message}")


def check_keys(table: dict, allowed: set, where: str, source: str) -> None:
    """Raise, naming the first unknown key of ``table`` (at ``where``) and the allowed ones."""
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise fail(
            source,
            f"unknown key {unknown[0]!r} in {where}. Allowed keys: {', '.join(sorted(allowed))}",
        )


def int_list(value, key: str, source: str, *, minimum: int = 0) -> tuple[int, ...]:
    """``value``, a non-empty list of distinct integers ``>= minimum``, as a tuple."""
    if not isinstance(value, list) or not value:
        raise fail(source, f"{key!r} should be a non-empty list of integers. Got: {value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
            raise fail(source, f"{key!r} should hold integers >= {minimum}. Got: {v!r}")
    if len(set(value)) != len(value):
        raise fail(source, f"{key!r} has repeated values. Got: {value!r}")
    return tuple(value)
