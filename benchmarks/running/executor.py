"""Executors: where the cases of a sweep run. They only map; they never build cases.

``local`` runs in this process (one worker) or in a process pool; ``dask`` runs on a
``dask.distributed`` cluster, either a ``LocalCluster`` sized to the machine or an
existing scheduler. Every executor yields ``(index, result)`` pairs as tasks finish, so
callers can stream results to disk, and results never depend on which worker ran what.
"""

from __future__ import annotations

import multiprocessing
import os
import select
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from bench_common.checks import check_int
from bench_common.naming import unknown_name_error

__all__ = [
    "EXECUTORS",
    "DaskExecutor",
    "Executor",
    "LocalExecutor",
    "make_executor",
    "worker_context",
]


def _check_workers(workers) -> int:
    """``workers`` processes for this machine: all cores by default, and at most
    :data:`~benchmarks.files.limits.MAX_WORKERS_PER_CORE` per core."""
    from benchmarks.files.limits import MAX_WORKERS_PER_CORE as per_core

    cores = os.cpu_count() or 1
    if workers is None:
        return cores
    workers = check_int(workers, name="workers")
    if workers > per_core * cores:
        raise ValueError(
            f"Invalid workers. Should be at most {per_core * cores} ({per_core} per core on "
            f"this machine). Got: {workers}"
        )
    return workers


class Executor:
    """Maps a picklable function over items; subclasses choose where it runs."""

    workers: int = 1

    def imap_unordered(self, fn: Callable, items: Iterable) -> Iterator[tuple[int, object]]:
        """Yield ``(index, fn(item))`` in completion order."""
        raise NotImplementedError

    def map(self, fn: Callable, items: Iterable) -> list:
        """``[fn(item) for item in items]``, computed by the executor, in input order."""
        items = list(items)
        out = [None] * len(items)
        for index, result in self.imap_unordered(fn, items):
            out[index] = result
        return out

    def close(self) -> None:
        """Release workers; the executor can't be used afterwards."""

    def kill(self) -> None:
        """End the running tasks now, from a signal handler (a second Ctrl-C): no wait,
        no exception; :meth:`close` still follows. Executors that cannot do it ignore it."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


#: How often a worker without PR_SET_PDEATHSIG checks that its parent is alive, seconds.
PARENT_POLL_S = 1.0

_PR_SET_PDEATHSIG = 1  # from <linux/prctl.h>


def worker_context():
    """The multiprocessing context of every worker pool: a fork server where there is one.

    A worker forked straight from a process that has run OpenCV's, numba's or
    onnxruntime's thread pools inherits their locks but not their threads, and can hang
    for ever in its first call (OpenCV's ``setNumThreads`` waiting on a condition variable
    of a thread that does not exist in the child). A fork server is a fresh process that
    has run none of them, so its workers start clean, at the cost of importing the
    project once per worker. Elsewhere (Windows) the platform's default, spawn, is clean
    already.
    """
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else None)


def _init_worker(creator: int, start_method: str, environment: dict) -> None:
    """Initialiser of a pool worker: leave signals to the parent, and die with it.

    Ctrl-C and SIGTERM often reach the whole process group (a terminal, ``timeout``,
    systemd): the parent handles them (stops, reports, shuts the pool down once the
    running tasks end); workers must not each die with a traceback or mid-write. A
    parent that cannot handle anything (kill -9) must not leave its workers behind:
    each holds a detector and its model, hundreds of MiB.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    # A fork server's workers have the environment the server started with; give them
    # the creator's at the pool's start, as forked workers have (a variant of a run may
    # set a variable for its own pool: the regression check's spread variants do).
    if os.environ != environment:
        os.environ.clear()
        os.environ.update(environment)
    # The process that forked this one: the pool's creator, unless a fork server did.
    parent = os.getppid()
    if not _die_with_parent():
        threading.Thread(
            target=_exit_when_orphaned, args=(parent,), daemon=True, name="parent-watch"
        ).start()
    if start_method == "forkserver":
        # The fork server outlives the creator as long as a worker lives (each holds its
        # "alive" pipe open), so dying with the fork server is not enough: watch the
        # creator itself.
        threading.Thread(target=_exit_with(creator), daemon=True, name="creator-watch").start()
    # A parent killed before the above was armed is caught here, since nothing would
    # tell this worker later.
    if os.getppid() != parent or (start_method != "forkserver" and parent != creator):
        os._exit(1)


def _die_with_parent() -> bool:
    """Ask Linux to SIGKILL this process when its parent ends; False elsewhere.

    The kernel delivers it at once, even to a worker deep in a C call; SIGKILL, since
    workers ignore SIGTERM. Linux sends it when the *thread* that forked the worker
    ends: the pool forks from the thread that first submits, so a pool must be used
    from a thread that outlives it (the main thread, in the CLI).
    """
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _exit_when_orphaned(parent: int, *, interval: float = PARENT_POLL_S) -> None:
    """Poll until the parent is gone, then exit: the fallback where prctl is missing.

    POSIX hands an orphan to another parent, which ``os.getppid`` shows; Windows does
    not, but the parent's process handle says when it ended.
    """
    if os.name == "nt":
        alive = multiprocessing.parent_process().is_alive
    else:

        def alive() -> bool:
            return os.getppid() == parent

    while alive():
        time.sleep(interval)
    os._exit(1)


def _exit_with(pid: int) -> Callable[[], None]:
    """A function that waits for process ``pid`` to end, then exits this process.

    A pidfd (Linux 5.3 and later) wakes it the moment ``pid`` ends; elsewhere it polls
    every :data:`PARENT_POLL_S`. POSIX only (fork-server workers), as ``os.kill(pid, 0)``
    would end ``pid`` on Windows.
    """

    def watch() -> None:
        try:
            handle = os.pidfd_open(pid)
        except ProcessLookupError:
            os._exit(1)
        except (AttributeError, OSError):  # no pidfd here: poll
            while _exists(pid):
                time.sleep(PARENT_POLL_S)
            os._exit(1)
        select.select([handle], [], [])
        os._exit(1)

    return watch


def _exists(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # alive, owned by someone else
        return True
    return True


class LocalExecutor(Executor):
    """In-process for one worker, else a ``ProcessPoolExecutor`` with ``workers`` processes.

    Workers ignore SIGINT and SIGTERM (the parent handles them) and exit when the
    parent dies, however it dies: at once on Linux, within :data:`PARENT_POLL_S`
    elsewhere.

    Parameters
    ----------
    workers : int, optional
        Number of processes; default all cores.
    """

    def __init__(self, *, workers: int | None = None):
        self.workers = _check_workers(workers)
        self._pool: ProcessPoolExecutor | None = None

    def imap_unordered(self, fn, items):
        items = list(items)
        if self.workers == 1 or len(items) <= 1:
            for index, item in enumerate(items):
                yield index, fn(item)
            return
        if self._pool is None:
            context = worker_context()
            self._pool = ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=context,
                initializer=_init_worker,
                initargs=(os.getpid(), context.get_start_method(), dict(os.environ)),
            )
        # Keep a bounded number of tasks in flight so memory does not grow with the grid.
        pending = {}
        iterator = iter(enumerate(items))
        limit = 4 * self.workers
        try:
            for index, item in iterator:
                pending[self._pool.submit(fn, item)] = index
                if len(pending) >= limit:
                    break
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    index = pending.pop(future)
                    yield index, future.result()
                    nxt = next(iterator, None)
                    if nxt is not None:
                        pending[self._pool.submit(fn, nxt[1])] = nxt[0]
        except GeneratorExit:
            # Abandoned by its consumer (an error or a Ctrl-C there): what has not started
            # is cancelled, and the pool is left to close(), which stops it in the
            # caller's flow. Stopping it here would wait in a finaliser, where a second
            # Ctrl-C can only be printed and ignored.
            for future in pending:
                future.cancel()
            raise
        except BaseException:
            for future in pending:
                future.cancel()
            pool, self._pool = self._pool, None
            _stop(pool)
            raise

    def close(self):
        if self._pool is not None:
            pool, self._pool = self._pool, None
            _stop(pool)

    def kill(self):
        if self._pool is not None:
            _kill_workers(self._pool)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Shut ``pool`` down: its running tasks end first, unless an interrupt comes (a
    second Ctrl-C), which kills its workers at once.

    The wait happens here, not at interpreter exit: there, an interrupt aborts the join
    of the pool's manager thread, and multiprocessing's exit handler then waits for ever
    on workers that no one tells to stop.
    """
    try:
        pool.shutdown(wait=True, cancel_futures=True)
    except BaseException:
        _kill_workers(pool)
        pool.shutdown(wait=True, cancel_futures=True)
        raise


def _kill_workers(pool: ProcessPoolExecutor) -> None:
    # No public way to reach a pool's processes; the attribute is stable since 3.2.
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        process.kill()


class DaskExecutor(Executor):
    """Runs tasks on a ``dask.distributed`` cluster.

    Parameters
    ----------
    scheduler : str, optional
        Address of an existing scheduler (``tcp://HOST:PORT``). If None, a
        ``LocalCluster`` with ``workers`` single-threaded worker processes is started.
    workers : int, optional
        Workers of the local cluster; default all cores. Ignored with ``scheduler``.
    """

    def __init__(self, *, scheduler: str | None = None, workers: int | None = None):
        try:
            from dask.distributed import Client, LocalCluster
        except ImportError:  # pragma: no cover - depends on the environment
            raise ValueError(
                "The dask executor needs dask.distributed: pip install 'csm-bench[dask]'"
            ) from None
        self._cluster = None
        if scheduler is not None:
            if not isinstance(scheduler, str) or "://" not in scheduler:
                raise ValueError(
                    f"Invalid scheduler. Should be an address like tcp://HOST:PORT. Got: {scheduler!r}"
                )
            try:
                self._client = Client(scheduler, timeout="10s")
            except OSError as exc:
                raise ValueError(
                    f"Could not connect to the scheduler {scheduler!r}: {exc}"
                ) from None
            self.workers = max(1, len(self._client.scheduler_info().get("workers", {})))
        else:
            self.workers = _check_workers(workers)
            self._cluster = LocalCluster(
                n_workers=self.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
            )
            self._client = Client(self._cluster)

    def imap_unordered(self, fn, items):
        from dask.distributed import as_completed

        items = list(items)
        futures = self._client.map(fn, items, pure=False)
        index_of = {future.key: i for i, future in enumerate(futures)}
        try:
            for future in as_completed(futures):
                yield index_of[future.key], future.result()
        except BaseException:
            self._client.cancel(futures)
            raise

    def close(self):
        self._client.close()
        if self._cluster is not None:
            self._cluster.close()


EXECUTORS = {"local": LocalExecutor, "dask": DaskExecutor}


def make_executor(
    kind: str | None = None, *, workers: int | None = None, scheduler: str | None = None
):
    """An executor by name: ``"local"`` or ``"dask"``.

    Without ``kind``, ``"dask"`` if a ``scheduler`` is given, else ``"local"``. A
    ``scheduler`` with ``kind="local"`` is an error, not a silent switch to dask.
    """
    if kind is None:
        kind = "local" if scheduler is None else "dask"
    if kind not in EXECUTORS:
        raise unknown_name_error("executor", kind, EXECUTORS)
    if scheduler is not None and kind != "dask":
        raise ValueError(
            f"Invalid scheduler. Should be given only with the dask executor. "
            f"Got: {scheduler!r} with executor {kind!r}"
        )
    if kind == "dask":
        return DaskExecutor(scheduler=scheduler, workers=workers)
    return LocalExecutor(workers=workers)
