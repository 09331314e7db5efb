"""The static book's navigation and search, as a reader uses them from disk or served (#28).

Set up by ``vaultbook_sphinx`` (HTML builds only); the scripts are in ``book/_ext/static``.

* ``vaultbook_toggles.js``, on every page: the visible sidebar buttons open their drawers on a
  phone (the theme scripts bind only the first, hidden button of each class).
* ``vaultbook_search.js``, on the search page: one entry per page, and excerpts from disk.
  Sphinx's search fetches each result page for its excerpt, which a browser refuses for
  ``file://`` URLs; the script answers those requests, from disk only, with
  ``_static/vaultbook_pages.js``, written here when the build finishes: the main content
  (``role="main"``) of every built page, its tags and ids kept (excerpts of an anchored
  block), its images, scripts, styles and header links left out.
"""

from __future__ import annotations

import json
import re
from html import escape
from html.parser import HTMLParser
from pathlib import Path

STATIC = Path(__file__).resolve().parent / "static"
TOGGLES_JS = "vaultbook_toggles.js"
SEARCH_JS = "vaultbook_search.js"
PAGES_JS = "vaultbook_pages.js"
# elements without an end tag, and elements whose content no excerpt shows
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source",
        "track", "wbr"}  # fmt: skip
SKIPPED = {"script", "style", "svg", "noscript", "template", "button"}


class _MainContent(HTMLParser):
    """The element with ``role="main"`` of a page, reduced to its tags, ids and text."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.depth = 0  # open elements inside the main one (0: outside it)
        self.skipped = 0  # open elements inside a skipped one
        self.parts: list[str] = []

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if self.depth == 0:
            if attrs.get("role") == "main" and not self.parts:
                self.depth = 1
                self.parts.append('<div role="main">')
            return
        if tag in VOID:
            return
        if self.skipped or tag in SKIPPED or "headerlink" in (attrs.get("class") or ""):
            self.skipped += 1
            return
        self.depth += 1
        ident = f' id="{escape(attrs["id"])}"' if attrs.get("id") else ""
        self.parts.append(f"<{tag}{ident}>")

    def handle_endtag(self, tag):
        if self.depth == 0 or tag in VOID:
            return
        if self.skipped:
            self.skipped -= 1
            return
        self.depth -= 1
        self.parts.append("</div>" if self.depth == 0 else f"</{tag}>")

    def handle_data(self, data):
        if self.depth and not self.skipped:
            self.parts.append(escape(re.sub(r"\s+", " ", data), quote=False))


def main_content(html: str) -> str:
    """The main content of a built page as :data:`PAGES_JS` holds it (empty: none found)."""
    parser = _MainContent()
    parser.feed(html)
    parser.close()
    return "".join(parser.parts)


def _add_static(app):
    if app.builder.format != "html":
        return
    app.config.html_static_path.append(str(STATIC))
    app.add_js_file(TOGGLES_JS, loading_method="defer")


def _search_page(app, pagename, templatename, context, doctree):
    if pagename == "search":  # after searchtools.js, before its query runs
        app.add_js_file(SEARCH_JS, loading_method="defer")


def _write_pages(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    out = Path(app.outdir)
    pages = {}
    for doc in sorted(app.env.found_docs):
        page = out / f"{doc}{app.builder.out_suffix}"
        if page.is_file():
            pages[doc] = main_content(page.read_text(encoding="utf-8"))
    target = out / "_static" / PAGES_JS
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(f"window.VAULTBOOK_PAGES = {json.dumps(pages)};\n", encoding="utf-8")


def setup(app):
    app.connect("builder-inited", _add_static)
    app.connect("html-page-context", _search_page)
    app.connect("build-finished", _write_pages)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
