"""Search as a reader uses it, opened from disk and served; no machine path on any page (#28).

Sphinx's search fetch()es every result page for its excerpt, which a browser refuses for
``file://`` URLs: from disk a query gave three console errors per result and titles without
excerpts, and a glossary word listed the Glossary once per matching term besides its text
match. book/_ext/static/vaultbook_search.js keeps one entry per page and, from disk, answers
those requests from ``_static/vaultbook_pages.js`` (book/_ext/vaultbook_offline.py). Here a
glossary word is searched from disk and over http: no console error, every page listed once,
every entry with an excerpt holding the word.

And the built book names no absolute path of the checkout it was built in (the execution page
printed the data directory as ``/work/.../data/trials``).
"""

from __future__ import annotations

import functools
import http.server
import threading
from collections import Counter
from pathlib import Path

import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

ROOT = Path(__file__).resolve().parents[2]
QUERY = "HCM"  # a glossary term, also in the chapters' text: matched as a term and as text
FINISHED = "() => /Search finished|did not match/.test(document.querySelector('#search-results')"
FINISHED += "?.innerText || '')"
EXCERPTS = """() => [...document.querySelectorAll('#search-results li')]
  .every(li => li.querySelector('p.context'))"""


@pytest.fixture(scope="module")
def served(built_book):
    """The built book over http on a free local port (``python -m http.server``), its base URL."""
    handler = functools.partial(_QuietHandler, directory=str(built_book))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()
    server.server_close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def do_GET(self):
        if self.path == "/favicon.ico":  # asked by the browser, not by the book: no 404 error
            self.send_response(204)
            self.end_headers()
            return
        super().do_GET()

    def log_message(self, *args):
        pass


def search(browser, url: str) -> tuple[list[dict], list[str]]:
    """Search ``url`` (the search page with ``?q=``): its entries and the problems seen."""
    problems: list[str] = []
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.on("console", lambda m: problems.append(f"console: {m.text}") if m.type == "error" else 0)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
    try:
        page.goto(url, wait_until="load")
        page.wait_for_function(FINISHED, timeout=20000)
        try:  # excerpts load one by one after the titles
            page.wait_for_function(EXCERPTS, timeout=10000)
        except PlaywrightTimeout:
            pass  # check() names the entries without one
        entries = page.evaluate(
            """() => [...document.querySelectorAll('#search-results li')].map(li => ({
                 href: li.querySelector('a').getAttribute('href'),
                 title: li.querySelector('a').innerText,
                 excerpt: (li.querySelector('p.context') || {innerText: ''}).innerText}))"""
        )
    finally:
        page.close()
    return entries, problems


def check(entries: list[dict], problems: list[str]) -> list[str]:
    found = list(problems)
    pages = Counter(entry["href"].split("#")[0] for entry in entries)
    if "book/glossary.html" not in pages:
        found.append(f"the glossary is not among the results of {QUERY!r}: {sorted(pages)}")
    found += [f"{page} listed {n} times" for page, n in pages.items() if n > 1]
    found += [
        f"{entry['href']}: no excerpt holding {QUERY!r}: {entry['excerpt'][:120]!r}"
        for entry in entries
        if QUERY.lower() not in entry["excerpt"].lower()
    ]
    if len(entries) < 3:
        found.append(f"only {len(entries)} results for {QUERY!r}")
    return found


def test_search_from_disk_lists_each_page_once_with_an_excerpt(built_book, browser):
    entries, problems = search(browser, (built_book / "search.html").as_uri() + f"?q={QUERY}")
    found = check(entries, problems)
    assert not found, "search from disk (file://):\n" + "\n".join(found)


def test_search_served_lists_each_page_once_with_an_excerpt(served, browser):
    entries, problems = search(browser, f"{served}search.html?q={QUERY}")
    found = check(entries, problems)
    assert not found, "search served over http:\n" + "\n".join(found)


def test_no_page_names_the_checkout_it_was_built_in(built_book):
    checkout = {str(ROOT).encode(), str(ROOT.resolve()).encode()}
    found = [
        path.relative_to(built_book).as_posix()
        for path in sorted(built_book.rglob("*"))
        if path.is_file() and any(c in path.read_bytes() for c in checkout)
    ]
    assert not found, f"the absolute path {ROOT} of the building machine is in: {found}"
