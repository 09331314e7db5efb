"""The sidebars as a reader uses them: tapped open on a phone, collapsed on a desktop (#28).

On a 390 px phone both sidebars are drawers behind the article header's buttons (chapter menu
and "on this page"). The theme scripts bound only the first, hidden button of each class, so a
tap showed a tooltip and opened nothing; book/_ext/static/vaultbook_toggles.js passes the
visible button's click on. Checked by what a reader sees: the drawer's links are on screen
after a tap, a link in it navigates, and a tap outside it closes it. At 1280 px the chapter
menu button still collapses and restores the sidebar, and no page error appears.
"""

from __future__ import annotations

import pytest

PAGE = "notebooks/00_body_model.html"  # a chapter with sections: both sidebars have links
PHONE = {"width": 390, "height": 844}
DRAWERS = {"primary": "#pst-primary-sidebar-modal", "secondary": "#pst-secondary-sidebar-modal"}


@pytest.fixture()
def open_chapter(built_book, browser):
    """``open_chapter(viewport)``: (page, problems) of the chapter, in a touch-screen context."""
    contexts = []

    def open_(viewport: dict):
        context = browser.new_context(viewport=viewport, has_touch=True)
        contexts.append(context)
        page = context.new_page()
        problems: list[str] = []
        page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        page.goto((built_book / PAGE).as_uri(), wait_until="load")
        return page, problems

    yield open_
    for context in contexts:
        context.close()


def visible_toggle(page, side: str):
    toggle = page.locator(f".{side}-toggle:visible")
    assert toggle.count() == 1, f"{toggle.count()} visible .{side}-toggle buttons, expected 1"
    return toggle


def on_screen_links(page, drawer: str, width: int) -> list[str]:
    """The hrefs of the drawer's links whose box lies on the screen (not merely in the DOM)."""
    return page.evaluate(
        """([drawer, width]) => [...document.querySelectorAll(drawer + ' a[href]')]
          .filter(a => { const r = a.getBoundingClientRect();
                         return r.width > 0 && r.height > 0 && r.left >= 0 && r.right <= width
                                && r.top >= 0 && r.bottom <= innerHeight; })
          .map(a => a.getAttribute('href'))""",
        [drawer, width],
    )


@pytest.mark.parametrize("side", ["primary", "secondary"])
def test_a_tap_opens_the_drawer_and_a_tap_outside_closes_it(open_chapter, side):
    page, problems = open_chapter(PHONE)
    drawer = DRAWERS[side]
    assert not on_screen_links(page, drawer, PHONE["width"]), "the drawer is open before a tap"
    visible_toggle(page, side).tap()
    page.wait_for_function(f"document.querySelector('{drawer}').open", timeout=3000)
    links = on_screen_links(page, drawer, PHONE["width"])
    assert len(links) >= 3, f"the {side} drawer shows {len(links)} links on screen: {links}"
    box = page.locator(drawer).bounding_box()
    assert box and box["width"] < PHONE["width"], f"the drawer leaves no room to tap out: {box}"
    outside = 5 if box["x"] > 10 else PHONE["width"] - 5  # primary on the left, secondary right
    page.mouse.click(outside, PHONE["height"] // 2)
    page.wait_for_function(f"!document.querySelector('{drawer}').open", timeout=3000)
    assert not on_screen_links(page, drawer, PHONE["width"]), "links left on screen once closed"
    visible_toggle(page, side).tap()  # and it opens again
    page.wait_for_function(f"document.querySelector('{drawer}').open", timeout=3000)
    assert not problems, "\n".join(problems)


def test_a_chapter_link_in_the_phone_menu_navigates(open_chapter):
    page, problems = open_chapter(PHONE)
    visible_toggle(page, "primary").tap()
    drawer = DRAWERS["primary"]
    page.wait_for_function(f"document.querySelector('{drawer}').open", timeout=3000)
    link = page.locator(f"{drawer} a[href$='execution.html']")
    with page.expect_navigation():
        link.tap()
    assert page.url.endswith("/book/execution.html"), page.url
    assert page.title().startswith("How this book was executed"), page.title()
    assert not problems, "\n".join(problems)


def test_an_on_this_page_link_in_the_phone_drawer_scrolls_there(open_chapter):
    page, problems = open_chapter(PHONE)
    visible_toggle(page, "secondary").tap()
    drawer = DRAWERS["secondary"]
    page.wait_for_function(f"document.querySelector('{drawer}').open", timeout=3000)
    link = page.locator(f"{drawer} a[href^='#']").last
    target = link.get_attribute("href")
    link.tap()
    page.wait_for_function(f"location.hash === {target!r}", timeout=3000)
    page.wait_for_function(f"!document.querySelector('{drawer}').open", timeout=3000)
    heading = page.locator(f"[id='{target[1:]}']").bounding_box()
    assert heading and 0 <= heading["y"] < PHONE["height"], f"{target} is not on screen"
    assert not problems, "\n".join(problems)


def test_the_desktop_menu_button_collapses_and_restores_the_sidebar(open_chapter):
    page, problems = open_chapter({"width": 1280, "height": 900})
    shown = "(r => r.right > 150 && r.left >= 0)(document.querySelector('#pst-primary-sidebar')"
    shown += ".getBoundingClientRect())"
    assert page.evaluate(shown), "no chapter sidebar on screen at 1280 px"
    toggle = visible_toggle(page, "primary")
    toggle.click()
    page.wait_for_function(f"!{shown}", timeout=3000)  # slid off the screen
    assert not page.evaluate(f"document.querySelector('{DRAWERS['primary']}').open")
    toggle.click()
    page.wait_for_function(shown, timeout=3000)
    assert not problems, "\n".join(problems)
