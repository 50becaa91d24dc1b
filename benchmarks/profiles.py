"""Benchmark profiles: the grid of a run, read from a TOML file.

A profile names the methods, the scenes, the degradations and the seeds. The shipped
profiles are ``quick`` (CI, a few minutes) and ``full`` (the numbers worth quoting);
``csm-bench run --profile PATH.toml`` takes any file of the same form. Every key is
checked: an unknown or mistyped key is an error naming the key and the file.

Format::

    name = "quick"
    description = "..."
    size = [128, 128]              # rows, columns of every scene
    seeds = [0, 1, 2]              # evaluation seeds
    tuning_seeds = [100, 101]      # seeds for the tuned protocol (never evaluated)
    max_dist = 1.0                 # tolerance of the boundary metrics, pixels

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
    degradations = { gaussian_noise = [0, 10, 20], blur = [1, 2] }
    tune = true                    # optional: the tuned protocol tunes on this group
"""

from __future__ import annotations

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

__all__ = ["MethodSpec", "Profile", "SceneGroup", "load_profile", "profile_names"]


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

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "description": self.description,
            "size": list(self.size),
            "seeds": list(self.seeds),
            "tuning_seeds": list(self.tuning_seeds),
            "max_dist": self.max_dist,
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
                }
                for g in self.scenes
            ],
            "source": self.source,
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
}
_METHOD_KEYS = {"name", "label", "params", "tune"}
_SCENE_KEYS = {"group", "shapes", "params", "sweep", "degradations", "tune"}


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
        if isinstance(v, bool) or not isinstance(v, (int, float)) or v < 0:
            raise _fail(source, f"{key!r} should hold numbers >= 0. Got: {v!r}")
    return tuple(float(v) for v in value)


# Parameters are checked by the code that uses them, once here, so that a bad value
# fails before any work starts, with the file and the table in the message.


def _check_method_params(name: str, params: dict, tune: bool, where: str, source: str) -> None:
    import baselines

    try:
        detector = baselines.get(name, **params)
    except ValueError as exc:
        raise _fail(source, f"{where}.params: {exc}") from None
    if tune and detector.tune_param is None:
        raise _fail(source, f"{where}: 'tune' is true, but method {name!r} has nothing to tune")


def _check_scene_params(shapes, params, sweep, size, where: str, source: str) -> None:
    import synthetic

    values = [None] if sweep is None else list(sweep[1])
    for shape in shapes:
        for value in values:
            scene_params = dict(params) if value is None else {**params, sweep[0]: value}
            key = "params" if value is None else f"sweep.{sweep[0]} = {value!r}"
            try:
                synthetic.make_scene(shape, size=size, seed=0, **scene_params)
            except ValueError as exc:
                raise _fail(source, f"{where}.{key} (shape {shape!r}): {exc}") from None


def _check_levels(kind: str, levels, key: str, source: str) -> None:
    import numpy as np

    import synthetic

    if kind == "none":
        return
    probe = np.zeros((8, 8), np.uint8)
    for level in levels:
        try:
            synthetic.degrade(probe, kind, level)
        except ValueError as exc:
            raise _fail(source, f"{key!r}: {exc}") from None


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
    tuning_seeds = _int_list(data.get("tuning_seeds", [1000]), "tuning_seeds", source)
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
        _check_method_params(mname, params, tune, where, source)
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
            if not isinstance(shape, str) or shape not in synthetic.SHAPES:
                raise _fail(
                    source, f"{where}: {unknown_name_error('shape', shape, synthetic.SHAPES)}"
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
        degradations = table.get("degradations", {"none": [0]})
        if not isinstance(degradations, dict) or not degradations:
            raise _fail(
                source,
                f"{where}: 'degradations' should be a non-empty table. Got: {degradations!r}",
            )
        degs = []
        for kind, levels in degradations.items():
            if kind != "none" and kind not in synthetic.DEGRADATIONS:
                raise _fail(
                    source,
                    f"{where}: {unknown_name_error('degradation', kind, [*synthetic.DEGRADATIONS, 'none'])}",
                )
            degs.append((kind, _levels(levels, f"{where}.degradations.{kind}", source)))
            _check_levels(kind, degs[-1][1], f"{where}.degradations.{kind}", source)
        tune = table.get("tune", False)
        if not isinstance(tune, bool):
            raise _fail(source, f"{where}: 'tune' should be true or false. Got: {tune!r}")
        _check_scene_params(shapes, params, sweep, (size[0], size[1]), where, source)
        groups.append(SceneGroup(group, tuple(shapes), params, sweep, tuple(degs), tune))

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
    )
