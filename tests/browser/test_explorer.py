"""The static cut-off explorer in chromium: moving the slider changes the plot, offline.

Two layers: a page written here from ``static_explorer`` (always run: it tests the inline
script itself), and every explorer found in the built book (skipped when no page holds one,
found by the root id prefix ``vaultbook-explorer-``).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from browser.visit import settle

from vaultlib import film
from vaultlib.kinematics import q_to_joints
from vaultlib.segments import THESIS_LENGTHS, thesis_body
from vaultlib.views import explore

ROOT_ID = re.compile(r'id="(vaultbook-explorer-[A-Za-z0-9_-]+?)"[^>]*class="vaultbook-explorer"')


def make_pair(n: int = 124, fs: float = 100.0, seed: int = 0):
    """(raw, truth) trials of a smooth motion; the raw joints carry 5 mm of seeded noise."""
    t = np.arange(n) / fs
    q = np.column_stack(
        [1 + 4 * t, 1.4 + 0.8 * t - 4.9 * t**2, 1.8 - 6 * t, 0.2 + 0.1 * np.sin(5 * t),
         0.3 + 0.2 * t, 0.4 + 0.5 * np.sin(3 * t), -0.5 + 0.3 * t]
    )  # fmt: skip
    truth = q_to_joints(q, thesis_body())
    raw = truth + np.random.default_rng(seed).normal(0.0, 0.005, truth.shape)
    events = {"hand_contact": 30, "takeoff": 50, "landing": n - 4}
    meta = {"subject_mass_kg": 68.92, "segment_lengths_m": THESIS_LENGTHS.tolist(),
            "horse": {"height_m": 1.35, "end_x_m": 3.1}, "synthetic": True}  # fmt: skip
    return tuple(film.Trial("synth", t, j, np.arange(n), events, fs, meta) for j in (raw, truth))


def open_page(browser, path: Path):
    """Load a page; return (page, list of problems: console errors, page errors, requests)."""
    problems: list[str] = []
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.on("console", lambda m: problems.append(f"console: {m.text}") if m.type == "error" else 0)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
    page.on(
        "request",
        lambda r: (
            None
            if r.url.startswith(("file://", "data:", "blob:", "about:"))
            else problems.append(f"non-local request: {r.url}")
        ),
    )
    page.goto(path.as_uri(), wait_until="load")
    return page, problems


def shown(page, root: str) -> tuple[str, str, str]:
    """(image src, cut-off text, sign-change text) of the explorer ``root``."""
    return (
        page.locator(f"#{root}-img").get_attribute("src"),
        page.locator(f"#{root}-cutoff").inner_text(),
        page.locator(f"#{root}-count").inner_text(),
    )


def exercise(page, root: str) -> None:
    """Move the range input by key and by value; assert the picture and the texts follow."""
    slider = page.locator(f"#{root}-slider")
    slider.scroll_into_view_if_needed()
    last = int(slider.get_attribute("max"))
    start = shown(page, root)
    assert start[0].startswith("data:image/png;base64,")
    slider.focus()
    page.keyboard.press("ArrowRight" if int(slider.input_value()) < last else "ArrowLeft")
    moved = shown(page, root)
    assert moved[0] != start[0] and moved[1] != start[1], "the slider did not change the frame"
    slider.fill("0")
    low = shown(page, root)
    slider.fill(str(last))
    high = shown(page, root)
    assert low[0] != high[0] and low[1] != high[1]
    # lowest against highest cut-off: the residual's sign-change count differs
    assert low[2] != high[2], f"sign-change text did not change: {low[2]!r}"
    assert page.evaluate(f"document.getElementById('{root}-img').naturalWidth") > 0


def test_standalone_explorer_slider_and_menus(browser, tmp_path):
    raw, truth = make_pair()
    body = explore.static_explorer(
        [raw], [truth], coordinate=("x2", "x6"), derivative=("position", "velocity"), key="t"
    )
    path = tmp_path / "explorer.html"
    path.write_text(f"<!DOCTYPE html><html><head><meta charset='utf-8'></head><body>{body}")
    page, problems = open_page(browser, path)
    root = explore.ID_PREFIX + "t"
    exercise(page, root)
    before = shown(page, root)
    page.select_option(f"#{root}-coordinate", "1")  # x6
    after = shown(page, root)
    assert after[0] != before[0] and after[1] == before[1]  # same cut-off, another curve
    page.select_option(f"#{root}-derivative", "1")  # velocity (the first view is position)
    assert shown(page, root)[0] != after[0]
    page.close()
    assert not problems, "\n".join(problems)


def book_explorers(html: Path) -> list[tuple[Path, str]]:
    found = []
    for path in sorted(html.rglob("*.html")):
        if "_static" in path.parts or "_sources" in path.parts:
            continue
        text = path.read_text(encoding="utf-8", errors="replace")
        found += [(path, root) for root in dict.fromkeys(ROOT_ID.findall(text))]
    return found


def test_book_explorers_work_offline(built_book, browser):
    found = book_explorers(built_book)
    if not found:
        pytest.skip("no page of the built book holds a cut-off explorer (vaultbook-explorer-*)")
    for path, root in found:
        page, problems = open_page(browser, path)
        settle(page)  # MathJax's typesetting and book/_css/vaultbook.js's layout
        exercise(page, root)
        page.close()
        assert not problems, f"{path.name} ({root}):\n" + "\n".join(problems)
