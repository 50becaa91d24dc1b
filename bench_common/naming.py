"""The "did you mean" error of every name lookup of the suite.

Shapes and degradations (``synthetic``), methods (``baselines.registry``) and metrics
(``benchmarks.metrics``) all answer an unknown name with this one message.
"""

from __future__ import annotations

import difflib

__all__ = ["unknown_name_error"]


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
