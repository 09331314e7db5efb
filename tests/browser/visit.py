"""One visit per page of the built book: everything test_book.py and test_readers.py check.

Both files check every page of the book, at 1280 px and at 390 px; a page is 4-5 MB with its
images, and loading it is most of the browser suite's time. :func:`visit` loads a page once,
at 1280 px, takes every measurement the two files need (then at 390 px, to which the page is
resized: book/_css/vaultbook.js must relayout on resize, not only on load) and returns them;
the ``page_visit`` fixture of conftest.py keeps them per page for the session, and the tests,
each with its own id and failure messages, assert on them. The tests of a page are grouped
(``xdist_group``) so that pytest-xdist runs them on one worker, with one visit.

Instead of fixed sleeps the visit waits for what the checks depend on: the ``load`` event
(every image and script), MathJax's first typesetting (``MathJax.startup.promise``) and two
animation frames after each viewport change (vaultbook.js lays out on the next frame).
"""

from __future__ import annotations

from pathlib import Path

import pytest

SHOTS = Path(__file__).resolve().parents[2] / "_build" / "screenshots"
WIDTHS = (1280, 390)  # desktop, phone; 390 last (the relayout on resize)

# Per image in the page's main content: natural and displayed width, the file shown (a
# <picture> gives a phone its narrow layout), its dpi, the min-width book/_css/vaultbook.js
# gave it, alt text, and whether it is a cell output inside a <figure> with a non-empty caption.
IMAGES = """() => [...document.querySelectorAll('main img')].map(i => ({
  src: (i.getAttribute('src') || '').slice(0, 80),
  current: (i.currentSrc || '').split('/').pop().slice(0, 80),
  phone_source: !!(i.parentElement && i.parentElement.tagName === 'PICTURE'),
  natural: i.naturalWidth,
  shown: i.getBoundingClientRect().width,
  dpi: Number(i.dataset.dpi || 0),
  widened: i.style.minWidth,
  alt: (i.getAttribute('alt') || '').trim(),
  output: !!i.closest('div.cell_output, figure'),
  interactive: !!i.closest('.vaultbook-explorer') || i.id.startsWith('_anim_img'),
  caption: ((i.closest('figure') || {querySelector: () => null})
            .querySelector('figcaption') || {innerText: ''}).innerText.trim(),
}))"""
BROKEN_IMAGES = (
    "Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src)"
)
OVERFLOW = "document.documentElement.scrollWidth - document.documentElement.clientWidth"
MATHJAX = """() => (window.MathJax && MathJax.startup && MathJax.startup.promise)
  ? MathJax.startup.promise.then(() => true) : true"""
# displayed equations wider than their box that vaultbook.js did not mark with its scroll hint
UNHINTED_EQUATIONS = """() => [...document.querySelectorAll('mjx-container[display="true"]')]
  .filter(e => e.scrollWidth > e.clientWidth + 1 && !e.classList.contains('vaultbook-wide-eq'))
  .length"""
# output tables wider than the text column, unless report.table marked them wide on purpose
# (class vaultbook-wide): the first header cells of each, to name it
WIDE_TABLES = """() => [...document.querySelectorAll('main div.cell_output table')]
  .filter(t => !t.classList.contains('vaultbook-wide')
    && t.scrollWidth > (document.querySelector('article.bd-article')
                        || document.querySelector('main')).clientWidth + 1)
  .map(t => [...t.querySelectorAll('th')].slice(0, 3).map(h => h.innerText.trim()).join(' | '))"""
TWO_FRAMES = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"


def group(docs) -> list:
    """``docs`` as pytest params, each in the xdist group of its page (one visit per page)."""
    return [pytest.param(doc, marks=pytest.mark.xdist_group(f"page:{doc}")) for doc in docs]


def settle(page, width: int | None = None) -> None:
    """Wait for the viewport to be ``width`` px wide, MathJax's typesetting, two frames."""
    if width is not None:
        page.wait_for_function(f"window.innerWidth === {width}")
    page.evaluate(MATHJAX)
    page.evaluate(TWO_FRAMES)


def visit(browser, path: Path, doc: str) -> dict:
    """Load ``path`` once and measure it for test_book.py and test_readers.py.

    Returns
    -------
    dict
        ``problems`` (console errors, page errors, failed or non-local requests, over the whole
        visit), ``broken`` (srcs of images that did not load), ``bad_output`` (the first
        error/traceback/stderr output's text, or None), ``traceback`` (the main text holds a
        Python traceback), ``outputs`` (each cell output's text), then per width in
        ``WIDTHS``: ``overflow`` {width: px}, ``images`` {width: IMAGES}, and, after the 390
        px layout, ``final_images``, ``tables`` (the output tables' text), ``output_text``
        and ``inputs`` (the rendered code's text). A full-page screenshot at 1280 px is saved
        under _build/screenshots/.
    """
    problems: list[str] = []
    page = browser.new_page(viewport={"width": WIDTHS[0], "height": 900})
    page.on(
        "console",
        lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None,
    )
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))

    def on_request(request):
        if not request.url.startswith(("file://", "data:", "blob:", "about:")):
            problems.append(f"non-local request (the book must work offline): {request.url}")

    page.on("request", on_request)
    try:
        page.goto(path.as_uri(), wait_until="load")
        settle(page)
        seen: dict = {"problems": problems, "overflow": {}, "images": {}}
        seen["broken"] = page.evaluate(BROKEN_IMAGES)
        bad = page.locator("div.output.traceback, div.output.stderr, div.output.error")
        seen["bad_output"] = bad.first.inner_text()[:300] if bad.count() else None
        seen["traceback"] = "Traceback (most recent call last)" in page.locator("main").inner_text()
        seen["outputs"] = page.locator("div.cell_output").all_inner_texts()
        for width in WIDTHS:
            if width != WIDTHS[0]:
                page.set_viewport_size({"width": width, "height": 900})
                settle(page, width)
            seen["overflow"][width] = page.evaluate(OVERFLOW)
            seen.setdefault("unhinted_equations", {})[width] = page.evaluate(UNHINTED_EQUATIONS)
            seen.setdefault("wide_tables", {})[width] = page.evaluate(WIDE_TABLES)
            seen["images"][width] = page.evaluate(IMAGES)
            if width == WIDTHS[0]:  # the reader's screenshot, of the desktop page
                SHOTS.mkdir(parents=True, exist_ok=True)
                page.screenshot(path=str(SHOTS / f"{doc.replace('/', '__')}.png"), full_page=True)
        seen["final_images"] = page.evaluate(IMAGES)
        seen["tables"] = " ".join(page.locator("div.cell_output table").all_inner_texts())
        seen["output_text"] = " ".join(page.locator("div.cell_output").all_inner_texts())
        seen["inputs"] = " ".join(page.locator("div.cell_input").all_inner_texts())
    finally:
        page.close()
    return seen
