"""A profile's types: the validated :class:`Profile` and the specs it holds, one per table
of the TOML file (:class:`MethodSpec`, :class:`SceneGroup`, :class:`SequenceSpec`,
:class:`OptimizerSpec`), with the plain-data form written to the results' metadata
(``to_dict``). The checks that build them are in the sibling modules."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["MethodSpec", "OptimizerSpec", "Profile", "SceneGroup", "SequenceSpec", "Step"]


@dataclass(frozen=True)
class MethodSpec:
    """A method of a profile: registry name, display label and parameters."""

    name: str
    label: str
    params: dict = field(default_factory=dict)
    tune: bool = False


#: A step of a group's chain: ``(kind, level, options)``, ``options`` the degradation's
#: options the profile gives, as sorted ``(name, value)`` pairs.
Step = tuple[str, float, tuple[tuple[str, float], ...]]


@dataclass(frozen=True)
class SceneGroup:
    """A group of scenes: shapes x sweep values x degradations.

    Every case goes through the ``before`` steps, then its own degradation at its level
    (with ``degradation_options[kind]``, sorted ``(name, value)`` pairs), then the
    ``after`` steps.
    """

    group: str
    shapes: tuple[str, ...]
    params: dict = field(default_factory=dict)
    sweep: tuple[str, tuple] | None = None
    degradations: tuple[tuple[str, tuple[float, ...]], ...] = (("none", (0.0,)),)
    tune: bool = False
    contour: str = "inner4"
    before: tuple[Step, ...] = ()
    after: tuple[Step, ...] = ()
    degradation_options: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """The group as metadata.json records it; the chains and options only when given
        (the record of a group without them is as it was before they existed)."""
        d = {
            "group": self.group,
            "shapes": list(self.shapes),
            "params": self.params,
            "sweep": None if self.sweep is None else {self.sweep[0]: list(self.sweep[1])},
            "degradations": {k: list(v) for k, v in self.degradations},
            "tune": self.tune,
            "contour": self.contour,
        }
        for name in ("before", "after"):
            steps = getattr(self, name)
            if steps:
                d[name] = [
                    {"kind": k, "level": lv, **({"options": dict(o)} if o else {})}
                    for k, lv, o in steps
                ]
        if self.degradation_options:
            d["degradation_options"] = {k: dict(o) for k, o in self.degradation_options.items()}
        return d


@dataclass(frozen=True)
class SequenceSpec:
    """A walking sequence of a profile (``[[sequences]]``): an obstacle approached for
    ``frames`` frames at ``fps``, on each seed and degradation level."""

    obstacle: str
    frames: int
    fps: float
    seeds: tuple[int, ...]
    size: tuple[int, int]
    params: dict = field(default_factory=dict)
    degradations: tuple[tuple[str, tuple[float, ...]], ...] = (("none", (0.0,)),)

    def to_dict(self) -> dict:
        return {
            "obstacle": self.obstacle,
            "frames": self.frames,
            "fps": self.fps,
            "seeds": list(self.seeds),
            "size": list(self.size),
            "params": self.params,
            "degradations": {k: list(v) for k, v in self.degradations},
        }


@dataclass(frozen=True)
class OptimizerSpec:
    """The optimiser comparison of a profile (``[optimizers]``): every optimiser with every
    fitness on the same scenes, seed and budget."""

    optimizers: tuple[str, ...]
    fitnesses: tuple[str, ...]
    population: int
    generations: int
    configs: int
    seed: int
    shapes: tuple[str, ...]
    scene_seeds: tuple[int, ...]

    def to_dict(self) -> dict:
        return {
            "optimizers": list(self.optimizers),
            "fitnesses": list(self.fitnesses),
            "population": self.population,
            "generations": self.generations,
            "configs": self.configs,
            "seed": self.seed,
            "shapes": list(self.shapes),
            "scene_seeds": list(self.scene_seeds),
        }


@dataclass(frozen=True)
class Profile:
    """A validated profile."""

    name: str
    description: str
    size: tuple[int, int]
    seeds: tuple[int, ...]
    tuning_seeds: tuple[int, ...]
    max_dist: float
    methods: tuple[MethodSpec, ...]
    scenes: tuple[SceneGroup, ...]
    source: str
    text: str
    optimizers: OptimizerSpec | None = None
    tune_budget: int = 24
    sequences: tuple[SequenceSpec, ...] = ()

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "description": self.description,
            "size": list(self.size),
            "seeds": list(self.seeds),
            "tuning_seeds": list(self.tuning_seeds),
            "max_dist": self.max_dist,
            "tune_budget": self.tune_budget,
            "methods": [
                {"name": m.name, "label": m.label, "params": m.params, "tune": m.tune}
                for m in self.methods
            ],
            "scenes": [g.to_dict() for g in self.scenes],
            "source": self.source,
            "optimizers": None if self.optimizers is None else self.optimizers.to_dict(),
            "sequences": [q.to_dict() for q in self.sequences],
        }
