"""A lock on a directory one process writes: a second writer is refused at once.

Two runs into one results directory would compute every task twice, and each would
delete the other's temporary files as stale. :func:`lock_directory` holds an advisory
lock on ``.csm-bench.lock`` in the directory while its block runs; the file holds the
owner's pid, for the message a refused process prints. The kernel drops the lock when
its owner dies (kill -9 included), so a crash never leaves a directory locked, and the
file is removed when the block ends.

POSIX locks with ``fcntl.flock``; Windows with ``msvcrt.locking`` (untested there, and
a refused process cannot read the owner's pid through Windows' mandatory lock).
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

try:
    import fcntl
except ImportError:  # Windows
    fcntl = None
    import msvcrt

__all__ = ["LOCK_NAME", "DirectoryInUse", "lock_directory"]

#: The lock file's name inside the locked directory.
LOCK_NAME = ".csm-bench.lock"


class DirectoryInUse(ValueError):
    """Another process holds the lock of a directory."""


@contextlib.contextmanager
def lock_directory(folder, *, name: str = "out"):
    """``with lock_directory(folder)``: the block runs while no other process writes ``folder``.

    Parameters
    ----------
    folder : str or Path
        An existing directory.
    name : str, optional
        The parameter the directory came from, for the error message.

    Raises
    ------
    DirectoryInUse
        (a ``ValueError``) at once when another process holds the lock: waiting would
        look like a hang, and two runs into one directory are a mistake.

    Examples
    --------
    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as folder, lock_directory(folder):
    ...     with lock_directory(folder):
    ...         pass
    Traceback (most recent call last):
    ...
    bench_common.lock.DirectoryInUse: Invalid out: ... is in use by another csm-bench process ...
    """
    folder = Path(folder)
    path = folder / LOCK_NAME
    fd = _acquire(path)
    if fd is None:
        holder = _holder(path)
        raise DirectoryInUse(
            f"Invalid {name}: {str(folder)!r} is in use by another csm-bench process "
            f"(pid {holder}); wait for it to finish or choose another directory."
        )
    try:
        yield path
    finally:
        _release(fd, path)


def _acquire(path: Path) -> int | None:
    """A descriptor of ``path`` holding its lock, or None if another process holds it."""
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        if not _lock(fd):
            os.close(fd)
            return None
        # The previous owner removes the file before it unlocks it: a lock won on a
        # removed file locks nothing, so try again on the path's current file.
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(path))
        except FileNotFoundError:
            same = False
        if same:
            os.ftruncate(fd, 0)
            os.write(fd, f"{os.getpid()}\n".encode())
            return fd
        os.close(fd)


def _lock(fd: int) -> bool:
    try:
        if fcntl is not None:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        else:
            msvcrt.locking(fd, msvcrt.LK_NBLCK, 1)
    except OSError:
        return False
    return True


def _holder(path: Path) -> str:
    try:
        return path.read_text().strip() or "unknown"
    except OSError:
        return "unknown"


def _release(fd: int, path: Path) -> None:
    if fcntl is not None:
        path.unlink(missing_ok=True)  # while still locked, see _acquire
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)
    else:  # Windows removes no open file
        os.lseek(fd, 0, os.SEEK_SET)
        msvcrt.locking(fd, msvcrt.LK_UNLCK, 1)
        os.close(fd)
        with contextlib.suppress(OSError):
            path.unlink()
