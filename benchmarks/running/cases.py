"""Cases: the scenes a profile asks for, one code path for every executor.

A case is everything that determines one scene: its group, shape, scene parameters
(with the group's ground-truth ``contour`` when it is not the default, so that the
default leaves the cache keys of earlier runs as they were), degradation and seed, and
the image degradations its group's chains apply before and after it (left out of
:meth:`Case.to_dict` when there are none, for the same reason).
``build_cases`` expands a profile's grid in a fixed order, so a run's table has the
same rows in the same order whoever computes them.

A degradation of a profile is either an image degradation (:data:`synthetic.DEGRADATIONS`,
the ground truth unchanged) or a scene degradation (:data:`SCENE_DEGRADATIONS`): a scene
parameter that moves the geometry, so the ground truth moves with it, exactly. A scene
degradation in a group's chain is a scene parameter of every case of the group.
"""

from __future__ import annotations

import types
import zlib
from dataclasses import asdict, dataclass, field

import numpy as np

import synthetic
from benchmarks.running.profiles import Profile
from synthetic.obstacles import OBSTACLES
from synthetic.street import MAX_SKEW

__all__ = [
    "SCENE_DEGRADATIONS",
    "Case",
    "SceneDegradation",
    "SceneError",
    "build_cases",
    "degradation_seed",
    "degradation_spec",
    "render_case",
]


@dataclass(frozen=True)
class SceneDegradation:
    """A degradation that is a scene parameter of the same name: it moves the geometry.

    Attributes
    ----------
    name : str
        The profile's key and the scene parameter (``make_scene(shape, **{name: level})``).
    unit : str
        What a level measures.
    maximum : float
        The largest level (levels are in ``[0, maximum]``; 0 is the clean scene).
    description : str
        One line for reports.
    shapes : tuple of str
        The scenes that take the parameter.
    """

    name: str
    unit: str
    maximum: float
    description: str
    shapes: tuple[str, ...]


#: Every scene degradation by name (read-only).
SCENE_DEGRADATIONS = types.MappingProxyType(
    {
        "rolling_shutter": SceneDegradation(
            "rolling_shutter",
            "pixels (skew of the image centre from the first row to the last)",
            MAX_SKEW,
            "Rolling-shutter skew: the camera turns right during the readout, so each row "
            "sees the scene from its own camera; the geometry bends and the ground truth "
            "with it (synthetic.street.make_street's rolling_shutter).",
            tuple(OBSTACLES),
        ),
    }
)


def degradation_spec(kind: str) -> dict:
    """What metadata.json records of a degradation of a profile: ``unit``, ``range``
    (``[0, maximum]``, maximum None for no bound), ``description`` and
    ``moves_geometry`` (a scene degradation: the ground truth moves with it), and for a
    kind with options, ``options``: per option its ``unit``, ``default``, ``range``
    (``[minimum, maximum]``), ``maximum_exclusive`` (whether ``maximum`` itself is
    refused) and ``description``."""
    scene = SCENE_DEGRADATIONS.get(kind)
    spec = scene or synthetic.DEGRADATIONS[kind]
    record = {
        "unit": spec.unit,
        "range": [0, spec.maximum],
        "description": spec.description,
        "moves_geometry": scene is not None,
    }
    options = {} if scene else spec.options
    if options:
        record["options"] = {
            name: {
                "unit": o.unit,
                "default": o.default,
                "range": [o.minimum, o.maximum],
                "maximum_exclusive": o.maximum_exclusive,
                "description": o.description,
            }
            for name, o in options.items()
        }
    return record


#: The fields of a :class:`Case` that :meth:`Case.to_dict` leaves out when empty.
_CHAIN_FIELDS = ("before", "after", "degradation_options")


@dataclass(frozen=True)
class Case:
    """One scene of the grid.

    Its image is the scene's, through the image degradations ``before`` (``(kind, level,
    options)`` each, ``options`` sorted ``(name, value)`` pairs), its own ``degradation`` at
    ``level`` (with ``degradation_options``, the same pairs) and ``after``, in that order.
    A scene degradation of its group's chains is in ``scene_params`` instead.
    """

    group: str
    shape: str
    seed: int
    degradation: str = "none"
    level: float = 0.0
    sweep: str = "none"
    sweep_value: float = 0.0
    scene_params: dict = field(default_factory=dict)
    size: tuple[int, int] = (256, 256)
    role: str = "eval"  # "eval" (reported) or "tune" (tuning seeds, never reported)
    before: tuple = ()
    after: tuple = ()
    degradation_options: tuple = ()

    def to_dict(self) -> dict:
        """The case as plain data (the cache keys' inputs): the chain fields only when
        given, so that a case without them keeps the key it had before they existed."""
        d = asdict(self)
        d["size"] = list(self.size)
        for name in _CHAIN_FIELDS:
            if not d[name]:
                del d[name]
        return d

    def degradation_seed(self) -> int:
        """Seed of the degradation's noise: independent of the scene's, stable across runs."""
        return degradation_seed(self.seed, self.degradation, stream=1)

    def steps(self) -> list[tuple[str, float, dict, int]]:
        """The image degradations of the case in order, ``(kind, level, options, seed)``
        each: ``before``, its own (unless clean or a scene degradation), ``after``. A chain
        step's seed is :func:`degradation_seed` of ``"before<i>:<kind>"`` (or ``after``),
        ``i`` its place among the chain's image steps: every step draws its own noise,
        stable across runs and whoever renders the case."""
        own = []
        if self.degradation not in ("none", *SCENE_DEGRADATIONS) and self.level != 0:
            options = dict(self.degradation_options)
            own = [(self.degradation, self.level, options, self.degradation_seed())]
        return [*self._chain("before"), *own, *self._chain("after")]

    def _chain(self, name: str) -> list[tuple[str, float, dict, int]]:
        return [
            (kind, level, dict(options), degradation_seed(self.seed, f"{name}{i}:{kind}", stream=1))
            for i, (kind, level, options) in enumerate(getattr(self, name))
        ]


def degradation_seed(seed: int, degradation: str, *, stream: int) -> int:
    """The seed of a degradation's noise, from the scene's ``seed`` and the degradation's
    name: independent of the scene's own draws and stable across runs. ``stream`` keeps
    the noise of different users apart (1: a case's image, 2: a walk's frames).

    Examples
    --------
    >>> degradation_seed(0, "low_light", stream=1) != degradation_seed(0, "low_light", stream=2)
    True
    """
    kind = zlib.crc32(degradation.encode())
    return int(np.random.SeedSequence([seed, kind, stream]).generate_state(1)[0])


def build_cases(profile: Profile, *, role: str = "eval") -> list[Case]:
    """Every case of ``profile`` for ``role``: "eval" (``seeds``, every group) or
    "tune" (``tuning_seeds``, the groups marked ``tune``)."""
    if role not in ("eval", "tune"):
        raise ValueError(f"Invalid role. Should be 'eval' or 'tune'. Got: {role!r}")
    seeds = profile.seeds if role == "eval" else profile.tuning_seeds
    cases = []
    for group in profile.scenes:
        if role == "tune" and not group.tune:
            continue
        sweep_name, sweep_values = group.sweep if group.sweep else ("none", (0.0,))
        # A chain's scene degradations are scene parameters; its image steps the case's.
        scene_steps = {
            kind: level
            for kind, level, _ in group.before + group.after
            if kind in SCENE_DEGRADATIONS
        }
        before, after = (
            tuple(step for step in chain if step[0] not in SCENE_DEGRADATIONS)
            for chain in (group.before, group.after)
        )
        for shape in group.shapes:
            for value in sweep_values:
                params = dict(group.params)
                if group.contour != "inner4":
                    params["contour"] = group.contour
                if sweep_name != "none":
                    params[sweep_name] = value
                params.update(scene_steps)
                for kind, levels in group.degradations:
                    for level in levels:
                        # Options only where the degradation applies: level 0 is clean.
                        options = group.degradation_options.get(kind, ()) if level else ()
                        for seed in seeds:
                            cases.append(
                                Case(
                                    group=group.group,
                                    shape=shape,
                                    seed=seed,
                                    degradation=kind,
                                    level=float(level),
                                    sweep=sweep_name,
                                    sweep_value=float(value),
                                    scene_params=params,
                                    size=profile.size,
                                    role=role,
                                    before=before,
                                    after=after,
                                    degradation_options=options,
                                )
                            )
    return cases


class SceneError(ValueError):
    """A case's scene that cannot be made for its seed's draws (a profile's load checks
    what the seed does not decide): ``SceneError(group, message)``, the message naming the
    shape, the seed and the scene's error; the runner adds the profile and its group."""

    def __str__(self) -> str:
        return self.args[1]


def render_case(case: Case):
    """The scene of ``case`` and its degraded image: ``(scene, image)``.

    A scene degradation (:data:`SCENE_DEGRADATIONS`) is the scene parameter of its name
    at the case's level: the scene's image and its ground truth both carry it. The image
    then goes through :meth:`Case.steps` in order, each with its own seed.
    """
    params = dict(case.scene_params)
    if case.degradation in SCENE_DEGRADATIONS:
        params[case.degradation] = case.level
    try:
        scene = synthetic.make_scene(case.shape, size=case.size, seed=case.seed, **params)
    except ValueError as exc:
        raise SceneError(case.group, f"shape {case.shape!r}, seed {case.seed}: {exc}") from None
    image = scene.image
    for kind, level, options, seed in case.steps():
        image = synthetic.degrade(image, kind, level, seed=seed, **options)
    return scene, image
