"""Timing benchmarks: the shared frames, and pytest-benchmark JSON -> the table of ratios.

The ``benchmarks/checks/bench_*.py`` files (pytest-benchmark, run by ``csm-bench bench``)
tag every benchmark with ``extra_info["method"]``, ``extra_info["size"]`` and
``extra_info["frame"]`` (one of :data:`FRAMES`: Canny's cost depends on what the frame
holds, so every method is timed on all three). :func:`timing_table` takes each
benchmark's median and divides it by the medians of ``cv2.Canny`` and of ``cv2.Sobel``
dx plus dy on the same frame measured in the same run: absolute times on a shared
machine are noise, ratios within one run are not (much). Both references are OpenCV's
compiled, single-threaded code, so the ratios compare compiled code with compiled code.
Each row also keeps the quartiles of its rounds, so the table shows how much noise
there was. The speed targets (:data:`TARGETS`) are marked pass/fail, never asserted.
The :data:`PAIRED` rows measure what each configuration beyond two costs
(:func:`paired_extra_config` says how).

Run ``csm-bench timing-table BENCHMARK_JSON [--out RESULTS_DIR]`` to print the
table (Markdown) and write ``timing.json`` into the results directory
(:mod:`bench_common.results.timing`, which also names the two references, :data:`REFERENCE`
and :data:`SOBEL`), where the report picks it up. The file says where its times come from (:func:`timing_source`):
a report built from one run may show the timings of another.
"""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

import numpy as np

from bench_common.results.timing import REFERENCE, SOBEL

__all__ = [
    "FRAMES",
    "PAIRED",
    "SIZES",
    "TARGETS",
    "bench_frame",
    "format_markdown",
    "load_benchmarks",
    "paired_extra_config",
    "timing_source",
    "timing_table",
]

#: Frame sizes of the detector benchmarks: label -> (rows, columns).
SIZES = {"256x256": (256, 256), "640x480": (480, 640)}

#: The frames every method is timed on: label -> what it is (see :func:`bench_frame`).
FRAMES = {
    "clean": "synthetic staircase scene, seed 0",
    "noise10": "the clean frame with Gaussian noise of sigma 10",
    "photo": "skimage.data.coffee, gray, resized",
}

_CSM_2 = "csm.combined_edges, 2 configs"

#: The method of the rows that time 2 and 4 configurations and Sobel dx+dy side by side
#: (``benchmarks/checks/bench_detectors.py``): their ``extra_info`` holds
#: :func:`paired_extra_config`'s summary of the rounds.
PAIRED = "csm.combined_edges, 2 -> 4 configs, paired with Sobel"

#: Speed targets: (method, size, frame or None for every frame, quantity, bound, text);
#: a target holds if quantity <= bound. ``extra_config_to_sobel_pass`` is what each of
#: the two configurations that 4 adds to 2 costs, over one Sobel pass (half of dx+dy),
#: the median over the rounds of a :data:`PAIRED` row.
TARGETS = [
    (_CSM_2, "640x480", None, "ratio_to_sobel", 2.0, "<= 2 x Sobel"),
    (_CSM_2, "640x480", "clean", "ratio_to_canny", 0.3, "<= 0.3 x Canny"),
    (PAIRED, "640x480", None, "extra_config_to_sobel_pass", 0.5, "+<= 0.5 Sobel pass/config"),
    ("csm", "640x480", "clean", "ratio_to_canny", 0.35, "<= 0.35 x Canny"),
    ("boundary_scores (tolerance)", "640x480", None, "time_s", 0.05, "< 50 ms"),
    ("quick profile end to end", "", None, "time_s", 180.0, "< 3 min"),
    # 10 x the standard Python port of the BSDS benchmark, 37 min for the 200 test images
    # on the 2-core machine (11.1 s per image); the val row of benchmarks/checks/bench_bsds.py.
    ("BSDS eval per image, val Canny maps", "481x321", None, "time_s", 1.11, "<= 1.11 s/image"),
]


@cache
def bench_frame(size: str, frame: str = "clean") -> np.ndarray:
    """A frame every detector is timed on, uint8 gray.

    Parameters
    ----------
    size : {"256x256", "640x480"}
        A key of :data:`SIZES` (width x height).
    frame : {"clean", "noise10", "photo"}, optional
        ``"clean"``: ``synthetic.make_scene("staircase", seed=0)``; ``"noise10"``: the
        same with Gaussian noise of sigma 10 (seed 0); ``"photo"``: the photograph
        ``skimage.data.coffee()`` (in scikit-image's wheel), gray (BT.601) and resized
        with ``cv2.INTER_AREA``.

    Returns
    -------
    ndarray of uint8, shape (rows, columns)
        The same read-only array for every call.
    """
    import synthetic

    if size not in SIZES:
        raise ValueError(f"Invalid size. Should be one of {list(SIZES)}. Got: {size!r}")
    if frame not in FRAMES:
        raise ValueError(f"Invalid frame. Should be one of {list(FRAMES)}. Got: {frame!r}")
    shape = SIZES[size]
    if frame == "photo":
        import cv2
        import skimage.data

        from csm import as_gray

        gray = np.round(as_gray(skimage.data.coffee())).astype(np.uint8)
        image = cv2.resize(gray, shape[::-1], interpolation=cv2.INTER_AREA)
    else:
        image = synthetic.make_scene("staircase", size=shape, seed=0).image
        if frame == "noise10":
            image = synthetic.degrade(image, "gaussian_noise", 10, seed=0)
    image.setflags(write=False)
    return image


def paired_extra_config(two, four, sobel) -> dict:
    """What each configuration that 4 adds to 2 costs, in Sobel passes, round by round.

    This cost is not read from two rows' medians, each the noise of its own rounds: each
    round of a :data:`PAIRED` benchmark calls ``csm.combined_edges`` with 2
    configurations, with 4, and ``cv2.Sobel`` dx plus dy, the order cycling through all
    six, so the three see the machine in one state. Each is called twice in a row and
    the second call timed, so that it runs warm, as in its own row: timed right after
    another method's call, it found that method's data in the caches (on an AMD EPYC
    with AVX-512, 0.48-0.50 Sobel pass per configuration in one run, where the separate
    rows' medians gave 0.20-0.33; the warm rounds 0.27-0.40 in a later process). A
    round's ``(four - two) / 2`` is the cost of one added configuration and
    ``sobel / 2`` that of one Sobel derivative; their ratio is the cost in Sobel passes,
    summarised by its median and quartiles over the rounds.

    Parameters
    ----------
    two, four, sobel : array_like of float
        Seconds, one entry per round: ``csm.combined_edges`` with 2 configurations, with
        4, and ``cv2.Sobel`` dx plus dy, the three called side by side in each round.

    Returns
    -------
    dict
        ``median``, ``q1`` and ``q3`` (quartiles) over the rounds of each round's
        ``(four - two) / 2 / (sobel / 2)``, and ``rounds``: what a :data:`PAIRED` row keeps
        in ``extra_info["extra_config_to_sobel_pass"]``.

    Raises
    ------
    ValueError
        If the three are not 1-D of one length >= 1 and finite, or a Sobel time is not > 0.
    """
    arrays = {}
    for label, values in (("two", two), ("four", four), ("sobel", sobel)):
        array = np.asarray(values, dtype=float)
        if array.ndim != 1 or not array.size or not np.isfinite(array).all():
            raise ValueError(
                f"Invalid {label}. Should be a 1-D array of finite seconds, one per round. "
                f"Got: {values!r}"
            )
        arrays[label] = array
    lengths = {label: array.size for label, array in arrays.items()}
    if len(set(lengths.values())) > 1:
        raise ValueError(
            f"Invalid rounds. Should be one length for two, four, sobel. Got: {lengths}"
        )
    if (arrays["sobel"] <= 0).any():
        raise ValueError(f"Invalid sobel. Should be > 0 s in every round. Got: {sobel!r}")
    per_config = (arrays["four"] - arrays["two"]) / 2 / (arrays["sobel"] / 2)
    q1, median, q3 = np.percentile(per_config, [25, 50, 75])
    return {"median": float(median), "q1": float(q1), "q3": float(q3), "rounds": per_config.size}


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


def _benchmark_list(benchmarks, name: str | None) -> list[dict]:
    """The ``benchmarks`` list, each entry checked; ``name`` (the file) for the messages."""
    if isinstance(benchmarks, (str, Path)) and name is None:
        name = str(benchmarks)
    where = "" if name is None else f" in {name!r}"
    benchmarks = load_benchmarks(benchmarks)
    got = type(benchmarks).__name__
    if isinstance(benchmarks, dict):
        got = f"a dict with keys {sorted(benchmarks)}"
        if "benchmarks" in benchmarks:
            benchmarks = benchmarks["benchmarks"]
            got = f"'benchmarks': {type(benchmarks).__name__}"
    if not isinstance(benchmarks, list):
        raise ValueError(
            f"Invalid benchmarks{where}. Should be pytest-benchmark JSON (a dict with "
            f"'benchmarks'). Got: {got}"
        )
    if not benchmarks:
        raise ValueError(f"Invalid benchmarks{where}. Should hold at least one benchmark. Got: []")
    for index, bench in enumerate(benchmarks):
        _check_benchmark(bench, index, where)
    return benchmarks


def _check_benchmark(bench, index: int, where: str) -> None:
    """A ValueError naming the entry (its name and index), ``where`` (the file), the
    field and its value unless ``bench`` is a pytest-benchmark entry: a name, and stats
    with a finite median >= 0 (quartiles likewise, when given) and an integer number of
    rounds >= 1 (when given)."""
    entry = f"benchmark #{index}"

    def invalid(field, should, value):
        return ValueError(f"Invalid {field} of {entry}{where}. Should be {should}. Got: {value!r}")

    if not isinstance(bench, dict):
        raise invalid("entry", "a dict with 'name' and 'stats'", bench)
    if not isinstance(bench.get("name"), str) or not bench["name"]:
        raise invalid("'name'", "a non-empty string", bench.get("name"))
    entry = f"benchmark #{index} {bench['name']!r}"
    stats = bench.get("stats")
    if not isinstance(stats, dict):
        raise invalid("'stats'", "a dict with 'median'", stats)
    for key in ("median", "q1", "q3"):
        value = stats.get(key)
        if key != "median" and value is None:
            continue
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if not number or not math.isfinite(value) or value < 0:
            raise invalid(f"stats.{key}", "a finite number of seconds >= 0", value)
    rounds = stats.get("rounds")
    if rounds is not None and (
        not isinstance(rounds, int) or isinstance(rounds, bool) or rounds < 1
    ):
        raise invalid("stats.rounds", "an integer >= 1", rounds)
    info = bench.get("extra_info") or {}
    if not isinstance(info, dict):
        raise invalid("'extra_info'", "a dict", bench["extra_info"])
    if "extra_config_to_sobel_pass" in info:
        paired = info["extra_config_to_sobel_pass"]
        field = "extra_info.extra_config_to_sobel_pass"
        should = "a dict of finite median, q1, q3 and rounds >= 1 (paired_extra_config)"
        if not isinstance(paired, dict):
            raise invalid(field, should, paired)
        for key in ("median", "q1", "q3"):
            value = paired.get(key)
            number = isinstance(value, (int, float)) and not isinstance(value, bool)
            if not number or not math.isfinite(value):
                raise invalid(f"{field}.{key}", "a finite number", value)
        rounds = paired.get("rounds")
        if not isinstance(rounds, int) or isinstance(rounds, bool) or rounds < 1:
            raise invalid(f"{field}.rounds", "an integer >= 1", rounds)


def timing_table(benchmarks, *, name: str | None = None) -> list[dict]:
    """The rows of the timing table, in benchmark order.

    Parameters
    ----------
    benchmarks : str, Path, dict or list
        A ``--benchmark-json`` file, its parsed content, or its ``"benchmarks"`` list.
    name : str, optional
        The file the content was read from, for the error messages (default: the
        file's path when ``benchmarks`` is one).

    Returns
    -------
    list of dict
        One per benchmark: ``method`` (``extra_info["method"]``, else the test name
        without ``test_``), ``size`` and ``frame`` (``extra_info``'s, else ""),
        ``time_s`` (median), ``q1_s`` and ``q3_s`` (first and third quartiles of the
        rounds: the spread a shared machine puts on the median), ``rounds``,
        ``ratio_to_canny`` and ``ratio_to_sobel`` (``time_s`` over the median of
        :data:`REFERENCE`, of :data:`SOBEL`, on the same size and frame; None without
        one; None in :data:`PAIRED` rows, whose rounds time three calls),
        ``extra_config_to_sobel_pass``, ``extra_config_q1`` and ``extra_config_q3``
        (:data:`PAIRED` rows: the median and quartiles of :func:`paired_extra_config`;
        else None), ``target`` (the row's targets,
        each with PASS, FAIL or n/a, or None) and ``meets_target`` (all targets met;
        None without targets or values). Quartiles and rounds are None when the JSON
        lacks them.

    Raises
    ------
    ValueError
        Naming the file, the entry (index and name), the field and its value: if the
        list is empty, or an entry is not a dict with a ``name`` and ``stats`` holding a
        finite ``median`` >= 0 (``q1``, ``q3`` likewise and ``rounds`` an integer >= 1,
        when given), or its ``extra_info["extra_config_to_sobel_pass"]``, when given, is
        not a dict of a finite ``median``, ``q1`` and ``q3`` and ``rounds`` >= 1.
    """
    rows, paired = [], []
    for bench in _benchmark_list(benchmarks, name):
        info = bench.get("extra_info") or {}
        stats = bench["stats"]
        paired.append(info.get("extra_config_to_sobel_pass") or {})
        rows.append(
            {
                "method": str(info.get("method", bench.get("name", "?").removeprefix("test_"))),
                "size": str(info.get("size", "")),
                "frame": str(info.get("frame", "")),
                "time_s": float(stats["median"]),
                "q1_s": _optional(stats.get("q1"), float),
                "q3_s": _optional(stats.get("q3"), float),
                "rounds": _optional(stats.get("rounds"), int),
            }
        )
    times = {(r["method"], r["size"], r["frame"]): r["time_s"] for r in rows}
    for row, extra in zip(rows, paired, strict=True):
        key = (row["size"], row["frame"])
        canny, sobel = times.get((REFERENCE, *key)), times.get((SOBEL, *key))
        if row["method"] == PAIRED:  # a round is three calls: no method's time
            canny = sobel = None
        row["ratio_to_canny"] = row["time_s"] / canny if canny else None
        row["ratio_to_sobel"] = row["time_s"] / sobel if sobel else None
        row["extra_config_to_sobel_pass"] = _optional(extra.get("median"), float)
        row["extra_config_q1"] = _optional(extra.get("q1"), float)
        row["extra_config_q3"] = _optional(extra.get("q3"), float)
        _mark_targets(row)
    return rows


def _mark_targets(row: dict) -> None:
    marks, verdicts = [], []
    for method, size, frame, quantity, bound, text in TARGETS:
        if (method, size) != (row["method"], row["size"]) or frame not in (None, row["frame"]):
            continue
        value = row[quantity]
        verdict = None if value is None else bool(value <= bound)
        marks.append(f"{text}: {({True: 'PASS', False: 'FAIL', None: 'n/a'})[verdict]}")
        verdicts.append(verdict)
    row["target"] = "; ".join(marks) if marks else None
    known = [v for v in verdicts if v is not None]
    row["meets_target"] = all(known) if known else None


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
        code it timed, ``cpu``, ``cpus``, ``cpu_flags`` (the instruction sets, as
        :func:`bench_common.cpu.cpu_flags`, which ``benchmarks/checks/conftest.py`` adds to
        ``machine_info`` on the machine that runs the benchmarks), ``python`` and
        ``pytest_benchmark`` (its version); a key is None when the JSON lacks it (a bare
        list gives all None).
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
        "cpu_flags": machine.get("cpu_flags"),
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
    """The timing table as Markdown: method, size, frame, median, IQR, rounds, ratios to
    Canny and to Sobel dx+dy, the Sobel passes per configuration beyond 2 of a
    :data:`PAIRED` row (``extra_config_to_sobel_pass`` and its quartiles), targets."""
    lines = [
        f"| method | size | frame | median | IQR | rounds | x {REFERENCE} | x {SOBEL} "
        "| Sobel passes per config beyond 2 (IQR) | target |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---|",
    ]
    for r in rows:
        canny, sobel = (
            "" if r.get(key) is None else f"{r[key]:.2f}"
            for key in ("ratio_to_canny", "ratio_to_sobel")
        )
        extra = ""
        if r.get("extra_config_to_sobel_pass") is not None:
            extra = (
                f"{r['extra_config_to_sobel_pass']:+.2f} ({r['extra_config_q1']:.2f} - "
                f"{r['extra_config_q3']:.2f})"
            )
        q1, q3 = r.get("q1_s"), r.get("q3_s")
        spread = "" if q1 is None or q3 is None else f"{_seconds(q1)} - {_seconds(q3)}"
        rounds = "" if r.get("rounds") is None else str(r["rounds"])
        lines.append(
            f"| {r['method']} | {r['size']} | {r.get('frame', '')} | {_seconds(r['time_s'])} "
            f"| {spread} | {rounds} | {canny} | {sobel} | {extra} | {r['target'] or ''} |"
        )
    return "\n".join(lines)
