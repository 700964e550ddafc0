"""GFM tables of a Markdown text, read by a real parser (markdown-it-py's table rule), not by
splitting lines on '|': what a reader's renderer shows is what the tests check."""
from __future__ import annotations

from dataclasses import dataclass, field

from markdown_it import MarkdownIt
from markdown_it.rules_block.table import escapedSplit

_MD = MarkdownIt("commonmark").enable("table")


@dataclass
class Table:
    """One parsed table: ``header`` and ``rows`` (cell text as written, inline Markdown
    kept, e.g. '**0**'; the parser pads short rows and drops extra cells), ``first_line``
    (0-based source line of the header) and ``written`` (how many cells each source row
    really holds, split as the table rule splits it: unescaped '|' only)."""

    header: list
    first_line: int
    rows: list = field(default_factory=list)
    written: list = field(default_factory=list)


def _cells(line: str) -> int:
    cols = escapedSplit(line.strip())
    if cols and cols[0] == "":
        cols.pop(0)
    if cols and cols[-1] == "":
        cols.pop()
    return len(cols)


def tables(md: str) -> list:
    """Every table of ``md`` as the GFM table rule parses it."""
    src = md.splitlines()
    out, row, head = [], None, False
    for t in _MD.parse(md):
        if t.type == "table_open":
            out.append(Table([], t.map[0]))
        elif t.type == "thead_open":
            head = True
        elif t.type == "thead_close":
            head = False
        elif t.type == "tr_open":
            row = []
            if not head:
                out[-1].written.append(_cells(src[t.map[0]]))
        elif t.type == "inline" and row is not None:
            row.append(t.content)
        elif t.type == "tr_close":
            if head:
                out[-1].header = row
            else:
                out[-1].rows.append(row)
            row = None
    return out


def pipe_lines_outside_tables(md: str) -> list:
    """Source lines (0-based) that start with '|' but belong to no parsed table: a header
    whose cell count differs from its delimiter row's makes no table at all."""
    inside = set()
    for t in tables(md):
        inside.update(range(t.first_line, t.first_line + 2 + len(t.rows)))
    return [i for i, ln in enumerate(md.splitlines()) if ln.lstrip().startswith("|") and i not in inside]


def broken(md: str) -> list:
    """Every way a table of ``md`` fails to render as written, as readable strings (empty:
    every line starting with '|' is in a table, every row has its header's cell count)."""
    src = md.splitlines()
    bad = [f"line {i + 1} is in no table: {src[i][:120]}" for i in pipe_lines_outside_tables(md)]
    for t in tables(md):
        for k, n in enumerate(t.written):
            if n != len(t.header):
                line = t.first_line + 2 + k
                bad.append(f"line {line + 1}: {n} cells under a header of {len(t.header)}: {src[line][:120]}")
    return bad


def table_after(md: str, heading: str):
    """(header, rows) of the first table after the line ``heading``."""
    start = md.splitlines().index(heading)
    t = next(t for t in tables(md) if t.first_line > start)
    return t.header, t.rows
