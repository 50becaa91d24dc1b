"""A profile's ``[[methods]]``: each a registered detector with a unique label, its
parameters checked against what its class declares (``check_params``), and, with
``tune``, a tuning space of at least ``tune_budget`` settings, every one a valid
detector. No detector is built."""

from __future__ import annotations

from bench_common.naming import unknown_name_error
from benchmarks.running.profiles.fields import check_keys, fail, file_name
from benchmarks.running.profiles.types import MethodSpec

__all__ = ["method_specs"]

_METHOD_KEYS = {"name", "label", "params", "tune"}


def method_specs(tables, tune_budget: int, source: str) -> tuple[MethodSpec, ...]:
    """The ``[[methods]]`` array ``tables``, every key checked."""
    from baselines import available

    registered = available()
    methods, labels = [], set()
    if not isinstance(tables, list) or not tables:
        raise fail(source, "'methods' should be a non-empty array of tables ([[methods]])")
    for i, table in enumerate(tables):
        where = f"methods[{i}]"
        if not isinstance(table, dict):
            raise fail(source, f"{where} should be a table. Got: {table!r}")
        check_keys(table, _METHOD_KEYS, where, source)
        mname = table.get("name")
        if mname not in registered:
            raise fail(source, f"{where}: {unknown_name_error('method', mname, registered)}")
        label = file_name(table.get("label", mname), f"{where}.label", source)
        if label in labels:
            raise fail(source, f"{where}: 'label' should be unique. Got: {label!r}")
        labels.add(label)
        params = table.get("params", {})
        if not isinstance(params, dict):
            raise fail(source, f"{where}: 'params' should be a table. Got: {params!r}")
        tune = table.get("tune", False)
        if not isinstance(tune, bool):
            raise fail(source, f"{where}: 'tune' should be true or false. Got: {tune!r}")
        _check_method_params(mname, params, tune, tune_budget, where, source)
        methods.append(MethodSpec(mname, label, params, tune))
    return tuple(methods)


# Parameters are checked against what the detector's class declares, once here, without
# building a detector, so that a bad value fails before any work starts, with the file and
# the table in the message.


def _check_method_params(
    name: str, params: dict, tune: bool, budget: int, where: str, source: str
) -> None:
    from baselines import detector_class

    cls = detector_class(name)
    try:
        checked = cls.check_params(params)
    except ValueError as exc:
        raise fail(source, f"{where}.params: {exc}") from None
    if tune and not cls.can_tune():
        raise fail(source, f"{where}: 'tune' is true, but method {name!r} has nothing to tune")
    if tune:
        limit = cls.tune_limit(checked)
        if budget > limit:
            raise fail(
                source,
                f"'tune_budget' should be at most {limit} for {where} (method {name!r}, "
                f"params {params!r}), whose tuning space has {limit} distinct settings. "
                f"Got: {budget!r}",
            )
        try:  # every setting of the tuned protocol is a valid detector
            for setting in cls.tune_settings(checked, budget):
                cls.check_params({**checked, **setting})
        except ValueError as exc:
            raise fail(source, f"{where}: tuning space: {exc}") from None
