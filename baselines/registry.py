"""The registry of detectors by name: the shipped ones in one table, and users' plugins.

The table :data:`BUILTIN` names the class of each detector shipped with csm-bench;
its module is imported the first time the name is asked for, so that importing
:mod:`baselines` loads no detector, and no detector module imports this one (they
import :mod:`baselines.base`). :func:`register` adds a plugin's class under a new name.
"""

from __future__ import annotations

import importlib
import types
from collections.abc import Callable

from bench_common.naming import unknown_name_error

from .base import Detector

__all__ = [
    "BUILTIN",
    "available",
    "describe",
    "detector_class",
    "get",
    "register",
]

#: Every detector shipped with csm-bench: name -> ``"module:Class"`` (read-only).
BUILTIN = types.MappingProxyType(
    {
        "canny": "baselines.canny:CannyDetector",
        "csm": "baselines.csm_detector:CombinedSubmatrix",
        "hed": "baselines.hed.detector:HedDetector",
        "hed-int8": "baselines.hed.detector:HedInt8Detector",
        "onnx": "baselines.onnx_model.detector:OnnxDetector",
        "sm": "baselines.csm_detector:Submatrix",
        "sobel": "baselines.sobel:SobelDetector",
    }
)

# The classes by name: the shipped ones once imported, and the registered plugins.
_REGISTRY: dict[str, type[Detector]] = {}


def _builtin(name: str) -> type[Detector]:
    module, _, attribute = BUILTIN[name].partition(":")
    cls = getattr(importlib.import_module(module), attribute)
    if cls.name != name:  # the table and the class's own name disagree: a packaging bug
        raise TypeError(f"{BUILTIN[name]} is named {cls.name!r}, not {name!r}")
    return _REGISTRY.setdefault(name, cls)


def register(name: str, *, description: str = "") -> Callable[[type[Detector]], type[Detector]]:
    """Class decorator that registers a :class:`Detector` subclass under ``name``.

    Raises
    ------
    ValueError
        When another class has the name (a shipped detector's included).
    """

    def decorator(cls: type[Detector]) -> type[Detector]:
        # A name of the table is taken unless the table names this very class (whose
        # module may be importing; it is not imported again here).
        taken = _REGISTRY[name] is not cls if name in _REGISTRY else name in BUILTIN
        if taken and BUILTIN.get(name) != f"{cls.__module__}:{cls.__qualname__}":
            raise ValueError(f"A detector named {name!r} is already registered.")
        cls.name = name
        cls.description = description or (cls.__doc__ or "").strip().splitlines()[0]
        _REGISTRY[name] = cls
        return cls

    return decorator


def available() -> list[str]:
    """Sorted names of every detector, shipped or registered (none is imported)."""
    return sorted({*BUILTIN, *_REGISTRY})


def describe() -> dict[str, str]:
    """Mapping of detector name to its one-line description."""
    return {name: detector_class(name).description for name in available()}


def detector_class(name: str) -> type[Detector]:
    """The class registered as ``name``, without building a detector (no model is loaded).

    Raises
    ------
    ValueError
        For an unknown name, with close matches and the list of names.
    """
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        pass
    if isinstance(name, str) and name in BUILTIN:
        return _builtin(name)
    raise unknown_name_error("method", name, available())


def get(name: str, **params) -> Detector:
    """Instantiate the detector registered as ``name`` with ``params``.

    Raises
    ------
    ValueError
        For an unknown name (with close matches and the list of names) or invalid
        parameters.

    Examples
    --------
    >>> import baselines
    >>> baselines.get("canny").name
    'canny'
    """
    cls = detector_class(name)
    try:
        return cls(**params)
    except TypeError as exc:
        raise ValueError(f"Invalid parameters for method {name!r}: {exc}") from None
