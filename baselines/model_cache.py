"""Where built models live, and how we know they are still the files we built.

Models converted by the suite (the HED graph, its int8 variant) are written once to a
per-user cache directory and reused by later runs. Every cached file has a sidecar
``<file>.json`` recording its SHA-256 (and how it was made; the int8 model's also holds
its self-check against fp32, see :func:`baselines.hed.int8_self_check`); loading a
cached model re-hashes it once per process and refuses a file that no longer matches.

The directory is, in order of precedence:

1. ``$CSM_BENCH_CACHE`` when set;
2. ``$XDG_CACHE_HOME/csm-bench`` when ``XDG_CACHE_HOME`` is set;
3. ``~/.cache/csm-bench``.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from bench_common.atomic import atomic_write_json

__all__ = [
    "CACHE_ENV",
    "cache_dir",
    "check_recorded_hash",
    "read_record",
    "record_path",
    "sha256_file",
    "write_record",
]

#: Environment variable that overrides the cache directory.
CACHE_ENV = "CSM_BENCH_CACHE"

# Files already verified in this process, keyed by (path, size, mtime): hashing a
# 60 MB model on every detector construction would dominate short runs.
_VERIFIED: set[tuple[str, int, int]] = set()


def cache_dir() -> Path:
    """The model cache directory (not created here).

    Returns
    -------
    pathlib.Path
        ``$CSM_BENCH_CACHE``, else ``$XDG_CACHE_HOME/csm-bench``, else
        ``~/.cache/csm-bench``.

    Examples
    --------
    >>> import os
    >>> os.environ["CSM_BENCH_CACHE"] = "/tmp/csm-cache"
    >>> str(cache_dir())
    '/tmp/csm-cache'
    >>> del os.environ["CSM_BENCH_CACHE"]
    """
    override = os.environ.get(CACHE_ENV)
    if override:
        return Path(override).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "csm-bench"


def sha256_file(path) -> str:
    """Hex SHA-256 digest of a file, read in 1 MiB chunks."""
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def record_path(path) -> Path:
    """The sidecar file holding the record of ``path``: ``<path>.json``."""
    path = Path(path)
    return path.with_name(path.name + ".json")


def write_record(path, **info) -> dict:
    """Hash ``path`` and write its sidecar record (atomically).

    Parameters
    ----------
    path : path-like
        The file to record.
    **info
        Extra JSON-able facts stored alongside (source, versions, build time...).

    Returns
    -------
    dict
        The record, including ``sha256`` and ``size``.
    """
    path = Path(path)
    record = {**info, "file": path.name, "sha256": sha256_file(path), "size": path.stat().st_size}
    atomic_write_json(record_path(path), record)
    _VERIFIED.add(_stamp(path))
    return record


def read_record(path) -> dict | None:
    """The sidecar record of ``path``, or None when there is none or it is unreadable."""
    try:
        record = json.loads(record_path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    ok = isinstance(record, dict) and isinstance(record.get("sha256"), str)
    return record if ok else None


def check_recorded_hash(path, *, fix: str) -> str:
    """Verify that ``path`` still has the SHA-256 recorded when it was built.

    Parameters
    ----------
    path : path-like
        A cached file with a sidecar record.
    fix : str
        What the user should do when the check fails (appended to the message).

    Returns
    -------
    str
        The verified digest.

    Raises
    ------
    ValueError
        When the file or its record is missing, or the digests differ.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"Model file not found: {path}. {fix}")
    record = read_record(path)
    if record is None:
        raise ValueError(f"No valid hash record {record_path(path)} for {path}. {fix}")
    if _stamp(path) in _VERIFIED:
        return record["sha256"]
    actual = sha256_file(path)
    if actual != record["sha256"]:
        raise ValueError(
            f"Model file {path} is corrupt: SHA-256 {actual} does not match the recorded "
            f"{record['sha256']}. {fix}"
        )
    _VERIFIED.add(_stamp(path))
    return actual


def _stamp(path: Path) -> tuple[str, int, int]:
    st = path.stat()
    return (str(path.resolve()), st.st_size, st.st_mtime_ns)
