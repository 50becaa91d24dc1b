"""Cases: the scenes a profile asks for, one code path for every executor.

A case is everything that determines one scene: its group, shape, scene parameters
(with the group's ground-truth ``contour`` when it is not the default, so that the
default leaves the cache keys of earlier runs as they were), degradation and seed.
``build_cases`` expands a profile's grid in a fixed order, so a run's table has the
same rows in the same order whoever computes them.
"""

from __future__ import annotations

import zlib
from dataclasses import asdict, dataclass, field

import numpy as np

import synthetic

from .profiles import Profile

__all__ = ["Case", "build_cases", "render_case"]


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
        kind = zlib.crc32(self.degradation.encode())
        return int(np.random.SeedSequence([self.seed, kind, 1]).generate_state(1)[0])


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


def render_case(case: Case):
    """The scene of ``case`` and its degraded image: ``(scene, image)``."""
    scene = synthetic.make_scene(case.shape, size=case.size, seed=case.seed, **case.scene_params)
    if case.degradation == "none" or case.level == 0:
        return scene, scene.image
    image = synthetic.degrade(
        scene.image, case.degradation, case.level, seed=case.degradation_seed()
    )
    return scene, image
