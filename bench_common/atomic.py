"""Atomic file writes: a reader sees the old file or the whole new one, never half.

Every output of the suite (tables, JSON, images, reports, caches) goes through here:
the bytes are written to a temporary file in the destination's folder, flushed to
disk, then renamed over the destination, which POSIX makes atomic. Ctrl-C never leaves
the temporary file behind: it is held while the file is created and while it is
renamed, and a Ctrl-C in between removes it.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import signal
import tempfile
import threading
from pathlib import Path

__all__ = [
    "atomic_directory",
    "atomic_path",
    "atomic_save_figure",
    "atomic_write_bytes",
    "atomic_write_csv",
    "atomic_write_json",
    "atomic_write_text",
]


class _HeldInterrupt:
    """Hold Ctrl-C (SIGINT) until the block ends, then deliver it.

    Python raises KeyboardInterrupt between any two bytecodes of the main thread, so
    without this a Ctrl-C can land after a temporary file exists and before the code that
    would remove it runs. Only the main thread is ever interrupted, and a process that
    ignores SIGINT (a worker) has nothing to hold.
    """

    def __enter__(self):
        self._previous = None
        if threading.current_thread() is threading.main_thread() and signal.getsignal(
            signal.SIGINT
        ) not in (signal.SIG_IGN, None):
            self._received = False
            self._previous = signal.signal(signal.SIGINT, self._hold)
        return self

    def _hold(self, signum, frame):
        self._received = True

    def __exit__(self, *exc):
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)
            if self._received:
                signal.raise_signal(signal.SIGINT)  # the restored handler acts on it now
        return False


class atomic_path:  # lower case like contextlib.suppress: it is used as ``with atomic_path(p)``
    """``with atomic_path(path) as tmp``: write ``tmp`` (beside ``path``), and it is
    renamed onto ``path`` when the block succeeds.

    For writers that insist on a file name (``DataFrame.to_parquet``,
    ``Figure.savefig``, ``cv2.VideoWriter``). On an exception, Ctrl-C included, the
    temporary file is removed and ``path`` is left untouched. A Ctrl-C while the file is
    renamed waits until ``path`` is complete. The writing itself is never held, so a long
    write (a video) still stops at once.
    """

    def __init__(self, path, *, suffix: str | None = None):
        self.path = Path(path)
        self.suffix = suffix or self.path.suffix or ".tmp"
        self._tmp = None

    def __enter__(self) -> Path:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        try:
            with _HeldInterrupt():
                fd, name = tempfile.mkstemp(
                    dir=self.path.parent, prefix=f".{self.path.name}.", suffix=self.suffix
                )
                self._tmp = Path(name)
                os.close(fd)
        except OSError as exc:
            self._discard()
            raise self._named(exc) from None
        except BaseException:  # a Ctrl-C held above is raised as the block ends
            self._discard()
            raise
        return self._tmp

    def __exit__(self, exc_type, exc, tb):
        try:
            if exc_type is None:
                with _HeldInterrupt():
                    with open(self._tmp, "rb+") as fh:
                        os.fsync(fh.fileno())
                    # mkstemp creates 0600; give the file the mode a plain open() would have.
                    os.chmod(self._tmp, 0o666 & ~_umask())
                    os.replace(self._tmp, self.path)
                    self._tmp = None
            elif isinstance(exc, OSError) and exc.filename == str(self._tmp):
                raise self._named(exc) from None  # the writer's error, e.g. a full disk
        except OSError as error:
            raise self._named(error) from None
        finally:
            self._discard()  # after a failure, or a Ctrl-C held during the rename
        return False

    def _named(self, exc: OSError) -> OSError:
        """``exc`` about the destination: the temporary file's name means nothing to a
        user (a rename onto a directory, a folder that cannot be written)."""
        if exc.filename is None or exc.filename == str(self.path):
            return exc
        return type(exc)(exc.errno, exc.strerror, str(self.path))

    def _discard(self) -> None:
        if self._tmp is not None:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self._tmp)


@contextlib.contextmanager
def atomic_directory(path):
    """``with atomic_directory(path) as tmp``: fill the directory ``tmp`` (beside ``path``),
    and it replaces ``path`` (the directory and all it held) when the block succeeds.

    On an exception, Ctrl-C included, ``tmp`` is removed and ``path`` is left untouched.
    The replacement is two renames held against Ctrl-C (the old directory aside, the new
    one into place; the old one is put back if the second fails), then the old one is
    removed. A symbolic link ``path`` is followed: its target is replaced.
    """
    path = Path(path)
    if path.is_symlink():
        path = path.resolve()
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = None
    try:
        with _HeldInterrupt():
            tmp = Path(tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp"))
        yield tmp
        with _HeldInterrupt():
            # mkdtemp creates 0700; give the folder the mode a plain mkdir() would have.
            os.chmod(tmp, 0o777 & ~_umask())
            old = None
            if path.is_dir():
                old = Path(
                    tempfile.mkdtemp(dir=path.parent, prefix=f".{path.name}.", suffix=".old")
                )
                os.replace(path, old)  # onto the empty folder just made
            try:
                os.replace(tmp, path)
            except BaseException:
                if old is not None:
                    os.replace(old, path)
                raise
            if old is not None:
                shutil.rmtree(old, ignore_errors=True)
    finally:
        if tmp is not None:  # gone already after a success
            shutil.rmtree(tmp, ignore_errors=True)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_bytes(path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically and return the path."""
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
    return path


def atomic_write_text(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically and return the path."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_csv(path, table) -> Path:
    """Write ``table`` (a pandas DataFrame, or rows as dicts) as CSV atomically.

    Every CSV of the suite goes through here, so they all share pandas' formatting.
    """
    import pandas as pd

    frame = table if isinstance(table, pd.DataFrame) else pd.DataFrame(list(table))
    return atomic_write_text(path, frame.to_csv(index=False))


def atomic_write_json(path, obj, *, indent: int = 2) -> Path:
    """Write ``obj`` as JSON (sorted keys, trailing newline) atomically."""
    text = json.dumps(obj, indent=indent, sort_keys=True, allow_nan=False, default=_default)
    return atomic_write_text(path, text + "\n")


def atomic_save_figure(fig, path, *, dpi: int = 120) -> Path:
    """Save a matplotlib figure as PNG atomically, then close it (frees its memory)."""
    import matplotlib.pyplot as plt

    path = Path(path)
    try:
        with atomic_path(path, suffix=".png") as tmp:
            fig.savefig(tmp, dpi=dpi, format="png")
    finally:
        plt.close(fig)
    return path


def _default(value):
    import numpy as np

    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    raise TypeError(f"Object of type {type(value).__name__} is not JSON serialisable")
