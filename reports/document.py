"""A report as a list of blocks, and its Markdown rendering.

The builder assembles headings, paragraphs, bullet lists, tables and figures once;
:func:`render_markdown` here and :func:`reports.html.render_html` turn the same blocks
into the two outputs, so they never drift apart. Text is plain: Markdown gets it as is,
HTML escaped (inline ``code`` in backticks is the one markup both understand).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import pandas as pd

__all__ = [
    "Bullets",
    "Figure",
    "Heading",
    "Paragraph",
    "Table",
    "fmt_number",
    "markdown_table",
    "render_markdown",
    "slug",
]


@dataclass(frozen=True)
class Heading:
    text: str
    level: int = 2


@dataclass(frozen=True)
class Paragraph:
    text: str


@dataclass(frozen=True)
class Bullets:
    items: tuple[str, ...]


@dataclass(frozen=True)
class Table:
    """A display table (cells already formatted as text) and the CSV holding its numbers."""

    frame: pd.DataFrame
    caption: str = ""
    csv: str | None = None  # path relative to the report


@dataclass(frozen=True)
class Figure:
    """A PNG figure: ``path`` relative to the report, ``data`` its bytes (for HTML)."""

    path: str
    caption: str
    data: bytes = field(repr=False, default=b"")


def slug(text: str) -> str:
    """An anchor id for a heading: lower case, runs of other characters -> '-'."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "section"


def fmt_number(value, *, digits: int = 4) -> str:
    """A number for a table cell: ``digits`` decimals, 4 significant for small/large
    magnitudes, an em dash for a missing value."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "\u2014"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int):
        return str(value)
    value = float(value)
    if value != 0 and (abs(value) < 10 ** (-digits + 1) or abs(value) >= 10**5):
        return f"{value:.{digits}g}"
    return f"{value:.{digits}f}"


def _cell(value) -> str:
    text = fmt_number(value) if isinstance(value, (int, float)) or value is None else str(value)
    return text.replace("|", "\\|").replace("\n", " ")


def markdown_table(frame: pd.DataFrame) -> str:
    """A GitHub-flavoured Markdown table of ``frame`` (no index).

    Numeric columns are right-aligned; ``|`` in cells is escaped. An empty frame gives
    a header and separator only.

    Examples
    --------
    >>> print(markdown_table(pd.DataFrame({"a": ["x"], "b": [1.5]})))
    | a | b |
    |---|--:|
    | x | 1.5000 |
    """
    header = [_cell(str(c)) for c in frame.columns]
    align = ["--:" if pd.api.types.is_numeric_dtype(frame[c]) else "---" for c in frame.columns]
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(align) + "|"]
    for row in frame.itertuples(index=False):
        lines.append("| " + " | ".join(_cell(v) for v in row) + " |")
    return "\n".join(lines)


def render_markdown(blocks) -> str:
    """The blocks as one Markdown document."""
    parts = []
    for block in blocks:
        if isinstance(block, Heading):
            parts.append(f"{'#' * block.level} {block.text}")
        elif isinstance(block, Paragraph):
            parts.append(block.text)
        elif isinstance(block, Bullets):
            parts.append("\n".join(f"- {item}" for item in block.items))
        elif isinstance(block, Table):
            text = markdown_table(block.frame)
            if block.caption:
                text = f"*{block.caption}*\n\n{text}"
            if block.csv:
                text += f"\n\nCSV: [{block.csv}]({block.csv})"
            parts.append(text)
        elif isinstance(block, Figure):
            parts.append(f"![{block.caption}]({block.path})\n\n*{block.caption}*")
        else:  # a bug in the builder, not a user error
            raise TypeError(f"Unknown block {type(block).__name__}")
    return "\n\n".join(parts) + "\n"
