"""CSM's configurations and the checks of their values: one job, what a setting may be.

A :class:`Config` is one (m x n block, threshold) pair; :func:`coerce_configs` turns what
callers pass (Configs, mappings, ``(m, n, threshold)`` triples) into a list of them, and
:func:`load_configs` reads the settings file :meth:`csm.OptimizeResult.to_dict` writes:
the one parser of that JSON format in the project. The checks of a block, a threshold,
a threshold mode and the seams flag live here too, and :func:`float32_threshold`, the
threshold as the float32 the strength maps are compared with.
"""

from __future__ import annotations

import functools
import json
import math
import numbers
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = [
    "FLOAT32_MAX",
    "MAX_BLOCK",
    "THRESHOLD_MODES",
    "Config",
    "check_block",
    "check_mode",
    "check_seams",
    "check_threshold",
    "coerce_configs",
    "float32_threshold",
    "load_configs",
]

#: How a tile's distance is compared with its threshold: ``"raw"``, the Euclidean distance
#: itself (the paper); ``"rms"``, divided by sqrt(L), L the pixels in each compared vector.
THRESHOLD_MODES = ("raw", "rms")


#: Largest tile side. A tile at least as long as the image covers all of it, so larger
#: sizes mean nothing more; the bound (OpenCV's largest image side) keeps tile arithmetic
#: far from int64 overflow, where numpy fails with its own wording.
MAX_BLOCK = 2**31 - 1


def check_block(block) -> tuple[int, int]:
    """Check a block size.

    Parameters
    ----------
    block : pair of int
        ``(m, n)``, both integers (not bool) in [1, :data:`MAX_BLOCK`].

    Returns
    -------
    tuple of int
        ``(m, n)`` as Python ints.

    Raises
    ------
    ValueError
        If ``block`` is not such a pair; the message names ``m`` or ``n`` and the value.
    """
    try:
        m, n = block
    except (TypeError, ValueError):
        raise ValueError(
            f"Invalid block. Should be a pair (m, n) of integers in [1, {MAX_BLOCK}]. "
            f"Got: {block!r}"
        ) from None
    for name, value in (("m", m), ("n", n)):
        integer = isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))
        if not integer or not 1 <= value <= MAX_BLOCK:
            raise ValueError(
                f"Invalid block {name}. Should be an integer in [1, {MAX_BLOCK}]. "
                f"Got: {value!r} in block={block!r}"
            )
    return int(m), int(n)


def check_threshold(threshold, *, name: str = "threshold") -> float:
    """Check a distance threshold.

    Parameters
    ----------
    threshold : real number
        A real (not bool) >= 0; ``inf`` is allowed (no line is drawn).
    name : str, optional
        Parameter name used in the error message.

    Returns
    -------
    float
        ``threshold`` as a float; an integer beyond any float becomes ``inf``.

    Raises
    ------
    ValueError
        If ``threshold`` is not a real number >= 0 (NaN included).
    """
    # A comparison, not np.isnan: it takes any real (a Fraction, an int beyond float).
    real = isinstance(threshold, numbers.Real) and not isinstance(threshold, (bool, np.bool_))
    if not real or not threshold >= 0:  # NaN fails it too
        raise ValueError(f"Invalid {name}. Should be a real number >= 0. Got: {threshold!r}")
    try:
        return float(threshold)
    except OverflowError:  # an int beyond any float: above every distance, as inf is
        return math.inf


#: The largest float32: thresholds above it decide alike, and ratios saturate at it.
FLOAT32_MAX = float(np.finfo(np.float32).max)


def float32_threshold(threshold: float) -> np.float32:
    """``threshold`` as float32 for comparing with float32 strengths, saturated (no overflow).

    A threshold above the largest float32 becomes that value: no finite strength exceeds
    either, so ``strength > float32_threshold(t)`` equals ``strength > t``.
    """
    return np.float32(min(float(threshold), FLOAT32_MAX))


def check_mode(threshold_mode) -> str:
    """Check a threshold mode: one of :data:`THRESHOLD_MODES`, returned as is.

    Raises
    ------
    ValueError
        If ``threshold_mode`` is anything else.
    """
    if not isinstance(threshold_mode, str) or threshold_mode not in THRESHOLD_MODES:
        raise ValueError(
            f"Invalid threshold_mode. Should be one of {THRESHOLD_MODES}. Got: {threshold_mode!r}"
        )
    return threshold_mode


def check_seams(seams) -> bool:
    """Check the seams flag: True or False (numpy's bool too), returned as a bool.

    Raises
    ------
    ValueError
        If ``seams`` is anything else (0 and 1 included).
    """
    if not isinstance(seams, (bool, np.bool_)):
        raise ValueError(f"Invalid seams. Should be True or False. Got: {seams!r}")
    return bool(seams)


@dataclass(frozen=True)
class Config:
    """One submatrix configuration of CSM: an m x n block and its threshold.

    Parameters
    ----------
    m, n : int
        Tile height (rows) and width (columns), both >= 1.
    threshold : float
        Distance threshold, >= 0, compared with the tile's Euclidean distance
        (``threshold_mode="raw"``) or with its root mean square (``"rms"``).
    """

    m: int
    n: int
    threshold: float

    def __post_init__(self):
        m, n = check_block((self.m, self.n))
        object.__setattr__(self, "m", m)
        object.__setattr__(self, "n", n)
        object.__setattr__(self, "threshold", check_threshold(self.threshold))

    @property
    def block(self) -> tuple[int, int]:
        """``(m, n)``."""
        return (self.m, self.n)

    @classmethod
    def coerce(cls, config) -> Config:
        """A :class:`Config` from a Config, a mapping or an ``(m, n, threshold)`` triple."""
        if isinstance(config, cls):
            return config
        if isinstance(config, dict):
            unknown = set(config) - {"m", "n", "threshold"}
            if unknown:
                raise ValueError(
                    f"Invalid config: unknown keys {sorted(unknown)}; expected m, n, threshold. "
                    f"Got: {config!r}"
                )
            try:
                return cls(config["m"], config["n"], config["threshold"])
            except KeyError as exc:
                raise ValueError(f"Invalid config: missing key {exc}. Got: {config!r}") from None
        try:
            m, n, threshold = config
        except (TypeError, ValueError):
            raise ValueError(
                f"Invalid config. Should be a csm.Config or an (m, n, threshold) triple. "
                f"Got: {config!r}"
            ) from None
        try:
            return _config_of(m, n, threshold)
        except TypeError:  # an unhashable value: checked (and refused) uncached
            return cls(m, n, threshold)

    def to_dict(self) -> dict:
        """``{"m": m, "n": n, "threshold": threshold}``, as :func:`load_configs` reads it."""
        return {"m": self.m, "n": self.n, "threshold": self.threshold}


@functools.lru_cache(maxsize=256, typed=True)  # the same triples come back frame after frame
def _config_of(m, n, threshold) -> Config:
    """A checked :class:`Config`, cached by value and type (so ``True`` is not ``1``)."""
    return Config(m, n, threshold)


def coerce_configs(configs) -> list[Config]:
    """The checked configurations of CSM as a non-empty list of :class:`Config`.

    Parameters
    ----------
    configs : Config, mapping, (m, n, threshold) or iterable of them
        One configuration, or several (each as :meth:`Config.coerce` takes it).

    Returns
    -------
    list of Config

    Raises
    ------
    ValueError
        If a configuration is invalid, or there are none.

    Examples
    --------
    >>> coerce_configs((4, 8, 30))
    [Config(m=4, n=8, threshold=30.0)]
    """
    if isinstance(configs, (Config, dict)) or (
        isinstance(configs, Sequence)
        and len(configs) == 3
        and all(isinstance(v, numbers.Number) for v in configs)
    ):
        configs = [configs]
    if not isinstance(configs, Iterable):
        raise ValueError(f"Invalid configs. Should be a list of csm.Config. Got: {configs!r}")
    out = [Config.coerce(c) for c in configs]
    if not out:
        raise ValueError("Invalid configs. Should hold at least one configuration. Got: []")
    return out


def load_configs(source) -> dict:
    """CSM settings from a JSON file, JSON text or dict written by :meth:`csm.OptimizeResult.to_dict`.

    Parameters
    ----------
    source : str, os.PathLike or mapping
        A path to a JSON file, or an already parsed mapping with a ``configs`` list of
        ``{"m", "n", "threshold"}`` and optionally ``threshold_mode`` and ``seams``.

    Returns
    -------
    dict
        ``{"configs": [Config, ...], "threshold_mode": str, "seams": bool}``, so that
        ``csm.combined_edges(image, **csm.load_configs(path))`` applies them.

    Examples
    --------
    >>> load_configs({"configs": [{"m": 4, "n": 8, "threshold": 30.0}]})["configs"]
    [Config(m=4, n=8, threshold=30.0)]
    """
    if isinstance(source, (str, os.PathLike)):
        path = Path(source)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as exc:
            raise ValueError(f"Invalid configs file {str(path)!r}: not JSON ({exc})") from None
    elif isinstance(source, Mapping):
        data = source
    else:
        raise ValueError(
            f"Invalid source. Should be a path or a mapping. Got: {type(source).__name__}"
        )
    if not isinstance(data, Mapping) or not isinstance(data.get("configs"), list):
        raise ValueError("Invalid configs: expected a JSON object with a 'configs' list.")
    if not data["configs"]:
        raise ValueError("Invalid configs. Should hold at least one configuration. Got: []")
    seams = data.get("seams", False)
    if not isinstance(seams, bool):
        raise ValueError(f"Invalid seams. Should be true or false. Got: {seams!r}")
    return {
        "configs": [Config.coerce(c) for c in data["configs"]],
        "threshold_mode": check_mode(data.get("threshold_mode", "raw")),
        "seams": seams,
    }
