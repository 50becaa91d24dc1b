"""The one cache key of both runners: a hash of everything that determines a result.

:mod:`benchmarks.running.runner` (a detector on a synthetic case) and
:mod:`benchmarks.bsds.runner` (a detector or a prediction file on a BSDS image) store
each result under :func:`cache_key` of

``code``
    :func:`code_hash`: the source of the packages that compute results and the
    versions of the libraries they compute with;
``params``
    every parameter of the method and of the protocol;
``model``
    the detector's :meth:`~baselines.base.Detector.fingerprint` (its model file's
    digest, "" for methods without one);
``inputs``
    what the method runs on: a synthetic case's description (its scene is a function
    of it and of the code), or the digests of a BSDS image's files;
``cpu``
    :func:`cpu_class`: the instruction-set class of the CPU for methods whose results
    depend on it, else "".

A change to any of them gives another key, so a cached entry is never served for a
result it does not hold.
"""

from __future__ import annotations

import hashlib
import json

from bench_common.cpu import isa_class
from benchmarks.running import provenance

__all__ = ["RESULT_LIBRARIES", "cache_key", "check_worker", "code_hash", "cpu_class"]

#: The libraries whose code computes results (maps, matching, thinning, model runs).
RESULT_LIBRARIES = (
    "numpy",
    "numba",
    "opencv-python-headless",
    "scikit-image",
    "scipy",
    "onnxruntime",
)


def code_hash() -> str:
    """SHA-256 of the result-determining source and the result libraries' versions.

    The source is :func:`benchmarks.running.provenance.code_version`; the versions are
    Python's and those of :data:`RESULT_LIBRARIES`.

    Examples
    --------
    >>> len(code_hash())
    64
    """
    versions = provenance.package_versions()
    libraries = {name: versions[name] for name in ("python", *RESULT_LIBRARIES)}
    return _digest({"source": provenance.code_version(), "libraries": libraries})


def cpu_class(detector) -> str:
    """:func:`bench_common.cpu.isa_class` for a detector whose results depend on the CPU.

    Parameters
    ----------
    detector : baselines.Detector
        Its ``deterministic_across_cpus`` attribute says whether they do.

    Returns
    -------
    str
        The class (e.g. ``"x86-avx2"``), or "" for a detector whose maps are the same
        bits on every CPU.
    """
    return "" if detector.deterministic_across_cpus else isa_class()


def check_worker(detector, *, model: str, cpu: str) -> None:
    """Refuse to compute a result keyed on another model or CPU class than this worker's.

    A worker computes what its client keyed: one that loads another model file (another
    copy, on another machine) or runs a CPU-dependent method on another instruction-set
    class would store its result under a key that does not describe it.

    Parameters
    ----------
    detector : baselines.Detector
        The worker's detector.
    model, cpu : str
        The fingerprint and :func:`cpu_class` the client keyed the task on.

    Raises
    ------
    ValueError
        When the detector's fingerprint or this machine's class differs.
    """
    here = detector.fingerprint()
    if here != model:
        raise ValueError(
            f"Invalid worker for method {detector.name!r}: its model's fingerprint {here!r} "
            f"differs from the client's {model!r}. Give the workers the client's model files."
        )
    here = cpu_class(detector)
    if here != cpu:
        raise ValueError(
            f"Invalid worker for method {detector.name!r}: its results depend on the CPU's "
            f"instruction set, and this worker's class {here!r} differs from the client's "
            f"{cpu!r}. Run it on workers of the client's CPU class."
        )


def cache_key(*, code: str, params: dict, model: str, inputs: dict, cpu: str) -> str:
    """The SHA-256 key of one result (see the module docstring for the fields).

    Parameters
    ----------
    code : str
        :func:`code_hash`.
    params : dict
        Every parameter of the method and of the protocol (JSON-serialisable).
    model : str
        The detector's fingerprint.
    inputs : dict
        What identifies the input data.
    cpu : str
        :func:`cpu_class`.

    Returns
    -------
    str
        64 hexadecimal digits.

    Examples
    --------
    >>> a = cache_key(code="c", params={"t": 1}, model="", inputs={"seed": 0}, cpu="")
    >>> a == cache_key(code="c", params={"t": 1}, model="", inputs={"seed": 0}, cpu="")
    True
    >>> a == cache_key(code="c", params={"t": 1}, model="", inputs={"seed": 0}, cpu="x86-avx2")
    False
    """
    return _digest({"code": code, "params": params, "model": model, "inputs": inputs, "cpu": cpu})


def _digest(payload: dict) -> str:
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
