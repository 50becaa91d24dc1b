"""``optimizers.json``: the comparison of :func:`csm.optimize`'s optimisers in a results directory.

:mod:`benchmarks.studies.optimizer_comparison` (a profile's ``[optimizers]`` section) and
``csm-bench optimize --compare`` build the record and write it here; the report reads it back.
"""

from __future__ import annotations

import math
from pathlib import Path

from bench_common.atomic import atomic_write_json
from bench_common.results.json_file import read_json

__all__ = ["OPTIMIZERS_FILE", "read_optimizers", "write_optimizers"]

#: The file's name in a results directory.
OPTIMIZERS_FILE = "optimizers.json"


def write_optimizers(data: dict, out) -> Path:
    """Write ``data`` (``records``, ``final`` and ``settings``) as ``optimizers.json`` into the
    directory ``out``, atomically; returns its path."""
    return atomic_write_json(Path(out) / OPTIMIZERS_FILE, data)


#: The numbers of a run's entry of ``final`` the report reads.
_FINAL_NUMBERS = ("best", "evaluations", "elapsed_s", "cosine", "initial_cosine", "default_cosine")


def _invalid(path: Path, key: str, expected: str, value) -> ValueError:
    return ValueError(
        f"Invalid {OPTIMIZERS_FILE} {str(path)!r}: {key} should be {expected}. Got: {value!r}"
    )


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def read_optimizers(path) -> dict:
    """The record of the ``optimizers.json`` at ``path``, its form checked: an object whose
    ``records`` (when present) is an array of objects, each with ``optimizer`` and ``fitness``
    (strings), ``evaluations`` (an integer) and ``best`` (a number or null); whose ``final``
    is an object of objects (fitness -> optimiser -> its result, an object whose numbers
    are numbers or null and whose ``scores`` is an object of objects); and whose
    ``settings`` is an object.

    Raises
    ------
    ValueError
        Not UTF-8 JSON, or a key of the wrong type: the message names the file, the key and
        the value.
    """
    path = Path(path)
    data = read_json(path, OPTIMIZERS_FILE)
    if not isinstance(data, dict):
        raise _invalid(path, "the top level", "an object", data)
    records = data.get("records", [])
    if not isinstance(records, list):
        raise _invalid(path, "key 'records'", "an array", records)
    for i, record in enumerate(records):
        if not isinstance(record, dict):
            raise _invalid(path, f"key 'records[{i}]'", "an object", record)
        for field, expected, ok in (
            ("optimizer", "a string", lambda v: isinstance(v, str)),
            ("fitness", "a string", lambda v: isinstance(v, str)),
            ("evaluations", "an integer", lambda v: isinstance(v, int) and not isinstance(v, bool)),
            ("best", "a number or null", lambda v: v is None or _is_number(v)),
        ):
            if field not in record or not ok(record[field]):
                raise _invalid(path, f"key 'records[{i}].{field}'", expected, record.get(field))
    final = data.get("final", {})
    if not isinstance(final, dict):
        raise _invalid(path, "key 'final'", "an object", final)
    for fitness, runs in final.items():
        if not isinstance(runs, dict):
            raise _invalid(path, f"key 'final.{fitness}'", "an object", runs)
        for optimizer, run in runs.items():
            key = f"final.{fitness}.{optimizer}"
            if not isinstance(run, dict):
                raise _invalid(path, f"key {key!r}", "an object", run)
            for field in _FINAL_NUMBERS:
                if field in run and not (run[field] is None or _is_number(run[field])):
                    raise _invalid(path, f"key '{key}.{field}'", "a number or null", run[field])
            scores = run.get("scores", {})
            if not isinstance(scores, dict) or not all(
                isinstance(v, dict) or v is None for v in scores.values()
            ):
                raise _invalid(
                    path, f"key '{key}.scores'", "an object of objects (target -> scores)", scores
                )
    settings = data.get("settings", {})
    if not isinstance(settings, dict):
        raise _invalid(path, "key 'settings'", "an object", settings)
    return data
