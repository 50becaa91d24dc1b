"""Peak memory of a command and every process it starts (a sweep and its workers).

Usage::

    csm-bench memory [--interval 0.2] [--json OUT.json] -- csm-bench run ...

The command runs as a child; its process tree (the child and all its descendants, found
by parent pid in ``/proc``) is sampled every ``interval`` seconds. Three figures:

``peak_rss_mb``
    the largest sum of the tree's resident set sizes at one sample. Pages shared
    between processes (a forked worker's copy-on-write pages, shared libraries) count
    once per process, so this overestimates.
``peak_pss_mb``
    the same with proportional set sizes (``/proc/PID/smaps_rollup``), which split
    shared pages among their users: the closest figure to "memory the sweep takes".
``max_process_hwm_mb``
    the largest ``VmHWM`` (``/proc/PID/status``: the kernel's high-water mark of one
    process's resident set, reset when it execs the command) of any one process of the
    tree, as read at a sample. Not ``getrusage(RUSAGE_CHILDREN).ru_maxrss``: that one
    includes the image of this Python process, copied into the child before the exec.

Sampling can miss a peak shorter than ``interval`` and every process that lives less
than one. A command that ends before the first sample gives ``samples: 0`` and None
(JSON null) for the three figures: nothing was measured.

Linux only (``/proc``); psutil is not needed.
"""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

from bench_common.checks import check_number

__all__ = ["measure"]

_PAGE = os.sysconf("SC_PAGE_SIZE")


def _children() -> dict[int, list[int]]:
    """Parent pid -> child pids, for every process visible in /proc."""
    tree: dict[int, list[int]] = {}
    for entry in os.scandir("/proc"):
        if not entry.name.isdigit():
            continue
        try:
            stat = Path(entry.path, "stat").read_text()
        except OSError:  # the process ended meanwhile
            continue
        # Field 4 is the parent pid; the command name (field 2) may hold spaces, so
        # split after its closing parenthesis.
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        tree.setdefault(ppid, []).append(int(entry.name))
    return tree


def _tree(root: int) -> list[int]:
    tree = _children()
    pids, stack = [], [root]
    while stack:
        pid = stack.pop()
        pids.append(pid)
        stack.extend(tree.get(pid, ()))
    return pids


def _sizes(pid: int) -> tuple[int, int, int]:
    """Resident set size, proportional set size and VmHWM of ``pid`` in bytes (zeros if
    it is gone)."""
    try:
        rss = int(Path(f"/proc/{pid}/statm").read_text().split()[1]) * _PAGE
        hwm = next(
            int(line.split()[1]) * 1024
            for line in Path(f"/proc/{pid}/status").read_text().splitlines()
            if line.startswith("VmHWM:")
        )
    except (OSError, IndexError, ValueError, StopIteration):  # gone, or a zombie
        return 0, 0, 0
    pss = rss
    try:
        for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
            if line.startswith("Pss:"):
                pss = int(line.split()[1]) * 1024
                break
    except (OSError, ValueError):
        pass
    return rss, pss, hwm


def measure(command: list[str], *, interval: float = 0.2) -> dict:
    """Run ``command`` and return its peak memory (see the module docstring) and exit code.

    Parameters
    ----------
    command : list of str
        The command and its arguments.
    interval : float, optional
        Seconds between samples of the process tree, > 0.

    Returns
    -------
    dict
        ``peak_rss_mb``, ``peak_pss_mb``, ``max_process_hwm_mb`` (None when
        ``samples`` is 0), ``peak_processes``, ``samples``, ``elapsed_s``,
        ``returncode``, ``command``.
    """
    if not command:
        raise ValueError("Invalid command. Should be a non-empty list. Got: []")
    check_number(interval, name="interval", positive=True)
    start = time.perf_counter()
    proc = subprocess.Popen(command)
    peak_rss = peak_pss = peak_hwm = peak_procs = samples = 0
    try:
        while proc.poll() is None:
            sizes = [_sizes(pid) for pid in _tree(proc.pid)]
            peak_rss = max(peak_rss, sum(r for r, _, _ in sizes))
            peak_pss = max(peak_pss, sum(p for _, p, _ in sizes))
            peak_hwm = max(peak_hwm, *(h for _, _, h in sizes))
            peak_procs = max(peak_procs, len(sizes))
            samples += 1
            time.sleep(interval)
    except KeyboardInterrupt:
        proc.wait()  # the child got the Ctrl-C too; let it report and stop

    def mb(size: int) -> float | None:
        return round(size / 2**20, 1) if samples else None

    return {
        "command": list(command),
        "returncode": proc.returncode,
        "elapsed_s": round(time.perf_counter() - start, 3),
        "samples": samples,
        "peak_processes": peak_procs,
        "peak_rss_mb": mb(peak_rss),
        "peak_pss_mb": mb(peak_pss),
        "max_process_hwm_mb": mb(peak_hwm),
    }
