"""Reading one of the results' JSON files, with the suite's message when it is not JSON."""

from __future__ import annotations

import json
from pathlib import Path

__all__ = ["read_json"]


def read_json(path: Path, name: str):
    """The JSON value in ``path``, a results file called ``name`` in messages.

    Parameters
    ----------
    path : pathlib.Path
        The file.
    name : str
        What the file is (``"metadata.json"``), for the message.

    Returns
    -------
    object
        The decoded value, of any JSON type (the caller checks it).

    Raises
    ------
    ValueError
        Not UTF-8 text, or not JSON: the message names the file and where it fails.
    """
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise ValueError(
            f"Invalid {name} {str(path)!r}: not UTF-8 text: {exc.reason} at byte {exc.start}"
        ) from None
    except json.JSONDecodeError as exc:
        raise ValueError(
            f"Invalid {name} {str(path)!r}: not valid JSON: {exc.msg} at line "
            f"{exc.lineno}, column {exc.colno}"
        ) from None
