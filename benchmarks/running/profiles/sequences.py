"""A profile's ``[[sequences]]``: walks towards a street obstacle
(:data:`synthetic.obstacles.OBSTACLES`), their frames, rate, seeds, degradations and
street parameters checked against synthetic's walk (:func:`synthetic.walk.check_sequence_params`)
without rendering a frame. The runs and tables they lead to are
:mod:`benchmarks.running.sequence_runner` and :mod:`benchmarks.running.sequences`."""

from __future__ import annotations

from bench_common.naming import unknown_name_error
from benchmarks.running.profiles.fields import check_keys, fail, int_list
from benchmarks.running.profiles.scenes import degradations
from benchmarks.running.profiles.types import SequenceSpec

__all__ = ["sequence_specs"]

_SEQUENCE_KEYS = {"obstacle", "frames", "fps", "seeds", "degradations", "params"}


def sequence_specs(tables, size, seeds, source: str) -> tuple[SequenceSpec, ...]:
    """The ``[[sequences]]`` array ``tables``, of frames of ``size`` (the profile's, unless a
    sequence's ``params`` give one) on the profile's ``seeds`` unless a sequence gives its own."""
    if not isinstance(tables, list):
        raise fail(source, "'sequences' should be an array of tables ([[sequences]])")
    return tuple(_sequence_spec(table, i, size, seeds, source) for i, table in enumerate(tables))


def _sequence_spec(table, index: int, size, seeds, source: str) -> SequenceSpec:
    """A ``[[sequences]]`` table, every key checked, without rendering a frame: a parameter
    out of range or a walk into the obstacle fails here."""
    from bench_common.checks import check_size
    from synthetic.obstacles import OBSTACLES
    from synthetic.scene import MAX_PIXELS, MIN_SIZE
    from synthetic.walk import check_sequence_params

    where = f"sequences[{index}]"
    if not isinstance(table, dict):
        raise fail(source, f"{where} should be a table. Got: {table!r}")
    check_keys(table, _SEQUENCE_KEYS, where, source)
    for key in ("obstacle", "frames"):
        if key not in table:
            raise fail(source, f"{where}: missing required key {key!r}")
    obstacle = table["obstacle"]
    if not isinstance(obstacle, str) or obstacle not in OBSTACLES:
        raise fail(source, f"{where}: {unknown_name_error('obstacle', obstacle, OBSTACLES)}")
    frames = table["frames"]
    if isinstance(frames, bool) or not isinstance(frames, int) or frames < 1:
        raise fail(source, f"{where}: 'frames' should be an integer >= 1. Got: {frames!r}")
    fps = table.get("fps", 30.0)
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not 1 <= fps <= 1000:
        raise fail(source, f"{where}: 'fps' should be a number in [1, 1000]. Got: {fps!r}")
    params = table.get("params", {})
    if not isinstance(params, dict):
        raise fail(source, f"{where}: 'params' should be a table. Got: {params!r}")
    for key, instead in (
        ("seed", "the 'seeds' key"),
        ("camera", "none: the walk moves it"),
        ("frames", "the sequence's 'frames' key"),
        ("fps", "the sequence's 'fps' key"),
        ("rolling_shutter", "none: the walk's motion fields know no skew"),
    ):
        if key in params:
            raise fail(source, f"{where}.params: {key!r} is not a parameter here; give {instead}")
    params = dict(params)
    try:
        size = check_size(params.pop("size", list(size)), minimum=MIN_SIZE, max_pixels=MAX_PIXELS)
    except ValueError as exc:
        raise fail(source, f"{where}.params.size: {exc}") from None
    try:
        check_sequence_params(obstacle, frames=frames, fps=float(fps), **{**params, "size": size})
    except ValueError as exc:
        key = f"{where}.frames" if str(exc).startswith("Invalid frames") else where
        raise fail(source, f"{key}: {exc}") from None
    return SequenceSpec(
        obstacle=obstacle,
        frames=frames,
        fps=float(fps),
        seeds=int_list(table["seeds"], f"{where}.seeds", source) if "seeds" in table else seeds,
        size=size,
        params=params,
        degradations=degradations(table, where, source),
    )
