"""The report as one self-contained HTML file.

Figures are embedded as base64 ``data:`` URIs and the style sheet is inline, so the
file references nothing outside itself (no scripts, no fonts, no remote images). Every
piece of text goes through :func:`html.escape`.
"""

from __future__ import annotations

import base64
import html
import re

from .document import Bullets, Figure, Heading, Paragraph, Table, fmt_number, slug

__all__ = ["render_html"]

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 2rem auto;
       max-width: 72rem; padding: 0 1rem; color: #1a1a1a; line-height: 1.45; }
h1 { border-bottom: 2px solid #333; padding-bottom: .3rem; }
h2 { border-bottom: 1px solid #bbb; padding-bottom: .2rem; margin-top: 2.2rem; }
table { border-collapse: collapse; margin: .6rem 0 1.2rem; font-size: .85rem; }
th, td { border: 1px solid #ccc; padding: .25rem .5rem; vertical-align: top; }
th { background: #f0f0f0; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
caption { caption-side: top; text-align: left; font-style: italic; padding: .3rem 0; }
figure { margin: 1rem 0; overflow-x: auto; }
figure img { border: 1px solid #ddd; } /* at its own size: a scaled map loses thin lines */
figcaption { font-style: italic; font-size: .9rem; }
code { background: #f4f4f4; padding: 0 .2rem; }
nav ol { columns: 2; }
.pass { color: #1b6e20; font-weight: 600; } .fail { color: #b00020; font-weight: 600; }
.nodata { color: #777; }
"""

_VERDICT_CLASS = {
    "reproduced": "pass",
    "holds": "pass",
    "not reproduced": "fail",
    "fails": "fail",
    "no data": "nodata",
    "n/a": "nodata",
}


def _inline(text: str) -> str:
    """Escape ``text``; `backticked` spans become <code>."""
    parts = re.split(r"`([^`]*)`", text)
    return "".join(
        f"<code>{html.escape(p)}</code>" if i % 2 else html.escape(p) for i, p in enumerate(parts)
    )


def _table(block: Table) -> str:
    frame = block.frame
    rows = []
    for row in frame.itertuples(index=False):
        cells = []
        for value in row:
            numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
            text = fmt_number(value) if numeric else str(value)
            cls = "num" if numeric else _VERDICT_CLASS.get(text, "")
            attr = f' class="{cls}"' if cls else ""
            cells.append(f"<td{attr}>{_inline(text)}</td>")
        rows.append("<tr>" + "".join(cells) + "</tr>")
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in frame.columns)
    caption = f"<caption>{_inline(block.caption)}</caption>" if block.caption else ""
    note = f'<p class="nodata">CSV: <code>{html.escape(block.csv)}</code></p>' if block.csv else ""
    return (
        f"<table>{caption}<thead><tr>{head}</tr></thead><tbody>{''.join(rows)}"
        f"</tbody></table>{note}"
    )


def _figure(block: Figure) -> str:
    data = base64.b64encode(block.data).decode("ascii")
    alt = html.escape(block.caption, quote=True)
    return (
        f'<figure><img src="data:image/png;base64,{data}" alt="{alt}">'
        f"<figcaption>{_inline(block.caption)}</figcaption></figure>"
    )


def render_html(blocks, *, title: str) -> str:
    """The blocks as one HTML document with a table of contents of the level-2 headings."""
    body, toc = [], []
    for block in blocks:
        if isinstance(block, Heading):
            anchor = slug(block.text)
            level = min(max(block.level, 1), 6)
            body.append(f'<h{level} id="{anchor}">{_inline(block.text)}</h{level}>')
            if level == 2:
                toc.append(f'<li><a href="#{anchor}">{_inline(block.text)}</a></li>')
        elif isinstance(block, Paragraph):
            body.append(f"<p>{_inline(block.text)}</p>")
        elif isinstance(block, Bullets):
            body.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in block.items) + "</ul>")
        elif isinstance(block, Table):
            body.append(_table(block))
        elif isinstance(block, Figure):
            body.append(_figure(block))
        else:  # a bug in the builder, not a user error
            raise TypeError(f"Unknown block {type(block).__name__}")
    if toc:  # the contents go right after the title
        nav = f"<nav><h2>Contents</h2><ol>{''.join(toc)}</ol></nav>"
        body.insert(1 if body and body[0].startswith("<h1") else 0, nav)
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head>\n<body>\n"
        + "\n".join(body)
        + "\n</body></html>\n"
    )
