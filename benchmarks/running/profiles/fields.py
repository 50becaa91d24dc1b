"""The checks every table of a profile shares: the error that names the file
(:func:`fail`), the allowed keys of a table (:func:`check_keys`), a list of seeds
(:func:`int_list`), a name that becomes a file or folder name (:func:`file_name`) and the
finite numbers of the whole file (:func:`check_finite`)."""

from __future__ import annotations

import math
import re

__all__ = ["check_finite", "check_keys", "fail", "file_name", "int_list"]

#: A method label or a scene group name: it names files and folders of the results
#: (plots, maps), so one path component, no separator, not "." or "..".
_FILE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._+-]*")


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


def file_name(value, key: str, source: str) -> str:
    """``value`` if it is a safe file-name component (:data:`_FILE_NAME`), else the error
    naming ``key`` and the value."""
    if not isinstance(value, str) or not _FILE_NAME.fullmatch(value):
        raise fail(
            source,
            f"{key!r} should be a file-name component: a letter or digit, then letters, "
            f"digits, '.', '_', '+' or '-' (no '/'). Got: {value!r}",
        )
    return value


def check_finite(value, key: str, source: str) -> None:
    """Raise, naming the dotted key path of the first NaN or infinity in ``value`` (the
    parsed TOML: the profile is written to metadata.json, which holds finite numbers only)."""
    if isinstance(value, float) and not math.isfinite(value):
        raise fail(source, f"{key!r} should be a finite number. Got: {value!r}")
    if isinstance(value, dict):
        for k, v in value.items():
            check_finite(v, f"{key}.{k}" if key else str(k), source)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            check_finite(v, f"{key}[{i}]", source)
