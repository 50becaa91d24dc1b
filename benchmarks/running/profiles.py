"""Benchmark profiles: the grid of a run, read from a TOML file.

A profile names the methods, the scenes, the degradations and the seeds. The shipped
profiles are ``quick`` (CI, a few minutes), ``full`` (the numbers worth quoting) and
``wearable`` (the street obstacles under body-camera conditions, and walks);
``csm-bench run --profile PATH.toml`` takes any file of the same form. Every key is
checked: an unknown or mistyped key is an error naming the key and the file.

Format::

    name = "quick"
    description = "..."
    size = [128, 128]              # rows, columns of every scene
    seeds = [0, 1, 2]              # evaluation seeds
    tuning_seeds = [100, 101]      # seeds for the tuned protocol (never evaluated)
    max_dist = 1.0                 # tolerance of the boundary metrics, pixels
    tune_budget = 24               # parameter settings the tuned protocol scores per method
                                   # (1 to 1000, and at most each tuned method's
                                   # Detector.max_tune_budget(): 951 for canny "median")

    [[methods]]                    # one table per method
    name = "canny"                 # registry name
    label = "canny"                # optional, default the name; unique
    params = { thresholds = "matlab" }
    tune = true                    # optional: also run the tuned protocol

    [[scenes]]                     # one table per scene group
    group = "shapes"
    shapes = ["rectangle", "triangle", "circle"]
    params = {}                    # fixed scene parameters
    sweep = { rotation = [0, 15] } # optional: one scene parameter swept
    degradations = { gaussian_noise = [0, 10, 20], blur = [1, 2] }  # synthetic.DEGRADATIONS;
                                   # or rolling_shutter = [0, 20] on obstacle scenes, which
                                   # moves the geometry (benchmarks.running.cases.SCENE_DEGRADATIONS)
    tune = true                    # optional: the tuned protocol tunes on this group
                                   # (a profile tunes methods and groups, or neither)
    contour = "inner4"             # optional: the ground-truth definition (synthetic.CONTOURS)

    [optimizers]                   # optional: GA vs DE vs random search (optimizers.json)
    optimizers = ["ga", "de", "random"]   # default all of csm.optimize's optimizers
    fitnesses = ["paper", "truth"]        # default both
    population = 50                # budget: population x generations evaluations per run
    generations = 50
    configs = 3                    # CSM configurations optimised together
    seed = 0
    shapes = ["rectangle", "triangle", "circle"]  # the scenes, at the profile's size
    scene_seeds = [100]            # default the tuning seeds

    [[sequences]]                  # optional, one table per walking sequence
    obstacle = "stairs_up"         # a street obstacle (synthetic.obstacles.OBSTACLES)
    frames = 30                    # frames of the walk (synthetic.walk.make_sequence)
    fps = 30.0                     # optional, frames per second (default 30)
    seeds = [0]                    # optional, default the profile's seeds
    degradations = { low_light = [0, 8] }  # optional, as for scenes (default none = [0])
    params = { size = [240, 320], texture = 1.0 }  # optional: make_street's parameters
                                   # (size default the profile's; not camera nor seed)

Every method of the profile runs, with its profile parameters, on every sequence x
degradation level x seed (:mod:`benchmarks.running.sequence_runner`); the runner writes
``sequences.csv`` and ``sequence_parts.csv`` (:mod:`benchmarks.running.sequences`).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from bench_common.checks import check_number
from bench_common.naming import unknown_name_error

__all__ = [
    "MethodSpec",
    "OptimizerSpec",
    "Profile",
    "SceneGroup",
    "SequenceSpec",
    "load_profile",
    "profile_names",
]


@dataclass(frozen=True)
class MethodSpec:
    """A method of a profile: registry name, display label and parameters."""

    name: str
    label: str
    params: dict = field(default_factory=dict)
    tune: bool = False


@dataclass(frozen=True)
class SceneGroup:
    """A group of scenes: shapes x sweep values x degradations."""

    group: str
    shapes: tuple[str, ...]
    params: dict = field(default_factory=dict)
    sweep: tuple[str, tuple] | None = None
    degradations: tuple[tuple[str, tuple[float, ...]], ...] = (("none", (0.0,)),)
    tune: bool = False
    contour: str = "inner4"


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
            "scenes": [
                {
                    "group": g.group,
                    "shapes": list(g.shapes),
                    "params": g.params,
                    "sweep": None if g.sweep is None else {g.sweep[0]: list(g.sweep[1])},
                    "degradations": {k: list(v) for k, v in g.degradations},
                    "tune": g.tune,
                    "contour": g.contour,
                }
                for g in self.scenes
            ],
            "source": self.source,
            "optimizers": None if self.optimizers is None else self.optimizers.to_dict(),
            "sequences": [q.to_dict() for q in self.sequences],
        }


_TOP_KEYS = {
    "name",
    "description",
    "size",
    "seeds",
    "tuning_seeds",
    "max_dist",
    "methods",
    "scenes",
    "optimizers",
    "tune_budget",
    "sequences",
}
_METHOD_KEYS = {"name", "label", "params", "tune"}
_SCENE_KEYS = {"group", "shapes", "params", "sweep", "degradations", "tune", "contour"}
_SEQUENCE_KEYS = {"obstacle", "frames", "fps", "seeds", "degradations", "params"}


def profile_names() -> list[str]:
    """Names of the profiles shipped with the package."""
    folder = resources.files("benchmarks") / "profiles"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def _fail(source: str, message: str) -> ValueError:
    return ValueError(f"Invalid profile {source}: {message}")


def _check_keys(table: dict, allowed: set, where: str, source: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise _fail(
            source,
            f"unknown key {unknown[0]!r} in {where}. Allowed keys: {', '.join(sorted(allowed))}",
        )


def _int_list(value, key: str, source: str, *, minimum: int = 0) -> tuple[int, ...]:
    if not isinstance(value, list) or not value:
        raise _fail(source, f"{key!r} should be a non-empty list of integers. Got: {value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int) or v < minimum:
            raise _fail(source, f"{key!r} should hold integers >= {minimum}. Got: {v!r}")
    if len(set(value)) != len(value):
        raise _fail(source, f"{key!r} has repeated values. Got: {value!r}")
    return tuple(value)


def _levels(value, key: str, source: str) -> tuple[float, ...]:
    if not isinstance(value, list) or not value:
        raise _fail(source, f"{key!r} should be a non-empty list of numbers. Got: {value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < math.inf:
            raise _fail(source, f"{key!r} should hold finite numbers >= 0. Got: {v!r}")
    if len(set(value)) < len(value):
        raise _fail(source, f"{key!r} should hold distinct levels. Got: {value!r}")
    return tuple(float(v) for v in value)


# Parameters are checked against what the code that uses them declares (a detector's
# class, synthetic's scene parameters), once here, without building a detector or
# rendering a scene, so that a bad value fails before any work starts, with the file
# and the table in the message.


def _check_method_params(
    name: str, params: dict, tune: bool, budget: int, where: str, source: str
) -> None:
    from baselines import detector_class

    cls = detector_class(name)
    try:
        checked = cls.check_params(params)
    except ValueError as exc:
        raise _fail(source, f"{where}.params: {exc}") from None
    if tune and not cls.can_tune():
        raise _fail(source, f"{where}: 'tune' is true, but method {name!r} has nothing to tune")
    if tune:
        limit = cls.tune_limit(checked)
        if budget > limit:
            raise _fail(
                source,
                f"'tune_budget' should be at most {limit} for {where} (method {name!r}, "
                f"params {params!r}), whose tuning space has {limit} distinct settings. "
                f"Got: {budget!r}",
            )
        try:  # every setting of the tuned protocol is a valid detector
            for setting in cls.tune_settings(checked, budget):
                cls.check_params({**checked, **setting})
        except ValueError as exc:
            raise _fail(source, f"{where}: tuning space: {exc}") from None


def _check_tune_flags(methods, groups, source: str) -> None:
    """The tuned protocol runs the methods with ``tune`` on the groups with ``tune``: one
    side set without the other would run nothing, silently."""
    methods_tuned = [f"methods[{i}]" for i, m in enumerate(methods) if m.tune]
    groups_tuned = [f"scenes[{i}]" for i, g in enumerate(groups) if g.tune]
    if bool(methods_tuned) == bool(groups_tuned):
        return
    given = ", ".join(methods_tuned or groups_tuned)
    other, table = ("scene group", "[[scenes]]") if methods_tuned else ("method", "[[methods]]")
    raise _fail(
        source,
        f"'tune' is true in {given}, but no {other} ({table}) has 'tune' true: the tuned "
        f"protocol would run nothing. Set 'tune = true' on a {other} too, or remove it from "
        f"{given}",
    )


def _check_scene_params(shapes, params, sweep, size, where: str, source: str) -> None:
    import synthetic

    for key, instead in (("size", "the profile's 'size'"), ("seed", "the profile's 'seeds'")):
        if key in params or (sweep is not None and sweep[0] == key):
            raise _fail(source, f"{where}: {key!r} is not a scene parameter here; give {instead}")
    values = [None] if sweep is None else list(sweep[1])
    for shape in shapes:
        for value in values:
            scene_params = dict(params) if value is None else {**params, sweep[0]: value}
            key = "params" if value is None else f"sweep.{sweep[0]} = {value!r}"
            try:
                synthetic.check_scene_params(shape, size=size, **scene_params)
            except ValueError as exc:
                raise _fail(source, f"{where}.{key} (shape {shape!r}): {exc}") from None


def _contour(table: dict, params: dict, sweep, where: str, source: str) -> str:
    import synthetic

    if "contour" in params or (sweep is not None and sweep[0] == "contour"):
        raise _fail(source, f"{where}: give the ground-truth definition as the 'contour' key")
    contour = table.get("contour", "inner4")
    if not isinstance(contour, str) or contour not in synthetic.CONTOURS:
        error = unknown_name_error("contour", contour, synthetic.CONTOURS)
        raise _fail(source, f"{where}: {error}")
    return contour


def _check_levels(kind: str, levels, key: str, source: str) -> None:
    import synthetic

    if kind == "none":
        return
    for level in levels:
        try:
            synthetic.check_level(kind, level)
        except ValueError as exc:
            raise _fail(source, f"{key!r}: {exc}") from None


def _degradations(table: dict, where: str, source: str, *, shapes=None) -> tuple:
    """A scene group's or a sequence's ``degradations``: ``((kind, levels), ...)``.

    A scene degradation (:data:`benchmarks.running.cases.SCENE_DEGRADATIONS`) is allowed in a
    scene group only (``shapes``, the group's).
    """
    import synthetic
    from benchmarks.running.cases import SCENE_DEGRADATIONS  # cases imports this module

    degradations = table.get("degradations", {"none": [0]})
    if not isinstance(degradations, dict) or not degradations:
        raise _fail(
            source,
            f"{where}: 'degradations' should be a non-empty table. Got: {degradations!r}",
        )
    kinds = [*synthetic.DEGRADATIONS, *SCENE_DEGRADATIONS, "none"]
    degs = []
    for kind, levels in degradations.items():
        if kind not in kinds:
            raise _fail(source, f"{where}: {unknown_name_error('degradation', kind, kinds)}")
        key = f"{where}.degradations.{kind}"
        degs.append((kind, _levels(levels, key, source)))
        if kind == "none" and degs[-1][1] != (0.0,):
            raise _fail(source, f"{key!r} should be [0] (the clean scene). Got: {levels!r}")
        if kind in SCENE_DEGRADATIONS:
            _check_scene_degradation(
                kind, degs[-1][1], shapes, table.get("params", {}), key, source
            )
        else:
            _check_levels(kind, degs[-1][1], key, source)
    return tuple(degs)


def _check_scene_degradation(kind: str, levels, shapes, params, key: str, source: str) -> None:
    """A scene degradation's levels within its range, in a scene group (``shapes``, None
    elsewhere) of scenes that take it, and not fixed by the group's ``params`` as well."""
    from benchmarks.running.cases import SCENE_DEGRADATIONS

    spec = SCENE_DEGRADATIONS[kind]
    if shapes is None:
        raise _fail(source, f"{key!r}: {kind} is a scene degradation, for [[scenes]] groups only")
    for level in levels:
        if level > spec.maximum:
            raise _fail(
                source,
                f"{key!r}: Invalid level for {kind}. Should be a number in [0, "
                f"{spec.maximum:g}] ({spec.unit}). Got: {level:g}",
            )
    for shape in shapes:
        if shape not in spec.shapes:
            raise _fail(
                source,
                f"{key!r}: shape {shape!r} does not take {kind} = {max(levels):g} (a scene "
                f"parameter of {', '.join(spec.shapes)} only)",
            )
    if isinstance(params, dict) and kind in params:
        raise _fail(source, f"{key!r}: {kind!r} is in the group's params too; give it once")


def _sequence_spec(table, index: int, size, seeds, source: str) -> SequenceSpec:
    """A ``[[sequences]]`` table, every key checked, without rendering a frame: a parameter
    out of range or a walk into the obstacle fails here."""
    from bench_common.checks import check_size
    from synthetic.obstacles import OBSTACLES
    from synthetic.scene import MAX_PIXELS, MIN_SIZE
    from synthetic.walk import check_sequence_params

    where = f"sequences[{index}]"
    if not isinstance(table, dict):
        raise _fail(source, f"{where} should be a table. Got: {table!r}")
    _check_keys(table, _SEQUENCE_KEYS, where, source)
    for key in ("obstacle", "frames"):
        if key not in table:
            raise _fail(source, f"{where}: missing required key {key!r}")
    obstacle = table["obstacle"]
    if not isinstance(obstacle, str) or obstacle not in OBSTACLES:
        raise _fail(source, f"{where}: {unknown_name_error('obstacle', obstacle, OBSTACLES)}")
    frames = table["frames"]
    if isinstance(frames, bool) or not isinstance(frames, int) or frames < 1:
        raise _fail(source, f"{where}: 'frames' should be an integer >= 1. Got: {frames!r}")
    fps = table.get("fps", 30.0)
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not 1 <= fps <= 1000:
        raise _fail(source, f"{where}: 'fps' should be a number in [1, 1000]. Got: {fps!r}")
    params = table.get("params", {})
    if not isinstance(params, dict):
        raise _fail(source, f"{where}: 'params' should be a table. Got: {params!r}")
    for key, instead in (
        ("seed", "the 'seeds' key"),
        ("camera", "none: the walk moves it"),
        ("frames", "the sequence's 'frames' key"),
        ("fps", "the sequence's 'fps' key"),
        ("rolling_shutter", "none: the walk's motion fields know no skew"),
    ):
        if key in params:
            raise _fail(source, f"{where}.params: {key!r} is not a parameter here; give {instead}")
    params = dict(params)
    try:
        size = check_size(params.pop("size", list(size)), minimum=MIN_SIZE, max_pixels=MAX_PIXELS)
    except ValueError as exc:
        raise _fail(source, f"{where}.params.size: {exc}") from None
    try:
        check_sequence_params(obstacle, frames=frames, fps=float(fps), **{**params, "size": size})
    except ValueError as exc:
        raise _fail(source, f"{where}: {exc}") from None
    return SequenceSpec(
        obstacle=obstacle,
        frames=frames,
        fps=float(fps),
        seeds=_int_list(table["seeds"], f"{where}.seeds", source) if "seeds" in table else seeds,
        size=size,
        params=params,
        degradations=_degradations(table, where, source),
    )


_OPTIMIZER_KEYS = {
    "optimizers",
    "fitnesses",
    "population",
    "generations",
    "configs",
    "seed",
    "shapes",
    "scene_seeds",
}


def _names(table: dict, key: str, what: str, default, allowed, source: str) -> tuple[str, ...]:
    """A non-empty list of distinct names from ``allowed``: ``table[key]`` or ``default``."""
    value = table.get(key, list(default))
    where = f"optimizers.{key}"
    if not isinstance(value, list) or not value or len(set(map(str, value))) != len(value):
        raise _fail(
            source, f"{where!r} should be a non-empty list of distinct names. Got: {value!r}"
        )
    for name in value:
        if not isinstance(name, str) or name not in allowed:
            raise _fail(source, f"{where}: {unknown_name_error(what, name, allowed)}")
    return tuple(value)


def _optimizer_spec(table, tuning_seeds, source: str) -> OptimizerSpec:
    """The ``[optimizers]`` section, every key checked (the limits are csm.optimize's)."""
    import synthetic
    from csm.optimize import FITNESSES, LIMITS, OPTIMIZERS

    if not isinstance(table, dict):
        raise _fail(source, f"'optimizers' should be a table ([optimizers]). Got: {table!r}")
    _check_keys(table, _OPTIMIZER_KEYS, "[optimizers]", source)
    numbers = {}
    # Differential evolution needs a population of 5; generations count the first one.
    for key, default, low, high in (
        ("population", 50, 5, LIMITS["population"]),
        ("generations", 50, 1, LIMITS["generations"]),
        ("configs", 3, 1, LIMITS["configs"]),
        ("seed", 0, 0, None),
    ):
        value = table.get(key, default)
        if (
            isinstance(value, bool)
            or not isinstance(value, int)
            or value < low
            or (high is not None and value > high)
        ):
            rule = f">= {low}" if high is None else f"in [{low}, {high}]"
            raise _fail(source, f"'optimizers.{key}' should be an integer {rule}. Got: {value!r}")
        numbers[key] = value
    return OptimizerSpec(
        optimizers=_names(table, "optimizers", "optimizer", OPTIMIZERS, OPTIMIZERS, source),
        fitnesses=_names(table, "fitnesses", "fitness", FITNESSES, FITNESSES, source),
        shapes=_names(
            table,
            "shapes",
            "shape",
            ("rectangle", "triangle", "circle"),
            tuple(synthetic.SHAPES),
            source,
        ),
        scene_seeds=_int_list(
            table.get("scene_seeds", list(tuning_seeds)), "optimizers.scene_seeds", source
        ),
        **numbers,
    )


def load_profile(profile) -> Profile:
    """Load and validate a profile by shipped name or TOML path.

    Raises
    ------
    ValueError
        For an unknown name, an unreadable or malformed file, or any invalid or
        unknown key, naming the key and the file.
    """
    import synthetic
    from baselines import available
    from baselines.registry import MAX_TUNE_BUDGET

    profile = str(profile)
    if profile.endswith(".toml") or "/" in profile or Path(profile).is_file():
        path = Path(profile)
        if not path.is_file():
            raise ValueError(f"Invalid profile: no such file {profile!r}")
        source = str(path)
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            raise _fail(
                source, f"not UTF-8 text (TOML must be): {exc.reason} at byte {exc.start}"
            ) from None
    else:
        names = profile_names()
        if profile not in names:
            raise unknown_name_error("profile", profile, names)
        source = f"'{profile}' (shipped)"
        text = (resources.files("benchmarks") / "profiles" / f"{profile}.toml").read_text("utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise _fail(source, f"not valid TOML: {exc}") from None

    _check_keys(data, _TOP_KEYS, "the top level", source)
    for key in ("name", "size", "seeds", "methods", "scenes"):
        if key not in data:
            raise _fail(source, f"missing required key {key!r}")
    name = data["name"]
    if not isinstance(name, str) or not name:
        raise _fail(source, f"'name' should be a non-empty string. Got: {name!r}")
    size = data["size"]
    if (
        not isinstance(size, list)
        or len(size) != 2
        or any(isinstance(v, bool) or not isinstance(v, int) or v < 8 for v in size)
    ):
        raise _fail(source, f"'size' should be [rows, columns], integers >= 8. Got: {size!r}")
    seeds = _int_list(data["seeds"], "seeds", source)
    tuning_seeds = _int_list(data.get("tuning_seeds", [100]), "tuning_seeds", source)
    if set(seeds) & set(tuning_seeds):
        raise _fail(
            source,
            f"'tuning_seeds' must not overlap 'seeds' (tuning on evaluation data). "
            f"Got: {sorted(set(seeds) & set(tuning_seeds))}",
        )
    max_dist = data.get("max_dist", 1.0)
    try:  # TOML has nan and inf
        max_dist = check_number(max_dist, name="max_dist", positive=True)
    except ValueError:
        raise _fail(
            source, f"'max_dist' should be a finite number > 0. Got: {max_dist!r}"
        ) from None

    tune_budget = data.get("tune_budget", 24)
    if (
        isinstance(tune_budget, bool)
        or not isinstance(tune_budget, int)
        or not 1 <= tune_budget <= MAX_TUNE_BUDGET
    ):
        raise _fail(
            source,
            f"'tune_budget' should be an integer in [1, {MAX_TUNE_BUDGET}]. Got: {tune_budget!r}",
        )

    registered = available()
    methods, labels = [], set()
    if not isinstance(data["methods"], list) or not data["methods"]:
        raise _fail(source, "'methods' should be a non-empty array of tables ([[methods]])")
    for i, table in enumerate(data["methods"]):
        where = f"methods[{i}]"
        if not isinstance(table, dict):
            raise _fail(source, f"{where} should be a table. Got: {table!r}")
        _check_keys(table, _METHOD_KEYS, where, source)
        mname = table.get("name")
        if mname not in registered:
            raise _fail(source, f"{where}: {unknown_name_error('method', mname, registered)}")
        label = table.get("label", mname)
        if not isinstance(label, str) or not label or label in labels:
            raise _fail(
                source, f"{where}: 'label' should be a unique non-empty string. Got: {label!r}"
            )
        labels.add(label)
        params = table.get("params", {})
        if not isinstance(params, dict):
            raise _fail(source, f"{where}: 'params' should be a table. Got: {params!r}")
        tune = table.get("tune", False)
        if not isinstance(tune, bool):
            raise _fail(source, f"{where}: 'tune' should be true or false. Got: {tune!r}")
        _check_method_params(mname, params, tune, tune_budget, where, source)
        methods.append(MethodSpec(mname, label, params, tune))

    groups, group_names = [], set()
    if not isinstance(data["scenes"], list) or not data["scenes"]:
        raise _fail(source, "'scenes' should be a non-empty array of tables ([[scenes]])")
    for i, table in enumerate(data["scenes"]):
        where = f"scenes[{i}]"
        if not isinstance(table, dict):
            raise _fail(source, f"{where} should be a table. Got: {table!r}")
        _check_keys(table, _SCENE_KEYS, where, source)
        group = table.get("group", f"group{i}")
        if not isinstance(group, str) or group in group_names:
            raise _fail(source, f"{where}: 'group' should be a unique string. Got: {group!r}")
        group_names.add(group)
        shapes = table.get("shapes")
        if not isinstance(shapes, list) or not shapes:
            raise _fail(source, f"{where}: 'shapes' should be a non-empty list. Got: {shapes!r}")
        for shape in shapes:
            if not isinstance(shape, str) or shape not in synthetic.SCENES:
                raise _fail(
                    source, f"{where}: {unknown_name_error('shape', shape, synthetic.SCENES)}"
                )
        params = table.get("params", {})
        if not isinstance(params, dict):
            raise _fail(source, f"{where}: 'params' should be a table. Got: {params!r}")
        sweep = table.get("sweep")
        if sweep is not None:
            if not isinstance(sweep, dict) or len(sweep) != 1:
                raise _fail(
                    source, f"{where}: 'sweep' should hold exactly one parameter. Got: {sweep!r}"
                )
            ((pname, values),) = sweep.items()
            if not isinstance(values, list) or not values:
                raise _fail(
                    source, f"{where}: sweep {pname!r} should be a non-empty list. Got: {values!r}"
                )
            sweep = (pname, tuple(values))
        degs = _degradations(table, where, source, shapes=shapes)
        tune = table.get("tune", False)
        if not isinstance(tune, bool):
            raise _fail(source, f"{where}: 'tune' should be true or false. Got: {tune!r}")
        contour = _contour(table, params, sweep, where, source)
        _check_scene_params(shapes, params, sweep, (size[0], size[1]), where, source)
        groups.append(SceneGroup(group, tuple(shapes), params, sweep, tuple(degs), tune, contour))

    _check_tune_flags(methods, groups, source)
    optimizers = (
        _optimizer_spec(data["optimizers"], tuning_seeds, source) if "optimizers" in data else None
    )
    sequences = data.get("sequences", [])
    if not isinstance(sequences, list):
        raise _fail(source, "'sequences' should be an array of tables ([[sequences]])")
    sequences = tuple(
        _sequence_spec(table, i, size, seeds, source) for i, table in enumerate(sequences)
    )
    return Profile(
        name=name,
        description=str(data.get("description", "")),
        size=(size[0], size[1]),
        seeds=seeds,
        tuning_seeds=tuning_seeds,
        max_dist=max_dist,
        methods=tuple(methods),
        scenes=tuple(groups),
        source=source,
        text=text,
        optimizers=optimizers,
        tune_budget=tune_budget,
        sequences=sequences,
    )
