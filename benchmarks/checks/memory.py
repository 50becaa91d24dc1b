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
``max_child_rss_mb``
    ``getrusage(RUSAGE_CHILDREN).ru_maxrss``: the largest peak of any one process
    that was waited for; the kernel's own figure, but never a sum.

Sampling can miss a peak shorter than ``interval``; the kernel figure cannot.
Linux only (``/proc``); psutil is not needed.
"""

from __future__ import annotations

import os
import resource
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


def _rss_pss(pid: int) -> tuple[int, int]:
    """Resident and proportional set size of ``pid`` in bytes (0, 0 if it is gone)."""
    try:
        rss = int(Path(f"/proc/{pid}/statm").read_text().split()[1]) * _PAGE
    except (OSError, IndexError, ValueError):
        return 0, 0
    pss = rss
    try:
        for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
            if line.startswith("Pss:"):
                pss = int(line.split()[1]) * 1024
                break
    except (OSError, ValueError):
        pass
    return rss, pss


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
        ``peak_rss_mb``, ``peak_pss_mb``, ``max_child_rss_mb``, ``peak_processes``,
        ``samples``, ``elapsed_s``, ``returncode``, ``command``.
    """
    if not command:
        raise ValueError("Invalid command. Should be a non-empty list. Got: []")
    check_number(interval, name="interval", positive=True)
    start = time.perf_counter()
    proc = subprocess.Popen(command)
    peak_rss = peak_pss = peak_procs = samples = 0
    try:
        while proc.poll() is None:
            sizes = [_rss_pss(pid) for pid in _tree(proc.pid)]
            peak_rss = max(peak_rss, sum(r for r, _ in sizes))
            peak_pss = max(peak_pss, sum(p for _, p in sizes))
            peak_procs = max(peak_procs, len(sizes))
            samples += 1
            time.sleep(interval)
    except KeyboardInterrupt:
        proc.wait()  # the child got the Ctrl-C too; let it report and stop
    mb = 1024 * 1024
    return {
        "command": list(command),
        "returncode": proc.returncode,
        "elapsed_s": round(time.perf_counter() - start, 3),
        "samples": samples,
        "peak_processes": peak_procs,
        "peak_rss_mb": round(peak_rss / mb, 1),
        "peak_pss_mb": round(peak_pss / mb, 1),
        # ru_maxrss is in kilobytes on Linux.
        "max_child_rss_mb": round(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024, 1),
    }
