"""Browser fixtures: the built book and Debian's chromium driven by playwright.

Playwright (pinned exactly in pyproject.toml) is built and tested with one chromium of its own,
never installed here: the tests drive Debian's. The run ends with a line naming both versions,
so a failure after an upgrade of either can be traced to the pair that ran.
"""

import json
import subprocess
from importlib.metadata import version
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HTML = ROOT / "_build" / "html"
CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]


@pytest.fixture(scope="session")
def built_book() -> Path:
    """The built book's html directory; builds it with `make book` when it is missing."""
    if not (HTML / "index.html").exists():
        subprocess.run(["make", "book"], cwd=ROOT, check=True)
    return HTML


def pytest_configure(config):
    """Under pytest-xdist, the tests of one page share a worker (``--dist loadgroup``).

    test_book.py and test_readers.py take their measurements from one visit per page
    (visit.py), kept per worker; the default ``load`` distribution would spread a page's tests
    over both workers and load it twice.
    """
    if getattr(config.option, "numprocesses", None) and config.option.dist in ("no", "load"):
        config.option.dist = "loadgroup"


@pytest.fixture(scope="session")
def page_visit(browser):
    """``page_visit(path, doc)``: :func:`visit.visit`'s measurements, one visit per page."""
    from browser.visit import visit

    seen: dict = {}

    def get(path: Path, doc: str) -> dict:
        if doc not in seen:
            seen[doc] = visit(browser, path, doc)
        return seen[doc]

    return get


@pytest.fixture(scope="session")
def browser(request):
    if not Path(CHROMIUM).exists():
        pytest.fail(f"{CHROMIUM} is missing: install Debian's chromium (apt-get install chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        _record_versions(request.config, b.version)
        yield b
        b.close()


VERSIONS = pytest.StashKey[str]()


def _playwright_chromium() -> str:
    """The chromium version the installed playwright is built for (its browsers.json)."""
    import playwright

    browsers = Path(playwright.__file__).parent / "driver" / "package" / "browsers.json"
    for entry in json.loads(browsers.read_text())["browsers"]:
        if entry["name"] == "chromium":
            return entry["browserVersion"]
    return "unknown"


def _record_versions(config, chromium_version: str) -> None:
    line = (
        f"browser test: {CHROMIUM} is chromium {chromium_version}, driven by playwright "
        f"{version('playwright')} (built for chromium {_playwright_chromium()})"
    )
    config.stash[VERSIONS] = line
    if hasattr(config, "workeroutput"):  # a pytest-xdist worker: hand it to the controller
        config.workeroutput["browser_versions"] = line


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    line = getattr(node, "workeroutput", {}).get("browser_versions")
    if line:
        node.config.stash[VERSIONS] = line


def pytest_terminal_summary(terminalreporter, config):
    line = config.stash.get(VERSIONS, None)
    if line:
        terminalreporter.write_line(line)
