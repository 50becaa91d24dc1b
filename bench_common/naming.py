"""Names: the "did you mean" error of every name lookup of the suite, and file names as text.

Shapes and degradations (``synthetic``), methods (``baselines.registry``) and metrics
(``benchmarks.metrics``) all answer an unknown name with this one message
(:func:`unknown_name_error`). :func:`display_name` writes a file name any terminal, report
or HTML page can show.
"""

from __future__ import annotations

import difflib
import os

__all__ = ["display_name", "unknown_name_error"]


def unknown_name_error(kind: str, name, names, *, context: str = "") -> ValueError:
    """Build the ``ValueError`` for a name that is not among ``names``.

    Parameters
    ----------
    kind : str
        What was looked up, e.g. ``"shape"`` or ``"parameter"``.
    name : object
        The name received.
    names : iterable of str
        The valid names.
    context : str, optional
        Appended after the name, e.g. ``" for shape 'circle'"``.

    Returns
    -------
    ValueError
        ``Unknown shape 'x'. Did you mean 'y'? Available: a, b, c``.

    Examples
    --------
    >>> str(unknown_name_error("shape", "circel", ["circle", "triangle"]))
    "Unknown shape 'circel'. Did you mean 'circle'? Available: circle, triangle"
    """
    names = sorted(names)
    close = difflib.get_close_matches(str(name), names, n=3, cutoff=0.5)
    hint = f" Did you mean {', '.join(repr(c) for c in close)}?" if close else ""
    return ValueError(f"Unknown {kind} {name!r}{context}.{hint} Available: {', '.join(names)}")


def display_name(name) -> str:
    r"""``name`` (a str or path) as text any terminal prints: the bytes of a file name
    that are not valid UTF-8 are written ``\xNN``, as ``ls -b`` does.

    Examples
    --------
    >>> display_name(os.fsdecode(b"caf\xe9.png"))
    'caf\\xe9.png'
    >>> display_name("café.png")
    'café.png'
    """
    return os.fsencode(os.fspath(name)).decode("utf-8", "backslashreplace")
