"""A profile's ``[optimizers]`` section: the optimisers and fitnesses of
:mod:`csm.optimize` compared on the same scenes, seed and budget, the budget within
csm.optimize's limits (written to ``optimizers.json`` by
:mod:`benchmarks.studies.optimizer_comparison`)."""

from __future__ import annotations

from bench_common.naming import unknown_name_error
from benchmarks.running.profiles.fields import check_keys, fail, int_list
from benchmarks.running.profiles.types import OptimizerSpec

__all__ = ["optimizer_spec"]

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
        raise fail(
            source, f"{where!r} should be a non-empty list of distinct names. Got: {value!r}"
        )
    for name in value:
        if not isinstance(name, str) or name not in allowed:
            raise fail(source, f"{where}: {unknown_name_error(what, name, allowed)}")
    return tuple(value)


def optimizer_spec(table, tuning_seeds, seeds, source: str) -> OptimizerSpec:
    """The ``[optimizers]`` section, every key checked (the limits are csm.options'); its
    scene seeds (default ``tuning_seeds``) must not be evaluation ``seeds``."""
    import synthetic
    from csm.options import FITNESSES, LIMITS, OPTIMIZERS

    if not isinstance(table, dict):
        raise fail(source, f"'optimizers' should be a table ([optimizers]). Got: {table!r}")
    check_keys(table, _OPTIMIZER_KEYS, "[optimizers]", source)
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
            raise fail(source, f"'optimizers.{key}' should be an integer {rule}. Got: {value!r}")
        numbers[key] = value
    scene_seeds = int_list(
        table.get("scene_seeds", list(tuning_seeds)), "optimizers.scene_seeds", source
    )
    if set(scene_seeds) & set(seeds):
        raise fail(
            source,
            f"'optimizers.scene_seeds' must not overlap 'seeds' (optimising on evaluation "
            f"data). Got: {sorted(set(scene_seeds) & set(seeds))}",
        )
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
        scene_seeds=scene_seeds,
        **numbers,
    )
