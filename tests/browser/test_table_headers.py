"""The built book's tables read as words (issue #28): no header that is code or raw formatting.

Browser-independent: the HTML of the chapters under ``_build/html/notebooks`` is parsed with the
standard library. Every ``<th>`` of a table (column headers, row labels, index names) must not
be an identifier (``mass_fraction``, ``DELTA_HVH``: the pattern :func:`vaultlib.views.report.
check_headers` refuses), a float in pandas's raw six decimals (``0.170000``) or a power written
``^2``; no header row may be only an index's names over blanks, and no table may show a bare
0..n row number. The build is ``make book``'s (the ``built_book`` fixture builds it when
missing), so the check runs with the browser suite, after the build.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from html.parser import HTMLParser

import pytest
from browser.pages import toc_pages

from vaultlib.views.report import IDENTIFIER

RAW_FLOAT = re.compile(r"^-?\d+\.\d{6}$")  # pandas's default float format
POWER = re.compile(r"\^-?\d")


@dataclass
class Cell:
    text: str
    classes: set[str]


@dataclass
class Table:
    id: str
    head: list[list[Cell]] = field(default_factory=list)
    body: list[list[Cell]] = field(default_factory=list)


class _Tables(HTMLParser):
    """Every top-level ``<table>`` of a page: its header and body rows of cells."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tables: list[Table] = []
        self._depth = 0
        self._part = "body"
        self._row: list[Cell] | None = None
        self._cell: Cell | None = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "table":
            self._depth += 1
            if self._depth == 1:
                self.tables.append(Table(attrs.get("id") or "(no id)"))
        if self._depth != 1:
            return
        if tag in ("thead", "tbody"):
            self._part = "head" if tag == "thead" else "body"
        elif tag == "tr":
            self._row = []
        elif tag in ("th", "td") and self._row is not None:
            classes = set((attrs.get("class") or "").split()) | {tag}
            self._cell = Cell("", classes)

    def handle_endtag(self, tag):
        if tag == "table":
            self._depth -= 1
            self._part = "body"
        if self._depth != 1:
            return
        if tag in ("th", "td") and self._cell is not None and self._row is not None:
            self._cell.text = " ".join(self._cell.text.split())
            self._row.append(self._cell)
            self._cell = None
        elif tag == "tr" and self._row is not None:
            getattr(self.tables[-1], self._part).append(self._row)
            self._row = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.text += data


def tables(html: str) -> list[Table]:
    parser = _Tables()
    parser.feed(html)
    return parser.tables


def problems(table: Table) -> list[str]:
    """What a reader would trip over in ``table``'s headers, one line each."""
    out = []
    headers = [c for row in table.head + table.body for c in row if "th" in c.classes]
    for cell in headers:
        if IDENTIFIER.match(cell.text):
            out.append(f"header {cell.text!r} is an identifier, not words")
        elif RAW_FLOAT.match(cell.text):
            out.append(f"header {cell.text!r} is a float in raw formatting")
        elif POWER.search(cell.text):
            out.append(f"header {cell.text!r} writes a power with ^")
    for row in table.head:  # pandas's row of index names: names, then blanks to the end
        texts = [c.text for c in row]
        named = next((i for i, t in enumerate(texts) if not t), len(texts))
        if 0 < named < len(texts) and not any(texts[named:]):
            out.append(f"a header row of index names over blanks: {texts}")
    labels = [row[0].text for row in table.body if row and "row_heading" in row[0].classes]
    corner = [c.text for c in table.head[-1][:1]] if table.head else [""]
    if len(labels) > 1 and labels == [str(i) for i in range(len(labels))] and not corner[0]:
        out.append(f"a bare row number 0..{len(labels) - 1} as row labels")
    return out


def test_problems_names_each_kind_of_raw_header():
    html = """<table id="t"><thead>
      <tr><th class="blank level0">&nbsp;</th><th class="col_heading">mass_fraction</th>
          <th class="col_heading">0.170000</th><th class="col_heading">kg m^2</th></tr>
      <tr><th class="index_name level0">segment</th><th class="blank">&nbsp;</th></tr>
    </thead><tbody>
      <tr><th class="row_heading level0">0</th><td>1</td></tr>
      <tr><th class="row_heading level0">DELTA_HVH</th><td>2</td></tr>
    </tbody></table>
    <table><thead><tr><th>trial 1</th><th>ΔHVH (m/s)</th></tr></thead></table>"""
    found = [problems(t) for t in tables(html)]
    assert len(found) == 2 and found[1] == []
    text = "\n".join(found[0])
    for expected in ("'mass_fraction'", "'DELTA_HVH'", "'0.170000'", "'kg m^2'", "index names"):
        assert expected in text
    bare = '<table><tbody><tr><th class="row_heading">0</th></tr>'
    bare += '<tr><th class="row_heading">1</th></tr></tbody></table>'
    assert problems(tables(bare)[0]) == ["a bare row number 0..1 as row labels"]


@pytest.mark.parametrize("doc", [d for d in toc_pages() if d.startswith("notebooks/")])
def test_every_table_header_of_the_built_book_reads_as_words(built_book, doc):
    page = built_book / f"{doc}.html"
    found = [
        f"{page.name} table {t.id}: {p}"
        for t in tables(page.read_text(encoding="utf-8"))
        for p in problems(t)
    ]
    assert not found, "tables with raw headers:\n" + "\n".join(found)
