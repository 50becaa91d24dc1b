"""A profile read from its TOML file, by shipped name or path (:func:`load_profile`): the
text, the top-level keys (name, size, seeds, tolerance, tuning budget), then each table
checked by its module (:mod:`.methods`, :mod:`.scenes`, :mod:`.optimizers`,
:mod:`.sequences`), and the tune flags of methods and scene groups against each other.
The shipped profiles are the TOML files of the ``benchmarks/profiles/`` folder
(:func:`profile_names`)."""

from __future__ import annotations

import sys
from importlib import resources
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from bench_common.checks import check_number
from bench_common.naming import unknown_name_error
from benchmarks.running.profiles.fields import check_finite, check_keys, fail, int_list
from benchmarks.running.profiles.methods import method_specs
from benchmarks.running.profiles.optimizers import optimizer_spec
from benchmarks.running.profiles.scenes import scene_groups
from benchmarks.running.profiles.sequences import sequence_specs
from benchmarks.running.profiles.types import Profile

__all__ = ["load_profile", "profile_names"]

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


def profile_names() -> list[str]:
    """Names of the profiles shipped with the package."""
    folder = resources.files("benchmarks") / "profiles"
    return sorted(p.name[:-5] for p in folder.iterdir() if p.name.endswith(".toml"))


def load_profile(profile) -> Profile:
    """Load and validate a profile by shipped name or TOML path.

    Raises
    ------
    ValueError
        For an unknown name, an unreadable or malformed file, or any invalid or
        unknown key, naming the key and the file.
    """
    from baselines.base import MAX_TUNE_BUDGET

    profile = str(profile)
    if profile.endswith(".toml") or "/" in profile or Path(profile).is_file():
        path = Path(profile)
        if not path.is_file():
            raise ValueError(f"Invalid profile: no such file {profile!r}")
        source = str(path)
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as exc:
            raise fail(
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
        raise fail(source, f"not valid TOML: {exc}") from None

    check_keys(data, _TOP_KEYS, "the top level", source)
    for key in ("name", "size", "seeds", "methods", "scenes"):
        if key not in data:
            raise fail(source, f"missing required key {key!r}")
    name = data["name"]
    if not isinstance(name, str) or not name:
        raise fail(source, f"'name' should be a non-empty string. Got: {name!r}")
    size = data["size"]
    if (
        not isinstance(size, list)
        or len(size) != 2
        or any(isinstance(v, bool) or not isinstance(v, int) or v < 8 for v in size)
    ):
        raise fail(source, f"'size' should be [rows, columns], integers >= 8. Got: {size!r}")
    seeds = int_list(data["seeds"], "seeds", source)
    tuning_seeds = int_list(data.get("tuning_seeds", [100]), "tuning_seeds", source)
    if set(seeds) & set(tuning_seeds):
        raise fail(
            source,
            f"'tuning_seeds' must not overlap 'seeds' (tuning on evaluation data). "
            f"Got: {sorted(set(seeds) & set(tuning_seeds))}",
        )
    description = data.get("description", "")
    if not isinstance(description, str):
        raise fail(source, f"'description' should be a string. Got: {description!r}")
    max_dist = data.get("max_dist", 1.0)
    try:  # TOML has nan and inf
        max_dist = check_number(max_dist, name="max_dist", positive=True)
    except ValueError:
        raise fail(source, f"'max_dist' should be a finite number > 0. Got: {max_dist!r}") from None

    tune_budget = data.get("tune_budget", 24)
    if (
        isinstance(tune_budget, bool)
        or not isinstance(tune_budget, int)
        or not 1 <= tune_budget <= MAX_TUNE_BUDGET
    ):
        raise fail(
            source,
            f"'tune_budget' should be an integer in [1, {MAX_TUNE_BUDGET}]. Got: {tune_budget!r}",
        )

    methods = method_specs(data["methods"], tune_budget, source)
    groups = scene_groups(data["scenes"], (size[0], size[1]), source)
    _check_tune_flags(methods, groups, source)
    optimizers = (
        optimizer_spec(data["optimizers"], tuning_seeds, seeds, source)
        if "optimizers" in data
        else None
    )
    sequences = sequence_specs(data.get("sequences", []), size, seeds, source)
    # Last, after the tables' own messages: TOML has nan and inf, metadata.json has not.
    check_finite(data, "", source)
    return Profile(
        name=name,
        description=description,
        size=(size[0], size[1]),
        seeds=seeds,
        tuning_seeds=tuning_seeds,
        max_dist=max_dist,
        methods=methods,
        scenes=groups,
        source=source,
        text=text,
        optimizers=optimizers,
        tune_budget=tune_budget,
        sequences=sequences,
    )


def _check_tune_flags(methods, groups, source: str) -> None:
    """The tuned protocol runs the methods with ``tune`` on the groups with ``tune``: one
    side set without the other would run nothing, silently."""
    methods_tuned = [f"methods[{i}]" for i, m in enumerate(methods) if m.tune]
    groups_tuned = [f"scenes[{i}]" for i, g in enumerate(groups) if g.tune]
    if bool(methods_tuned) == bool(groups_tuned):
        return
    given = ", ".join(methods_tuned or groups_tuned)
    other, table = ("scene group", "[[scenes]]") if methods_tuned else ("method", "[[methods]]")
    raise fail(
        source,
        f"'tune' is true in {given}, but no {other} ({table}) has 'tune' true: the tuned "
        f"protocol would run nothing. Set 'tune = true' on a {other} too, or remove it from "
        f"{given}",
    )
