"""Timing benchmarks: the shared frame, and pytest-benchmark JSON -> the table of ratios.

The ``benchmarks/bench_*.py`` files (pytest-benchmark, run by ``csm-bench bench``)
tag every benchmark with ``extra_info["method"]`` and ``extra_info["size"]``.
:func:`timing_table` takes each benchmark's median and divides it by the median of
``cv2.Canny`` on the same frame size measured in the same run: absolute times on a
shared machine are noise, ratios within one run are not (much). Each row also keeps
the quartiles of its rounds, so the table shows how much noise there was. The speed
targets of issue 6 are marked pass/fail in the table, never asserted.

Run ``python -m benchmarks.timing BENCHMARK_JSON [--out RESULTS_DIR]`` to print the
table (Markdown) and write ``timing.json`` into the results directory, where the
report picks it up. The file says where its times come from (:func:`timing_source`):
a report built from one run may show the timings of another.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from functools import cache
from pathlib import Path

import numpy as np

from bench_common.atomic import atomic_write_text

__all__ = [
    "REFERENCE",
    "SIZES",
    "TARGETS",
    "bench_frame",
    "format_markdown",
    "load_benchmarks",
    "read_timing",
    "timing_source",
    "timing_table",
    "write_timing",
]

#: The reference every time is divided by: single-threaded ``cv2.Canny``.
REFERENCE = "cv2.Canny"

#: Frame sizes of the detector benchmarks: label -> (rows, columns).
SIZES = {"256x256": (256, 256), "640x480": (480, 640)}

#: Speed targets: (method, size) -> (quantity, bound, text); a row passes if quantity <= bound.
TARGETS = {
    ("csm.combined_edges, 2 configs", "640x480"): ("ratio_to_canny", 0.5, "<= 0.5 x Canny"),
    ("boundary_scores (tolerance)", "640x480"): ("time_s", 0.05, "< 50 ms"),
    ("quick profile end to end", ""): ("time_s", 180.0, "< 3 min"),
}


@cache
def bench_frame(size: str) -> np.ndarray:
    """The frame every detector is timed on: a noisy staircase scene, uint8.

    Parameters
    ----------
    size : {"256x256", "640x480"}
        A key of :data:`SIZES` (width x height).

    Returns
    -------
    ndarray of uint8, shape (rows, columns)
        ``synthetic.make_scene("staircase", seed=0)`` with Gaussian noise of level 8;
        the same array for every call (do not modify it).
    """
    import synthetic

    if size not in SIZES:
        raise ValueError(f"Invalid size. Should be one of {list(SIZES)}. Got: {size!r}")
    scene = synthetic.make_scene("staircase", size=SIZES[size], seed=0)
    image = synthetic.degrade(scene.image, "gaussian_noise", 8, seed=0)
    image.setflags(write=False)
    return image


def load_benchmarks(benchmarks):
    """A ``--benchmark-json`` file parsed (anything else is returned as it is), so that
    :func:`timing_table` and :func:`timing_source` can share one read of the file.

    Raises
    ------
    ValueError
        If the file cannot be read or is not JSON.
    """
    if isinstance(benchmarks, (str, Path)):
        path = Path(benchmarks)
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise ValueError(f"Invalid benchmark JSON {str(path)!r}: {exc}") from None
    return benchmarks


def _benchmark_list(benchmarks) -> list[dict]:
    benchmarks = load_benchmarks(benchmarks)
    if isinstance(benchmarks, dict):
        benchmarks = benchmarks.get("benchmarks")
    if not isinstance(benchmarks, list):
        raise ValueError(
            "Invalid benchmarks. Should be pytest-benchmark JSON (a dict with 'benchmarks'). "
            f"Got: {type(benchmarks).__name__}"
        )
    return benchmarks


def timing_table(benchmarks) -> list[dict]:
    """The rows of the timing table, in benchmark order.

    Parameters
    ----------
    benchmarks : str, Path, dict or list
        A ``--benchmark-json`` file, its parsed content, or its ``"benchmarks"`` list.

    Returns
    -------
    list of dict
        One per benchmark: ``method`` (``extra_info["method"]``, else the test name
        without ``test_``),
        ``size`` (``extra_info["size"]``, else ""), ``time_s`` (median),
        ``q1_s`` and ``q3_s`` (first and third quartiles of the rounds: the spread a
        shared machine puts on the median), ``rounds``,
        ``ratio_to_canny`` (``time_s`` over the median of :data:`REFERENCE` at the
        same size, None without one), ``target`` (text or None) and
        ``meets_target`` (bool, None without a target). Quartiles and rounds are
        None when the JSON lacks them.
    """
    rows = []
    for bench in _benchmark_list(benchmarks):
        info = bench.get("extra_info") or {}
        stats = bench["stats"]
        rows.append(
            {
                "method": str(info.get("method", bench.get("name", "?").removeprefix("test_"))),
                "size": str(info.get("size", "")),
                "time_s": float(stats["median"]),
                "q1_s": _optional(stats.get("q1"), float),
                "q3_s": _optional(stats.get("q3"), float),
                "rounds": _optional(stats.get("rounds"), int),
            }
        )
    reference = {r["size"]: r["time_s"] for r in rows if r["method"] == REFERENCE}
    for row in rows:
        ref = reference.get(row["size"])
        row["ratio_to_canny"] = row["time_s"] / ref if ref else None
        target = TARGETS.get((row["method"], row["size"]))
        if target is None:
            row["target"], row["meets_target"] = None, None
        else:
            quantity, bound, text = target
            value = row[quantity]
            row["target"] = text
            row["meets_target"] = None if value is None else bool(value <= bound)
    return rows


def timing_source(benchmarks) -> dict:
    """Where the times of a pytest-benchmark JSON come from.

    Parameters
    ----------
    benchmarks : str, Path or dict
        A ``--benchmark-json`` file or its parsed content.

    Returns
    -------
    dict
        ``datetime`` of the run, ``commit`` and ``dirty`` (uncommitted changes) of the
        code it timed, ``cpu``, ``cpus``, ``python`` and ``pytest_benchmark`` (its
        version); a key is None when the JSON lacks it (a bare list gives all None).
    """
    data = load_benchmarks(benchmarks)
    data = data if isinstance(data, dict) else {}
    commit = data.get("commit_info") or {}
    machine = data.get("machine_info") or {}
    cpu = machine.get("cpu") or {}
    return {
        "datetime": data.get("datetime"),
        "commit": commit.get("id"),
        "dirty": commit.get("dirty"),
        "cpu": cpu.get("brand_raw"),
        "cpus": cpu.get("count"),
        "python": machine.get("python_version"),
        "pytest_benchmark": data.get("version"),
    }


def _optional(value, kind):
    return None if value is None else kind(value)


def _seconds(value: float) -> str:
    if value >= 1:
        return f"{value:.2f} s"
    if value >= 1e-3:
        return f"{value * 1e3:.2f} ms"
    return f"{value * 1e6:.1f} us"


def format_markdown(rows: list[dict]) -> str:
    """The timing table as Markdown: method, size, median, IQR, rounds, ratio to Canny,
    target."""
    lines = [
        f"| method | size | median | IQR | rounds | x {REFERENCE} | target |",
        "|---|---|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        ratio = "" if r["ratio_to_canny"] is None else f"{r['ratio_to_canny']:.2f}"
        q1, q3 = r.get("q1_s"), r.get("q3_s")
        spread = "" if q1 is None or q3 is None else f"{_seconds(q1)} - {_seconds(q3)}"
        rounds = "" if r.get("rounds") is None else str(r["rounds"])
        target = ""
        if r["target"] is not None:
            mark = {True: "PASS", False: "FAIL", None: "n/a"}[r["meets_target"]]
            target = f"{r['target']}: {mark}"
        lines.append(
            f"| {r['method']} | {r['size']} | {_seconds(r['time_s'])} | {spread} | {rounds} "
            f"| {ratio} | {target} |"
        )
    return "\n".join(lines)


def write_timing(rows: list[dict], out, *, source: dict | None = None) -> Path:
    """Write ``timing.json`` into the results directory ``out``.

    The file holds ``{"source": source, "rows": rows}``: ``source`` as given by
    :func:`timing_source` (None if unknown), and the rows NaN-free, each with
    ``method, size, time_s, q1_s, q3_s, rounds, ratio_to_canny, target, meets_target``.
    """
    clean = [
        {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()}
        for r in rows
    ]
    # Key order kept (not sorted): the report shows the columns in this order.
    text = json.dumps({"source": source, "rows": clean}, indent=2, allow_nan=False)
    return atomic_write_text(Path(out) / "timing.json", text + "\n")


def read_timing(path) -> tuple[list[dict], dict | None]:
    """The rows and source of a ``timing.json``; an older file (a bare list of rows)
    has no source (None).

    Raises
    ------
    ValueError
        If the file cannot be read or holds neither form.
    """
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ValueError(f"Invalid timing file {str(path)!r}: {exc}") from None
    if isinstance(data, list):
        return data, None
    if isinstance(data, dict) and isinstance(data.get("rows"), list):
        return data["rows"], data.get("source")
    raise ValueError(
        f"Invalid timing file {str(path)!r}. Should hold {{'source': ..., 'rows': [...]}}. "
        f"Got: {type(data).__name__}"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.timing",
        description="Turn pytest-benchmark JSON into the table of times and ratios to cv2.Canny.",
    )
    parser.add_argument("json", type=Path, help="the --benchmark-json file")
    parser.add_argument("--out", type=Path, help="results directory to write timing.json into")
    args = parser.parse_args(argv)
    try:
        data = load_benchmarks(args.json)
        rows = timing_table(data)
    except ValueError as exc:
        print(f"benchmarks.timing: error: {exc}", file=sys.stderr)
        return 2
    print(format_markdown(rows))
    if args.out is not None:
        print(f"timing: {write_timing(rows, args.out, source=timing_source(data))}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
