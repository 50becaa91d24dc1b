"""The CPU's instruction-set extensions, as far as they can change a result or a time.

Exact methods (CSM, Sobel, Canny) give the same bits on every CPU. ONNX models do
not: onnxruntime's MLAS library picks its convolution kernels by instruction set at
start-up, and int8 kernels in particular compute differently with and without VNNI
(``vpmaddubsw`` saturates 16-bit pair sums on AVX2; VNNI accumulates in 32 bits).
So provenance records the flags, and cache keys of such methods include
:func:`isa_class`.

Flags are read from ``/proc/cpuinfo`` on Linux (x86 ``flags``, ARM ``Features``), and
otherwise from numpy's runtime dispatch table, which covers macOS and Windows.
"""

from __future__ import annotations

import platform
from functools import lru_cache
from pathlib import Path

__all__ = ["ISA_FLAGS", "cpu_flags", "isa_class"]

#: The flags worth recording, in the spelling of Linux's ``/proc/cpuinfo``.
ISA_FLAGS = {
    "x86": (
        "sse4_2",
        "avx",
        "avx2",
        "fma",
        "f16c",
        "avx512f",
        "avx512bw",
        "avx512vl",
        "avx512_vnni",
        "avx_vnni",
        "avx512_bf16",
        "amx_int8",
    ),
    "arm": ("asimd", "asimddp", "i8mm", "sve", "sve2", "bf16"),
}

# numpy's names for the same flags (used where /proc/cpuinfo is not available).
_NUMPY_NAMES = {
    "SSE42": "sse4_2",
    "AVX": "avx",
    "AVX2": "avx2",
    "FMA3": "fma",
    "F16C": "f16c",
    "AVX512F": "avx512f",
    "AVX512BW": "avx512bw",
    "AVX512VL": "avx512vl",
    "AVX512VNNI": "avx512_vnni",
    "AVX512BF16": "avx512_bf16",
    "ASIMD": "asimd",
    "ASIMDDP": "asimddp",
    "SVE": "sve",
}

# From the most capable class down; the first whose flags are all present names the CPU.
_CLASSES = (
    ("x86-amx", ("amx_int8",)),
    ("x86-avx512vnni", ("avx512_vnni",)),
    ("x86-avxvnni", ("avx_vnni",)),
    ("x86-avx512", ("avx512f", "avx512bw")),
    ("x86-avx2", ("avx2", "fma")),
    ("x86-sse", ()),
    ("arm-i8mm", ("i8mm",)),
    ("arm-dotprod", ("asimddp",)),
    ("arm-neon", ()),
)


def _family(machine: str) -> str:
    machine = machine.lower()
    if machine in ("x86_64", "amd64", "i386", "i686", "x86"):
        return "x86"
    if machine.startswith(("arm", "aarch64")):
        return "arm"
    return "other"


def _proc_flags(text: str, family: str) -> set[str]:
    key = "flags" if family == "x86" else "features"
    for line in text.splitlines():
        name, sep, value = line.partition(":")
        if sep and name.strip().lower() == key:
            return set(value.split())
    return set()


def _numpy_flags() -> set[str]:
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # numpy < 2
        try:
            from numpy.core._multiarray_umath import __cpu_features__ as features
        except ImportError:
            return set()
    return {flag for name, flag in _NUMPY_NAMES.items() if features.get(name)}


@lru_cache(maxsize=1)
def cpu_flags() -> dict:
    """The machine's architecture and the :data:`ISA_FLAGS` it has.

    Returns
    -------
    dict
        ``{"machine": "x86_64", "flags": ["avx", "avx2", ...], "class": "x86-avx2"}``:
        the flags sorted, ``class`` as :func:`isa_class`.

    Examples
    --------
    >>> info = cpu_flags()
    >>> sorted(info)
    ['class', 'flags', 'machine']
    >>> info["class"] == isa_class()
    True
    """
    machine = platform.machine() or "unknown"
    family = _family(machine)
    try:
        found = _proc_flags(Path("/proc/cpuinfo").read_text(), family)
    except OSError:
        found = set()
    if not found:
        found = _numpy_flags()
    wanted = ISA_FLAGS.get(family, ())
    flags = sorted(f for f in found if f in wanted)
    return {"machine": machine, "flags": flags, "class": _classify(family, set(flags))}


def _classify(family: str, flags: set[str]) -> str:
    for name, needs in _CLASSES:
        if name.startswith(family + "-") and all(f in flags for f in needs):
            return name
    return f"{family}-generic"


def isa_class() -> str:
    """The instruction-set class that decides which onnxruntime kernels run.

    One of ``x86-amx``, ``x86-avx512vnni``, ``x86-avxvnni``, ``x86-avx512``,
    ``x86-avx2``, ``x86-sse``, ``arm-i8mm``, ``arm-dotprod``, ``arm-neon``, or
    ``<family>-generic`` on other architectures.

    Examples
    --------
    >>> isa_class().split("-")[0] in ("x86", "arm", "other")
    True
    """
    return cpu_flags()["class"]
