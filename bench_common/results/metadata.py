"""``metadata.json``: what a run records beside its tables, and the checks of its types.

The runner (:func:`benchmarks.running.runner.run_profile`) builds the record; this module knows
its form: the keys a report reads and their types (:func:`read_metadata`), and what each
metric's ``unit`` says about its range (:data:`UNIT_BOUNDS`, :func:`metric_bounds`).
"""

from __future__ import annotations

import math
from pathlib import Path

from bench_common.results.json_file import read_json

__all__ = ["METADATA_FILE", "UNIT_BOUNDS", "metric_bounds", "metric_record", "read_metadata"]

#: The file's name in a results directory; its presence marks a complete run.
METADATA_FILE = "metadata.json"

#: The range of a metric's values by its ``unit``, for clipping intervals; units absent
#: here (``"px"``) are unbounded. ``"degrees"`` is the angle between two non-negative
#: matrices, in [0, 90]; ``"cosine"`` a difference of cosines. The metric registry takes
#: its bounds from here, and the runner records them per metric (``bounds``).
UNIT_BOUNDS = {"fraction": (0.0, 1.0), "cosine": (-1.0, 1.0), "degrees": (0.0, 90.0)}


def metric_record(*, higher_is_better: bool, unit: str, description: str, bounds) -> dict:
    """A metric's entry of ``metadata["metrics"]``: its direction, unit, description and
    bounds (``[low, high]``, or None when unbounded)."""
    return {
        "higher_is_better": higher_is_better,
        "unit": unit,
        "description": description,
        "bounds": None if bounds is None else [float(bounds[0]), float(bounds[1])],
    }


def metric_bounds(metadata: dict) -> dict[str, tuple[float, float]]:
    """Each bounded metric's ``(low, high)``, by column name, from ``metadata["metrics"]``.

    A record without ``bounds`` (a directory written before they were recorded) falls back
    to its unit's (:data:`UNIT_BOUNDS`): the rule those runs were reported under.
    """
    out = {}
    for name, record in metadata.get("metrics", {}).items():
        bounds = record["bounds"] if "bounds" in record else UNIT_BOUNDS.get(record.get("unit"))
        if bounds is not None:
            out[name] = (float(bounds[0]), float(bounds[1]))
    return out


# The keys of metadata.json a report reads, with the types it needs: a dict is an object
# whose listed keys are checked when present ("*": every value), [t] an array of t,
# (t, t) an array of exactly two; float is any number. Other keys are not checked.
_METADATA_TYPES = {
    "rows": int,
    "results_sha256": str,
    "tuning_sha256": str,
    "sequences_sha256": str,
    "sequence_parts_sha256": str,
    "elapsed_s": float,
    "profile": {
        "size": (int, int),
        "max_dist": float,
        "methods": [{"name": str, "label": str}],
        "scenes": [{"shapes": [str], "degradations": {"*": list}}],
    },
    "provenance": {"git": {"commit": str}, "models": dict, "packages": dict},
    "methods": {"*": {"method": str, "params": dict}},
    "tuned": {
        "*": {
            "budget": int,
            "chosen": [
                {
                    "group": str,
                    "degradation": str,
                    "level": float,
                    "setting": int,
                    "params": dict,
                    "mean_tol_f1": float,
                }
            ],
        }
    },
    "tuning": {"budget": int, "seeds": [int], "groups": [str], "methods": [str]},
    "degradations": {"*": {"unit": str}},
    "scenes": {
        "*": {
            "size": (int, int),
            "contour": {"name": str, "definition": str},
            "shapes": {"*": {"description": str, "gray_levels": {"*": float}, "drawn": dict}},
        }
    },
    "metrics": {"*": {"unit": str, "higher_is_better": bool}},
    "parts": {"found_fraction": float},
}
_TYPE_NAMES = {
    int: "an integer",
    float: "a number",
    str: "a string",
    list: "an array",
    bool: "true or false",
}


def _invalid(path: Path, where: str, expected: str, value) -> ValueError:
    return ValueError(
        f"Invalid metadata.json {str(path)!r}: {where} should be {expected}. Got: {value!r}"
    )


def _check_types(value, spec, key: str, path: Path) -> None:
    """A ValueError naming ``path`` and ``key`` unless ``value`` has the type of ``spec``."""
    if isinstance(spec, dict) or spec is dict:
        expected, ok = "an object", isinstance(value, dict)
    elif isinstance(spec, list):
        expected, ok = "an array", isinstance(value, list)
    elif isinstance(spec, tuple):
        expected = f"an array of {len(spec)}"
        ok = isinstance(value, list) and len(value) == len(spec)
    else:
        expected = _TYPE_NAMES[spec]
        kinds = (int, float) if spec is float else spec
        ok = isinstance(value, kinds) and (spec is bool or not isinstance(value, bool))
    if not ok:
        raise _invalid(path, f"key {key!r}" if key else "the top level", expected, value)
    if isinstance(spec, dict):
        for name, sub in spec.items():
            for child in value if name == "*" else [name] if name in value else []:
                _check_types(value[child], sub, f"{key}.{child}" if key else child, path)
    elif isinstance(spec, (list, tuple)):
        for i, item in enumerate(value):
            sub = spec[0] if isinstance(spec, list) else spec[i]
            _check_types(item, sub, f"{key}[{i}]", path)


def _check_bounds(metadata: dict, path: Path) -> None:
    """Each recorded ``metrics.<name>.bounds``: null, or two numbers, low <= high."""
    for name, record in metadata.get("metrics", {}).items():
        bounds = record.get("bounds")
        if bounds is None:
            continue
        ok = (
            isinstance(bounds, list)
            and len(bounds) == 2
            and all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in bounds)
            and all(math.isfinite(b) for b in bounds)
            and bounds[0] <= bounds[1]
        )
        if not ok:
            raise _invalid(
                path,
                f"key 'metrics.{name}.bounds'",
                "null or [low, high], two finite numbers with low <= high",
                bounds,
            )


def read_metadata(path) -> dict:
    """The record of ``metadata.json`` at ``path``, its types checked.

    Raises
    ------
    ValueError
        Not UTF-8 text, not JSON, a key of the wrong type, or no ``rows``: the message
        names the file, the key and the value.
    """
    path = Path(path)
    metadata = read_json(path, METADATA_FILE)
    _check_types(metadata, _METADATA_TYPES, "", path)
    _check_bounds(metadata, path)
    if "rows" not in metadata:
        raise ValueError(
            f"Invalid metadata.json {str(path)!r}: missing key 'rows' (the row count of "
            "results.csv, which every csm-bench run records)"
        )
    return metadata
