"""A profile's ``[[scenes]]`` groups and the ``degradations`` of a group or a sequence.

A group's shapes are synthetic's scenes, its ``params`` and ``sweep`` values are checked
against synthetic's declared scene parameters at the profile's size, its ``contour``
against :data:`synthetic.CONTOURS`; a degradation is one of :data:`synthetic.DEGRADATIONS`
with its levels in range, or a scene degradation
(:data:`benchmarks.running.cases.SCENE_DEGRADATIONS`, which moves the geometry) on a group
whose scenes take it. A group's ``before`` and ``after`` chains are arrays of steps
``{ kind = ..., level = ..., <option> = ... }`` that every case of the group goes through
before and after its own degradation, and ``degradation_options`` gives the options of the
degradations it sweeps (``{ kind = { option = value } }``, :func:`synthetic.check_options`).
No scene is rendered.
"""

from __future__ import annotations

import math

from bench_common.naming import unknown_name_error
from benchmarks.running.profiles.fields import check_keys, fail, file_name
from benchmarks.running.profiles.types import SceneGroup

__all__ = ["degradations", "scene_groups"]

_SCENE_KEYS = {
    "group",
    "shapes",
    "params",
    "sweep",
    "degradations",
    "tune",
    "contour",
    "before",
    "after",
    "degradation_options",
}


def scene_groups(tables, size: tuple[int, int], source: str) -> tuple[SceneGroup, ...]:
    """The ``[[scenes]]`` array ``tables``, every key checked, for scenes of ``size``."""
    import synthetic

    groups, group_names = [], set()
    if not isinstance(tables, list) or not tables:
        raise fail(source, "'scenes' should be a non-empty array of tables ([[scenes]])")
    for i, table in enumerate(tables):
        where = f"scenes[{i}]"
        if not isinstance(table, dict):
            raise fail(source, f"{where} should be a table. Got: {table!r}")
        check_keys(table, _SCENE_KEYS, where, source)
        group = file_name(table.get("group", f"group{i}"), f"{where}.group", source)
        if group in group_names:
            raise fail(source, f"{where}: 'group' should be unique. Got: {group!r}")
        group_names.add(group)
        shapes = table.get("shapes")
        if not isinstance(shapes, list) or not shapes:
            raise fail(source, f"{where}: 'shapes' should be a non-empty list. Got: {shapes!r}")
        for shape in shapes:
            if not isinstance(shape, str) or shape not in synthetic.SCENES:
                raise fail(
                    source, f"{where}: {unknown_name_error('shape', shape, synthetic.SCENES)}"
                )
        if len(set(shapes)) < len(shapes):
            raise fail(source, f"{where}: 'shapes' has repeated shapes. Got: {shapes!r}")
        params = table.get("params", {})
        if not isinstance(params, dict):
            raise fail(source, f"{where}: 'params' should be a table. Got: {params!r}")
        sweep = table.get("sweep")
        if sweep is not None:
            if not isinstance(sweep, dict) or len(sweep) != 1:
                raise fail(
                    source, f"{where}: 'sweep' should hold exactly one parameter. Got: {sweep!r}"
                )
            ((pname, values),) = sweep.items()
            if not isinstance(values, list) or not values:
                raise fail(
                    source, f"{where}: sweep {pname!r} should be a non-empty list. Got: {values!r}"
                )
            if any(v in values[:k] for k, v in enumerate(values)):  # 0 and 0.0 alike
                raise fail(source, f"{where}: sweep {pname!r} has repeated values. Got: {values!r}")
            if pname in params:
                raise fail(
                    source,
                    f"{where}: {pname!r} is in both 'params' and 'sweep'; give it once. "
                    f"Got: params.{pname} = {params[pname]!r}",
                )
            sweep = (pname, tuple(values))
        degs = degradations(table, where, source, shapes=shapes)
        before, after = _chains(table, degs, shapes, params, sweep, where, source)
        options = _degradation_options(table, degs, where, source)
        tune = table.get("tune", False)
        if not isinstance(tune, bool):
            raise fail(source, f"{where}: 'tune' should be true or false. Got: {tune!r}")
        contour = _contour(table, params, sweep, where, source)
        _check_scene_params(shapes, params, sweep, size, where, source)
        groups.append(
            SceneGroup(
                group,
                tuple(shapes),
                params,
                sweep,
                tuple(degs),
                tune,
                contour,
                before=before,
                after=after,
                degradation_options=options,
            )
        )
    return tuple(groups)


def _chains(table: dict, degs, shapes, params, sweep, where: str, source: str) -> tuple:
    """A group's ``before`` and ``after`` chains: ``((kind, level, options), ...)`` each,
    every step checked (:func:`_step`). A scene degradation in a chain is a scene parameter
    of every case's scene, rendered before every image step: in ``before`` only, on scenes
    that take it, in the chains once, and neither swept by the group nor in its ``params``
    or ``sweep``."""
    from benchmarks.running.cases import SCENE_DEGRADATIONS

    swept = {kind for kind, _ in degs} | ({sweep[0]} if sweep is not None else set())
    seen, chains = set(), []
    for name in ("before", "after"):
        steps = table.get(name, [])
        if not isinstance(steps, list):
            raise fail(
                source,
                f"'{where}.{name}' should be an array of steps "
                f'({{ kind = "low_light", level = 4 }}, ...). Got: {steps!r}',
            )
        chain = []
        for j, step in enumerate(steps):
            key = f"{where}.{name}[{j}]"
            kind, level, options = _step(step, key, source)
            if kind in SCENE_DEGRADATIONS:
                if name == "after":
                    raise fail(
                        source,
                        f"'{key}.kind': {kind!r} is a scene degradation; it acts on the "
                        "scene, before every image step, so it belongs in 'before'",
                    )
                if kind in swept:
                    raise fail(
                        source,
                        f"'{key}.kind': {kind!r} is also swept by the group ('degradations' "
                        "or 'sweep'); a scene degradation is one parameter of the scene, "
                        "give it once",
                    )
                if kind in seen:
                    raise fail(
                        source,
                        f"'{key}.kind': {kind!r} is in the group's chains twice; give it once",
                    )
                seen.add(kind)
                _check_scene_degradation(kind, (level,), shapes, params, f"{key}.level", source)
            chain.append((kind, level, options))
        chains.append(tuple(chain))
    return tuple(chains)


def _step(step, key: str, source: str) -> tuple:
    """One step of a chain at ``key``, ``{ kind, level }`` or ``{ kind, level, options =
    { name = value } }``: ``(kind, level, options)``, the options the step gives as sorted
    ``(name, value)`` pairs."""
    import synthetic
    from benchmarks.running.cases import SCENE_DEGRADATIONS

    if not isinstance(step, dict):
        raise fail(
            source,
            f'{key!r} should be a table {{ kind = "low_light", level = 4 }}. Got: {step!r}',
        )
    kinds = [*synthetic.DEGRADATIONS, *SCENE_DEGRADATIONS]
    if "kind" not in step:
        raise fail(source, f"{key!r} should name its degradation as 'kind'. Got: {step!r}")
    kind = step["kind"]
    if not isinstance(kind, str) or kind not in kinds:
        raise fail(source, f"'{key}.kind': {unknown_name_error('degradation', kind, kinds)}")
    if "level" not in step:
        raise fail(source, f"{key!r} should give the level of {kind} as 'level'. Got: {step!r}")
    extra = sorted(set(step) - {"kind", "level", "options"})
    if extra:
        error = unknown_name_error("key", extra[0], ["kind", "level", "options"])
        hint = ""
        if kind in synthetic.DEGRADATIONS and extra[0] in synthetic.DEGRADATIONS[kind].options:
            hint = f"; give the options of {kind} as options = {{ {extra[0]} = ... }}"
        raise fail(source, f"{key!r}: {error}{hint}")
    (level,) = _levels([step["level"]], f"{key}.level", source)
    if level == 0:
        raise fail(
            source,
            f"'{key}.level': level 0 of {kind} does nothing (the image as it is); give a "
            f"level > 0 or remove the step. Got: {level!r}",
        )
    if kind in SCENE_DEGRADATIONS:  # its level is checked with the group's scenes
        check_keys(step, {"kind", "level"}, key, source)  # a scene degradation has no options
        return kind, level, ()
    _check_levels(kind, (level,), f"{key}.level", source)
    given = step.get("options", {})
    if not isinstance(given, dict) or "options" in step and not given:
        raise fail(
            source,
            f"'{key}.options' should be a non-empty table {{ option = value }}, e.g. "
            f"{{ angle = 30 }}. Got: {given!r}",
        )
    return kind, level, _options(kind, given, f"{key}.options", source)


def _options(kind: str, given: dict, key: str, source: str) -> tuple:
    """The options ``given`` for degradation ``kind`` at ``key``, each checked by
    :func:`synthetic.check_options` (the error names ``key.<option>``): the given ones,
    their checked values, no defaults filled in (a kind gaining an option leaves the cases
    that do not give it as they were), as sorted ``(name, value)`` pairs."""
    import synthetic

    options = []
    for name, value in given.items():
        try:
            checked = synthetic.check_options(kind, {name: value})
        except ValueError as exc:
            raise fail(source, f"'{key}.{name}': {exc}") from None
        options.append((name, checked[name]))
    return tuple(sorted(options))


def _degradation_options(table: dict, degs, where: str, source: str) -> dict:
    """``degradation_options``: ``{kind: ((name, value), ...)}`` for kinds the group sweeps."""
    import synthetic

    given = table.get("degradation_options", {})
    key = f"{where}.degradation_options"
    if not isinstance(given, dict):
        raise fail(
            source,
            f"{key!r} should be a table {{ kind = {{ option = value }} }}. Got: {given!r}",
        )
    swept = [kind for kind, _ in degs if kind in synthetic.DEGRADATIONS]
    options = {}
    for kind, values in given.items():
        if not swept:
            raise fail(
                source,
                f"'{key}.{kind}': the group sweeps no image degradation, so it takes no "
                f"degradation options. Got: {values!r}",
            )
        if kind not in swept:
            error = unknown_name_error(
                "degradation", kind, swept, context=" among the image degradations it sweeps"
            )
            raise fail(source, f"'{key}.{kind}': {error}")
        if not isinstance(values, dict):
            raise fail(
                source, f"'{key}.{kind}' should be a table {{ option = value }}. Got: {values!r}"
            )
        if not values:
            takes = synthetic.DEGRADATIONS[kind].options
            why = "the table is empty" if takes else f"{kind} takes no options"
            raise fail(source, f"'{key}.{kind}': {why}; remove it. Got: {values!r}")
        options[kind] = _options(kind, values, f"{key}.{kind}", source)
    return options


# Scene parameters are checked against synthetic's declared ranges, once here, without
# rendering a scene, so that a bad value fails before any work starts, with the file and
# the table in the message.


def _check_scene_params(shapes, params, sweep, size, where: str, source: str) -> None:
    import synthetic

    for key, instead in (("size", "the profile's 'size'"), ("seed", "the profile's 'seeds'")):
        if key in params or (sweep is not None and sweep[0] == key):
            raise fail(source, f"{where}: {key!r} is not a scene parameter here; give {instead}")
    values = [None] if sweep is None else list(sweep[1])
    for shape in shapes:
        for value in values:
            scene_params = dict(params) if value is None else {**params, sweep[0]: value}
            key = "params" if value is None else f"sweep.{sweep[0]} = {value!r}"
            try:
                synthetic.check_scene_params(shape, size=size, **scene_params)
            except ValueError as exc:
                raise fail(source, f"{where}.{key} (shape {shape!r}): {exc}") from None


def _contour(table: dict, params: dict, sweep, where: str, source: str) -> str:
    import synthetic

    if "contour" in params or (sweep is not None and sweep[0] == "contour"):
        raise fail(source, f"{where}: give the ground-truth definition as the 'contour' key")
    contour = table.get("contour", "inner4")
    if not isinstance(contour, str) or contour not in synthetic.CONTOURS:
        error = unknown_name_error("contour", contour, synthetic.CONTOURS)
        raise fail(source, f"{where}: {error}")
    return contour


def degradations(table: dict, where: str, source: str, *, shapes=None) -> tuple:
    """A scene group's or a sequence's ``degradations``: ``((kind, levels), ...)``.

    A scene degradation (:data:`benchmarks.running.cases.SCENE_DEGRADATIONS`) is allowed in a
    scene group only (``shapes``, the group's).
    """
    import synthetic
    from benchmarks.running.cases import SCENE_DEGRADATIONS  # cases imports this package

    given = table.get("degradations", {"none": [0]})
    if not isinstance(given, dict) or not given:
        raise fail(
            source,
            f"{where}: 'degradations' should be a non-empty table. Got: {given!r}",
        )
    kinds = [*synthetic.DEGRADATIONS, *SCENE_DEGRADATIONS, "none"]
    degs = []
    for kind, levels in given.items():
        if kind not in kinds:
            raise fail(source, f"{where}: {unknown_name_error('degradation', kind, kinds)}")
        key = f"{where}.degradations.{kind}"
        degs.append((kind, _levels(levels, key, source)))
        if kind == "none" and degs[-1][1] != (0.0,):
            raise fail(source, f"{key!r} should be [0] (the clean scene). Got: {levels!r}")
        if kind in SCENE_DEGRADATIONS:
            _check_scene_degradation(
                kind, degs[-1][1], shapes, table.get("params", {}), key, source
            )
        else:
            _check_levels(kind, degs[-1][1], key, source)
    return tuple(degs)


def _levels(value, key: str, source: str) -> tuple[float, ...]:
    if not isinstance(value, list) or not value:
        raise fail(source, f"{key!r} should be a non-empty list of numbers. Got: {value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0 <= v < math.inf:
            raise fail(source, f"{key!r} should hold finite numbers >= 0. Got: {v!r}")
    if len(set(value)) < len(value):
        raise fail(source, f"{key!r} should hold distinct levels. Got: {value!r}")
    return tuple(float(v) for v in value)


def _check_levels(kind: str, levels, key: str, source: str) -> None:
    import synthetic

    if kind == "none":
        return
    for level in levels:
        try:
            synthetic.check_level(kind, level)
        except ValueError as exc:
            raise fail(source, f"{key!r}: {exc}") from None


def _check_scene_degradation(kind: str, levels, shapes, params, key: str, source: str) -> None:
    """A scene degradation's levels within its range, in a scene group (``shapes``, None
    elsewhere) of scenes that take it, and not fixed by the group's ``params`` as well."""
    from benchmarks.running.cases import SCENE_DEGRADATIONS

    spec = SCENE_DEGRADATIONS[kind]
    if shapes is None:
        raise fail(source, f"{key!r}: {kind} is a scene degradation, for [[scenes]] groups only")
    for level in levels:
        if level > spec.maximum:
            raise fail(
                source,
                f"{key!r}: Invalid level for {kind}. Should be a number in [0, "
                f"{spec.maximum:g}] ({spec.unit}). Got: {level:g}",
            )
    for shape in shapes:
        if shape not in spec.shapes:
            raise fail(
                source,
                f"{key!r}: shape {shape!r} does not take {kind} = {max(levels):g} (a scene "
                f"parameter of {', '.join(spec.shapes)} only)",
            )
    if isinstance(params, dict) and kind in params:
        raise fail(source, f"{key!r}: {kind!r} is in the group's params too; give it once")
