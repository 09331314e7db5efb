"""Open every page of the built book in chromium, as a reader would, offline.

Fails on a JavaScript console error, an uncaught page error, a failed or non-local request, an
image that does not load, or error/traceback/stderr output in a page. Saves a screenshot of
each page under _build/screenshots/ for a person to look at. The page is loaded once for this
file and test_readers.py (browser/visit.py, the ``page_visit`` fixture).
"""

import pytest
from browser.pages import toc_pages
from browser.visit import group


@pytest.mark.parametrize("doc", group(toc_pages()))
def test_page_renders_cleanly(built_book, page_visit, doc):
    path = built_book / f"{doc}.html"
    assert path.exists(), f"{doc} is in _toc.yml but {path} was not built"
    seen = page_visit(path, doc)
    problems = list(seen["problems"])
    problems += [f"image did not load: {src}" for src in seen["broken"]]
    if seen["bad_output"] is not None:
        problems.append(f"error output in page: {seen['bad_output']}")
    if seen["traceback"]:
        problems.append("page text contains a Python traceback")
    # Error messages printed by executed code (code sources may mention exceptions).
    problems += [f"error message in an output: {t[:200]}" for t in seen["outputs"] if "Error:" in t]
    assert not problems, f"{doc}:\n" + "\n".join(problems)
