"""Cases: the scenes a profile asks for, one code path for every executor.

A case is everything that determines one scene: its group, shape, scene parameters
(with the group's ground-truth ``contour`` when it is not the default, so that the
default leaves the cache keys of earlier runs as they were), degradation and seed.
``build_cases`` expands a profile's grid in a fixed order, so a run's table has the
same rows in the same order whoever computes them.

A degradation of a profile is either an image degradation (:data:`synthetic.DEGRADATIONS`,
the ground truth unchanged) or a scene degradation (:data:`SCENE_DEGRADATIONS`): a scene
parameter that moves the geometry, so the ground truth moves with it, exactly.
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
    ``moves_geometry`` (a scene degradation: the ground truth moves with it)."""
    scene = SCENE_DEGRADATIONS.get(kind)
    spec = scene or synthetic.DEGRADATIONS[kind]
    return {
        "unit": spec.unit,
        "range": [0, spec.maximum],
        "description": spec.description,
        "moves_geometry": scene is not None,
    }


@dataclass(frozen=True)
class Case:
    """One scene of the grid."""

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

    def to_dict(self) -> dict:
        d = asdict(self)
        d["size"] = list(self.size)
        return d

    def degradation_seed(self) -> int:
        """Seed of the degradation's noise: independent of the scene's, stable across runs."""
        return degradation_seed(self.seed, self.degradation, stream=1)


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
        for shape in group.shapes:
            for value in sweep_values:
                params = dict(group.params)
                if group.contour != "inner4":
                    params["contour"] = group.contour
                if sweep_name != "none":
                    params[sweep_name] = value
                for kind, levels in group.degradations:
                    for level in levels:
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
    at the case's level: the scene's image and its ground truth both carry it.
    """
    params = dict(case.scene_params)
    if case.degradation in SCENE_DEGRADATIONS:
        params[case.degradation] = case.level
    try:
        scene = synthetic.make_scene(case.shape, size=case.size, seed=case.seed, **params)
    except ValueError as exc:
        raise SceneError(case.group, f"shape {case.shape!r}, seed {case.seed}: {exc}") from None
    if case.degradation in ("none", *SCENE_DEGRADATIONS) or case.level == 0:
        return scene, scene.image
    image = synthetic.degrade(
        scene.image, case.degradation, case.level, seed=case.degradation_seed()
    )
    return scene, image
