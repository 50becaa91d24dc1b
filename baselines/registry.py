"""One interface and one registry for every contour detector, CSM included.

Runners never special-case a method: they ask the registry for a detector by name and
call :meth:`Detector.detect` (a one-pixel-wide boolean contour map) or
:meth:`Detector.strength` (a soft map, for threshold sweeps).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable

import numpy as np

from bench_common.naming import unknown_name_error

__all__ = ["Detector", "available", "describe", "detector_class", "get", "register"]

_REGISTRY: dict[str, type[Detector]] = {}


class Detector(ABC):
    """Base class of every detector.

    Subclasses take their options as keyword arguments in ``__init__``, validate them
    there (``ValueError`` naming the parameter and the value), and store them in
    ``self.params`` so that a run can record exactly what produced a result.

    Attributes
    ----------
    tune_param, tune_grid : str or None, tuple
        The parameter the tuned protocol sweeps and its candidate values.
    name : str
        The registry name, set by :func:`register`.
    description : str
        One line for ``csm-bench methods``.
    strength_range : tuple of float or None
        The range of :meth:`strength` values when it is fixed (e.g. (0, 1) for
        probabilities), else None.
    deterministic_across_cpus : bool
        True when the maps are the same bits on every x86-64 CPU (integer or float64
        arithmetic): the regression check then allows 1e-9. False for ONNX models,
        whose kernels onnxruntime picks by instruction set.
    """

    name: str = ""
    description: str = ""
    strength_range: tuple[float, float] | None = None
    deterministic_across_cpus: bool = True
    #: The parameter the tuned protocol sweeps (None: not tunable), and its grid.
    tune_param: str | None = None
    tune_grid: tuple = ()

    def __init__(self, **params):
        self.params = dict(params)

    @abstractmethod
    def detect(self, image) -> np.ndarray:
        """Boolean contour map of shape (H, W)."""

    @abstractmethod
    def strength(self, image) -> np.ndarray:
        """Soft edge map of shape (H, W), float32, larger means more edge-like."""

    def detect_sweep(self, image, values) -> list[np.ndarray]:
        """Contour maps with ``tune_param`` set to each of ``values``.

        The default builds one detector per value; detectors whose maps derive from
        one strength map override it to compute that map once.
        """
        if self.tune_param is None:
            raise ValueError(f"Method {self.name!r} has no tunable parameter.")
        return [type(self)(**{**self.params, self.tune_param: v}).detect(image) for v in values]

    def fingerprint(self) -> str:
        """Version of any external artefact (e.g. a model file's SHA-256), else ""."""
        return ""

    def spec(self) -> dict:
        """A JSON-serialisable description: the name and every parameter."""
        return {"method": self.name, "params": _jsonable(self.params)}

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"


def _jsonable(value):
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if hasattr(value, "to_dict"):
        return _jsonable(value.to_dict())
    return value


def register(name: str, *, description: str = "") -> Callable[[type[Detector]], type[Detector]]:
    """Class decorator that registers a :class:`Detector` subclass under ``name``."""

    def decorator(cls: type[Detector]) -> type[Detector]:
        if name in _REGISTRY and _REGISTRY[name] is not cls:
            raise ValueError(f"A detector named {name!r} is already registered.")
        cls.name = name
        cls.description = description or (cls.__doc__ or "").strip().splitlines()[0]
        _REGISTRY[name] = cls
        return cls

    return decorator


def _load_plugins() -> None:
    # Importing the detector modules registers them; done lazily so that importing
    # the registry alone stays cheap and free of import cycles.
    from . import detectors  # noqa: F401


def available() -> list[str]:
    """Sorted names of every registered detector."""
    _load_plugins()
    return sorted(_REGISTRY)


def describe() -> dict[str, str]:
    """Mapping of detector name to its one-line description."""
    _load_plugins()
    return {name: _REGISTRY[name].description for name in sorted(_REGISTRY)}


def detector_class(name: str) -> type[Detector]:
    """The class registered as ``name``, without building a detector (no model is loaded).

    Raises
    ------
    ValueError
        For an unknown name, with close matches and the list of names.
    """
    _load_plugins()
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise unknown_name_error("method", name, _REGISTRY) from None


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
