"""Executors: where the cases of a sweep run. They only map; they never build cases.

``local`` runs in this process (one worker) or in a process pool; ``dask`` runs on a
``dask.distributed`` cluster, either a ``LocalCluster`` sized to the machine or an
existing scheduler. Every executor yields ``(index, result)`` pairs as tasks finish, so
callers can stream results to disk, and results never depend on which worker ran what.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from bench_common.checks import check_int
from bench_common.naming import unknown_name_error

__all__ = ["EXECUTORS", "DaskExecutor", "Executor", "LocalExecutor", "make_executor"]


def _check_workers(workers) -> int:
    if workers is None:
        return os.cpu_count() or 1
    return check_int(workers, name="workers")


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

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _ignore_sigint() -> None:
    # Ctrl-C reaches the whole process group: the parent handles it (stops, reports,
    # says how to resume); workers must not each die with a KeyboardInterrupt traceback.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class LocalExecutor(Executor):
    """In-process for one worker, else a ``ProcessPoolExecutor`` with ``workers`` processes.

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
            self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=_ignore_sigint)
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
        except BaseException:
            for future in pending:
                future.cancel()
            self._pool.shutdown(wait=False, cancel_futures=True)
            self._pool = None
            raise

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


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


def make_executor(kind: str = "local", *, workers: int | None = None, scheduler: str | None = None):
    """An executor by name: ``"local"`` or ``"dask"``.

    ``scheduler`` implies ``"dask"``.
    """
    if scheduler is not None:
        kind = "dask"
    if kind not in EXECUTORS:
        raise unknown_name_error("executor", kind, EXECUTORS)
    if kind == "dask":
        return DaskExecutor(scheduler=scheduler, workers=workers)
    return LocalExecutor(workers=workers)
