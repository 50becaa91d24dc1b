"""The base class of every contour detector, and the tuned protocol's settings.

Runners never special-case a method: they ask the registry (:mod:`baselines.registry`)
for a detector by name and call :meth:`Detector.detect` (a one-pixel-wide boolean
contour map) or :meth:`Detector.strength` (a soft map, for threshold sweeps). Each
detector class declares its parameters (:class:`baselines.params.Param`), so that a
profile is checked against the class alone (:meth:`Detector.check_params`).
"""

from __future__ import annotations

import inspect
import json
from abc import ABC, abstractmethod
from collections.abc import Callable

import numpy as np

from bench_common.checks import check_int

from .params import REQUIRED, Param

__all__ = ["MAX_TUNE_BUDGET", "Detector", "canonical", "hammersley", "spread_settings"]

#: The most parameter settings a tuning space gives (a profile's ``tune_budget`` too):
#: each is scored on every tuning case.
MAX_TUNE_BUDGET = 1000


class Detector(ABC):
    """Base class of every detector.

    Subclasses take their options as keyword arguments in ``__init__`` and store them
    in ``self.params`` so that a run can record exactly what produced a result. A
    subclass declares them in ``PARAMS`` (:class:`baselines.params.Param`: kind, range
    or choices; the default is the constructor's) and its constructor checks them with
    :meth:`_values`, the checks :meth:`check_params` makes from the class alone; a
    subclass without ``PARAMS`` (a plugin) checks its values in its constructor only.

    The tuned protocol asks a detector for :meth:`tune_space` (``budget`` parameter
    settings, the detector's own first) and scores them with :meth:`detect_sweep`; a
    detector that does not override :meth:`_tune_grid` has nothing to tune.

    Attributes
    ----------
    name : str
        The registry name (:mod:`baselines.registry`).
    description : str
        One line for ``csm-bench methods``.
    PARAMS : tuple of Param or None
        The declared parameters, one per keyword argument of the constructor; None
        when the class declares none.
    strength_range : tuple of float or None
        The range of :meth:`strength` values when it is fixed (e.g. (0, 1) for
        probabilities), else None.
    deterministic_across_cpus : bool
        True when the maps are the same bits on every x86-64 CPU (integer or float64
        arithmetic): the regression check then allows 1e-9. False for ONNX models,
        whose kernels onnxruntime picks by instruction set.
    defaults_chosen : str
        How the default parameters were chosen (never on ground truth), for the report;
        :meth:`defaults_text` says what a detector sets otherwise.
    """

    name: str = ""
    description: str = ""
    defaults_chosen: str = ""
    PARAMS: tuple[Param, ...] | None = None
    strength_range: tuple[float, float] | None = None
    deterministic_across_cpus: bool = True

    def __init_subclass__(cls, **kwargs):
        # Each declared parameter takes its default from the constructor's signature,
        # and every keyword argument must be declared: the two cannot drift apart. A
        # subclass that declares none keeps its base's (a constructor passing **params on).
        super().__init_subclass__(**kwargs)
        if vars(cls).get("PARAMS") is None:
            return
        signature = _keywords(cls)
        declared = [spec.name for spec in cls.PARAMS]
        if sorted(declared) != sorted(signature):
            raise TypeError(
                f"{cls.__name__}.PARAMS declares {declared}, but its constructor takes "
                f"{list(signature)}"
            )
        cls.PARAMS = tuple(spec.with_default(signature[spec.name]) for spec in cls.PARAMS)

    def __init__(self, **params):
        self.params = dict(params)

    @classmethod
    def check_params(cls, params) -> dict:
        """``params`` as this class's constructor records them (:attr:`params`), checked
        against :attr:`PARAMS` and the relations between them, without building a
        detector (no model is loaded).

        A class without :attr:`PARAMS` gets its parameter names checked only.

        Raises
        ------
        ValueError
            ``params`` is not a dict, names an unknown parameter, misses a required one
            or holds an invalid value (the message names it and the value).
        """
        if cls.PARAMS is None:
            cls._check_names(params)
            return dict(params)
        return cls._record(cls._values(params))

    @classmethod
    def _check_names(cls, params) -> None:
        names = cls.parameter_names()
        if not isinstance(params, dict):
            raise ValueError(
                f"Invalid parameters for method {cls.name!r}. Should be a dict of "
                f"{', '.join(names)}. Got: {params!r}"
            )
        unknown = sorted(map(str, set(params) - set(names)))
        if unknown:
            raise ValueError(
                f"Invalid parameters for method {cls.name!r}: unknown "
                f"{', '.join(map(repr, unknown))}. Allowed: {', '.join(names)}"
            )

    @classmethod
    def _values(cls, params) -> dict:
        """Every declared parameter checked (the given or the default), then
        :meth:`_resolve`d: the values the detector works with."""
        cls._check_names(params)
        missing = [spec.name for spec in cls.PARAMS if spec.required and spec.name not in params]
        if missing:
            raise ValueError(
                f"Invalid parameters for method {cls.name!r}: missing required "
                f"{', '.join(map(repr, missing))}"
            )
        return cls._resolve(
            {spec.name: spec.check(params.get(spec.name, spec.default)) for spec in cls.PARAMS}
        )

    @classmethod
    def _resolve(cls, values: dict) -> dict:
        """The checks between parameters, and the values resolved from others (a
        preset's configurations, say). The default has none."""
        return values

    @classmethod
    def _record(cls, values: dict) -> dict:
        """:attr:`params` from the :meth:`_values`: by default the values themselves."""
        return dict(values)

    @abstractmethod
    def detect(self, image) -> np.ndarray:
        """Boolean contour map of shape (H, W)."""

    @abstractmethod
    def strength(self, image) -> np.ndarray:
        """Soft edge map of shape (H, W), float32, larger means more edge-like."""

    @classmethod
    def _tune_grid(cls, params: dict) -> tuple[dict, Callable[[int], list[dict]]] | None:
        """The tuned protocol's space for a detector of these :attr:`params`: ``(own,
        grid)`` for :func:`spread_settings`, or None (nothing to tune). ``own`` is that
        detector's setting, ``grid(count)`` ``count`` settings spread over the space."""
        return None

    @classmethod
    def _tuning(cls, params: dict) -> tuple[dict, Callable[[int], list[dict]]]:
        space = cls._tune_grid(params)
        if space is None:
            raise ValueError(f"Method {cls.name!r} has nothing to tune.")
        return space

    def tune_space(self, budget: int) -> list[dict]:
        """``budget`` distinct parameter settings for the tuned protocol.

        Each setting is a dict of parameters that overrides :attr:`params`; the first
        is this detector's own (so tuning can never choose worse than it on the cases
        it is tuned on). Deterministic: the same detector and budget give the same list.
        :meth:`tune_settings` gives the same from the class and parameters.

        Raises
        ------
        ValueError
            ``budget`` is not an integer in [1, :meth:`max_tune_budget`], or the method
            has nothing to tune.
        """
        return self.tune_settings(self.params, budget)

    @classmethod
    def tune_settings(cls, params: dict, budget: int) -> list[dict]:
        """:meth:`tune_space` of a detector of these :attr:`params` (as
        :meth:`check_params` gives them), without building it."""
        check_int(budget, name="budget")
        own, grid = cls._tuning(params)
        try:
            return spread_settings(own, grid, budget)
        except ValueError:
            limit = cls.tune_limit(params)
            if budget <= limit:
                raise
            raise ValueError(
                f"Invalid budget. Should be at most {limit}, the distinct settings of the "
                f"tuning space of method {cls.name!r} with these parameters. Got: {budget!r}"
            ) from None

    def max_tune_budget(self) -> int:
        """The largest budget :meth:`tune_space` accepts: the distinct settings of its
        space (own included), at most :data:`MAX_TUNE_BUDGET`.

        Raises
        ------
        ValueError
            The method has nothing to tune.
        """
        return self.tune_limit(self.params)

    @classmethod
    def tune_limit(cls, params: dict) -> int:
        """:meth:`max_tune_budget` of a detector of these :attr:`params`, without
        building it."""
        own, grid = cls._tuning(params)
        return min(MAX_TUNE_BUDGET, len(_distinct([own, *grid(MAX_TUNE_BUDGET)])))

    @classmethod
    def can_tune(cls) -> bool:
        """Whether the class overrides :meth:`_tune_grid` (its detectors are :attr:`tunable`)."""
        return cls._tune_grid.__func__ is not Detector._tune_grid.__func__

    @property
    def tunable(self) -> bool:
        """Whether :meth:`tune_space` gives settings (the class overrides :meth:`_tune_grid`)."""
        return self.can_tune()

    @classmethod
    def default_params(cls) -> dict:
        """The parameters the constructor gives by default (:attr:`PARAMS`' defaults).

        A default of None (resolved at construction, e.g. from a preset) is left out;
        a class whose defaults are resolved so overrides this.
        """
        return {
            name: default
            for name, default in cls._defaults().items()
            if default is not REQUIRED and default is not None
        }

    def overrides(self) -> dict:
        """The parameters this detector sets otherwise than :meth:`default_params`, as
        JSON gives them back (``{"thinning": False}``)."""
        defaults = {k: canonical(v) for k, v in self.default_params().items()}
        return {
            key: canonical(value)
            for key, value in self.params.items()
            if key in defaults and canonical(value) != defaults[key]
        }

    def ground_truth_note(self) -> str:
        """How this detector's parameters were tuned on ground truth, or "" (they were not)."""
        return ""

    def defaults_text(self) -> str:
        """How this detector's parameters were chosen, for the report's Methods table.

        :attr:`defaults_chosen` at the defaults; ``"set in the profile: thinning=false,
        overriding the defaults (MATLAB ...)"`` for parameters set otherwise; first
        ``"tuned on ground truth: ..."`` when they were (:meth:`ground_truth_note`).
        """
        note, overrides = self.ground_truth_note(), self.overrides()
        parts = [f"tuned on ground truth: {note}"] if note else []
        if overrides:
            values = ", ".join(f"{key}={json.dumps(value)}" for key, value in overrides.items())
            parts.append(
                f"set in the profile: {values}, overriding the defaults ({self.defaults_chosen})"
            )
        else:
            parts.append(self.defaults_chosen)
        return "; ".join(parts)

    @classmethod
    def parameter_names(cls) -> tuple[str, ...]:
        """The keyword options of the constructor (what a setting may set)."""
        return tuple(cls._defaults())

    @classmethod
    def _defaults(cls) -> dict:
        """Each parameter's default (:data:`~baselines.params.REQUIRED` for none), from
        :attr:`PARAMS`, or the constructor's signature when the class declares none."""
        if cls.PARAMS is not None:
            return {spec.name: spec.default for spec in cls.PARAMS}
        return _keywords(cls)

    def check_setting(self, setting) -> dict:
        """``setting`` if it is a dict of this class's parameters (values are checked by
        the constructor), else a ValueError naming them and the setting."""
        names = self.parameter_names()
        unknown = sorted(map(str, set(setting) - set(names))) if isinstance(setting, dict) else []
        if not isinstance(setting, dict) or unknown:
            raise ValueError(
                f"Invalid setting. Should be a dict of parameters of method {self.name!r} "
                f"({', '.join(names)})"
                + (f"; unknown: {', '.join(map(repr, unknown))}" if unknown else "")
                + f". Got: {setting!r}"
            )
        return setting

    def with_params(self, setting: dict) -> Detector:
        """A detector of this class with :attr:`params` overridden by ``setting``.

        Raises
        ------
        ValueError
            ``setting`` is not a dict of this class's parameters, or a value is invalid.
        """
        return type(self)(**{**self.params, **self.check_setting(setting)})

    def detect_sweep(self, image, settings) -> list[np.ndarray]:
        """Contour maps of ``image`` under each setting (dicts, see :meth:`tune_space`).

        Raises
        ------
        ValueError
            ``settings`` is not a list (or tuple) of dicts of this class's parameters
            (:meth:`check_setting`), or a value is invalid.
        """
        if not isinstance(settings, (list, tuple)):
            raise ValueError(
                f"Invalid settings. Should be a list of dicts of parameters. Got: {settings!r}"
            )
        return self._sweep(image, [self.check_setting(setting) for setting in settings])

    def _sweep(self, image, settings: list[dict]) -> list[np.ndarray]:
        """:meth:`detect_sweep` on checked settings. The default builds one detector per
        setting; detectors whose maps derive from maps that the settings share override
        it to compute those once."""
        return [self.with_params(setting).detect(image) for setting in settings]

    def fingerprint(self) -> str:
        """Version of any external artefact (e.g. a model file's SHA-256), else ""."""
        return ""

    def spec(self) -> dict:
        """A JSON-serialisable description: the name and every parameter."""
        return {"method": self.name, "params": _jsonable(self.params)}

    def __repr__(self) -> str:
        args = ", ".join(f"{k}={v!r}" for k, v in self.params.items())
        return f"{type(self).__name__}({args})"


def _keywords(cls) -> dict:
    """The keyword-only arguments of ``cls``'s constructor and their defaults
    (:data:`~baselines.params.REQUIRED` for none)."""
    return {
        name: REQUIRED if p.default is p.empty else p.default
        for name, p in inspect.signature(cls.__init__).parameters.items()
        if p.kind is p.KEYWORD_ONLY
    }


def spread_settings(own: dict, grid: Callable[[int], list[dict]], budget: int) -> list[dict]:
    """``budget`` distinct settings: ``own`` first, then the points of ``grid(budget - 1)``.

    A grid point equal to ``own`` is dropped and the grid taken one point finer
    (``grid(budget)``, cut to length), so that the count is exact whatever ``own`` is;
    where rounding merges points of those, the grid of :data:`MAX_TUNE_BUDGET` points is
    cut instead. Linear in ``budget``.

    Raises
    ------
    ValueError
        ``budget`` is not an integer in [1, :data:`MAX_TUNE_BUDGET`], or more than the
        distinct settings of ``own`` and ``grid(MAX_TUNE_BUDGET)``.
    """
    budget = check_int(budget, name="budget")
    if budget > MAX_TUNE_BUDGET:
        raise ValueError(f"Invalid budget. Should be at most {MAX_TUNE_BUDGET}. Got: {budget!r}")
    for size in dict.fromkeys((budget - 1, budget, MAX_TUNE_BUDGET)):
        settings = _distinct([own, *grid(size)])
        if len(settings) >= budget:
            return settings[:budget]
    raise ValueError(
        f"Invalid budget. Should be at most {len(settings)}, the distinct settings of the "
        f"grid. Got: {budget!r}"
    )


def _distinct(settings: list[dict]) -> list[dict]:
    """``settings`` without repeats (equal as JSON), in order."""
    seen: dict[str, dict] = {}
    for setting in settings:
        seen.setdefault(json.dumps(_jsonable(setting), sort_keys=True), setting)
    return list(seen.values())


#: Bases of the Hammersley set's radical inverses, one per dimension after the first.
_PRIMES = (2, 3, 5, 7, 11, 13)


def hammersley(count: int, *, dims: int = 2) -> np.ndarray:
    """The Hammersley set of ``count`` points in [0, 1)^dims, shape (count, dims).

    Column 0 is ``(i + 0.5) / count``, column ``j >= 1`` the radical inverse of ``i`` in
    the ``j``-th prime (2, 3, 5, ...): a deterministic low-discrepancy set of any size,
    for a budget over ``dims`` parameters at once.
    """
    if isinstance(dims, bool) or not isinstance(dims, int) or not 1 <= dims <= len(_PRIMES) + 1:
        raise ValueError(
            f"Invalid dims. Should be an integer in [1, {len(_PRIMES) + 1}]. Got: {dims!r}"
        )
    index = np.arange(count)
    columns = [(index + 0.5) / max(count, 1)]
    for base in _PRIMES[: dims - 1]:
        inverse = np.zeros(count)
        digits, scale = index.copy(), 1.0 / base
        while digits.any():
            inverse += (digits % base) * scale
            digits //= base
            scale /= base
        columns.append(inverse)
    return np.column_stack(columns)


def canonical(value):
    """A parameter as JSON would give it back (tuples as lists, numpy scalars as Python)."""
    return json.loads(json.dumps(_jsonable(value)))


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
