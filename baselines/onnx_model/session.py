"""onnxruntime sessions for ONNX edge models, and the optional dependencies they need.

:func:`require` imports ``onnxruntime``, ``onnx`` or ``h5py`` or names the command that
installs them; :func:`get_session` keeps one session per model file, thread count and
graph optimisation level per process, :func:`open_session` makes an unshared one;
:func:`session_optimization` reads the level (argument or environment).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

__all__ = [
    "INSTALL_HINT",
    "MAX_THREADS",
    "OPTIMIZATION_LEVELS",
    "OPTIMIZATION_VARIABLE",
    "MissingDependencyError",
    "check_threads",
    "get_session",
    "open_session",
    "require",
    "session_optimization",
]

#: What to run when an optional dependency of ONNX models is missing.
INSTALL_HINT = "pip install 'csm-bench[onnx]'"

#: More intra-op threads than this is a typo, not a machine: onnxruntime would try to
#: start them all.
MAX_THREADS = 256

#: onnxruntime's graph optimisation levels by the names :func:`session_optimization` takes.
#: Below "all" there is no NCHWc layout (whose block size MLAS picks by CPU), so float
#: convolutions sum in another order: what benchmarks.checks.regression measures the spread with.
OPTIMIZATION_LEVELS = {
    "all": "ORT_ENABLE_ALL",
    "extended": "ORT_ENABLE_EXTENDED",
    "basic": "ORT_ENABLE_BASIC",
    "disable_all": "ORT_DISABLE_ALL",
}
#: Environment variable that sets the level of every session built after it is set.
OPTIMIZATION_VARIABLE = "CSM_BENCH_ORT_OPTIMIZATION"

# One onnxruntime session per (model file, thread count, optimisation level) per
# process: creating one costs far more than running a small image. The file's size and
# mtime are part of the key so that a rebuilt model is not served from a stale session.
_SESSIONS: dict[tuple[str, int, int, int, str], object] = {}


class MissingDependencyError(ImportError, ValueError):
    """An optional dependency is missing.

    Both an ``ImportError`` (what it is) and a ``ValueError`` (so that runners and the
    CLI, which report ``ValueError`` as a one-line user error, show the install hint).
    """


def require(module: str):
    """Import an optional dependency (``onnxruntime``, ``onnx``, ``h5py``) or explain.

    Raises
    ------
    MissingDependencyError
        Naming the missing module and the install command.
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise MissingDependencyError(
            f"ONNX edge models need the Python package {module!r}, which is not installed. "
            f"Install it with: {INSTALL_HINT}"
        ) from exc


def session_optimization(optimization: str | None = None) -> str:
    """onnxruntime's graph optimisation level: ``optimization``, else the environment's.

    The environment variable :data:`OPTIMIZATION_VARIABLE` sets the level of every
    session built after it is set (a run's worker processes inherit it); unset, "all".

    Raises
    ------
    ValueError
        When the level (given or from the environment) is not one of
        :data:`OPTIMIZATION_LEVELS`.
    """
    where = "optimization"
    if optimization is None:
        optimization = os.environ.get(OPTIMIZATION_VARIABLE) or "all"
        where = OPTIMIZATION_VARIABLE
    if optimization not in OPTIMIZATION_LEVELS:
        raise ValueError(
            f"Invalid {where}. Should be one of {', '.join(OPTIMIZATION_LEVELS)}. "
            f"Got: {optimization!r}"
        )
    return optimization


def get_session(path, *, threads: int = 1, optimization: str | None = None):
    """The process-wide onnxruntime ``InferenceSession`` for ``path``, ``threads`` and level.

    Built by :func:`open_session` on first use, then shared.

    Parameters
    ----------
    path : path-like
        An ``.onnx`` file.
    threads : int, optional
        Intra-op threads. 1 (the default) gives run-to-run identical results and fair
        single-core timings.
    optimization : str, optional
        Graph optimisation level, see :func:`session_optimization`.

    Returns
    -------
    onnxruntime.InferenceSession

    Raises
    ------
    ValueError
        When the file is missing or onnxruntime cannot load it.
    """
    path, threads, optimization = _session_args(path, threads, optimization)
    st = path.stat()
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns, threads, optimization)
    session = _SESSIONS.get(key)
    if session is None:
        session = _SESSIONS[key] = open_session(path, threads=threads, optimization=optimization)
    return session


def _session_args(path, threads, optimization) -> tuple[Path, int, str]:
    """The checked arguments of :func:`get_session` and :func:`open_session`."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"ONNX model file not found: {path}")
    return path, check_threads(threads), session_optimization(optimization)


def open_session(path, *, threads: int = 1, optimization: str | None = None):
    """A new onnxruntime ``InferenceSession`` for ``path``, not shared.

    For a file that is about to be renamed or deleted (a model checked before it is
    cached), whose session :func:`get_session` would keep for nothing. The options are
    those of :func:`get_session`: CPU, sequential, ``threads`` intra-op threads.

    Raises
    ------
    ValueError
        When the file is missing or onnxruntime cannot load it, or an argument is invalid.
    """
    path, threads, optimization = _session_args(path, threads, optimization)
    ort = require("onnxruntime")
    options = ort.SessionOptions()
    options.intra_op_num_threads = threads
    options.inter_op_num_threads = 1
    options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    level = OPTIMIZATION_LEVELS[optimization]
    options.graph_optimization_level = getattr(ort.GraphOptimizationLevel, level)
    options.log_severity_level = 3  # errors only: no warnings on stderr per session
    try:
        return ort.InferenceSession(
            str(path), sess_options=options, providers=["CPUExecutionProvider"]
        )
    except Exception as exc:  # onnxruntime raises its own exception types
        raise ValueError(
            f"Cannot load ONNX model {path}: the file is corrupt or not an ONNX model "
            f"({type(exc).__name__}: {str(exc).strip().splitlines()[0][:200]}). "
            "Re-export or rebuild it."
        ) from None


def check_threads(threads) -> int:
    """``threads`` as an int, checked: an integer in [1, :data:`MAX_THREADS`].

    Raises
    ------
    ValueError
        Naming ``threads`` and the value received.
    """
    if (
        isinstance(threads, bool)
        or not isinstance(threads, (int, np.integer))
        or not 1 <= threads <= MAX_THREADS
    ):
        raise ValueError(
            f"Invalid threads. Should be an integer in [1, {MAX_THREADS}]. Got: {threads!r}"
        )
    return int(threads)
