"""The chapter 5 animation plays in the static book: press play and the frame changes.

The animation is matplotlib's ``to_jshtml`` output, made offline by
:func:`vaultlib.views.animation.animation_html`: its play button calls
``anim<uid>.play_animation()``,
its frame is an ``img`` whose ``src`` is swapped, and its slider an ``input[type=range]``.
"""

import pytest
from playwright.sync_api import TimeoutError as PlaywrightTimeout

PAGE = "notebooks/05_simulation.html"


@pytest.fixture()
def chapter(built_book):
    path = built_book / PAGE
    if not path.exists():
        pytest.skip(f"{PAGE} is not in the built book (is notebooks/05_simulation in _toc.yml?)")
    return path


def test_play_changes_the_frame(chapter, browser):
    problems: list[str] = []
    page = browser.new_page(viewport={"width": 1280, "height": 900})
    page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"request failed: {r.url}"))
    page.goto(chapter.as_uri(), wait_until="load")

    img = page.locator("img[id^='_anim_img']")
    slider = page.locator("input.anim-slider")
    assert img.count() == 1 and slider.count() == 1, "expected one to_jshtml animation"
    assert int(slider.get_attribute("max")) >= 10, "the animation has too few frames"
    play = page.locator("button[title='Play']")
    play.scroll_into_view_if_needed()
    src0, value0 = img.get_attribute("src"), slider.input_value()
    play.click()
    try:  # at 12 frames/s the next frame is due in ~0.1 s; 5 s is fifty frames
        page.wait_for_function(
            "([slider, src]) => document.querySelector('input.anim-slider').value !== slider"
            " && document.querySelector(\"img[id^='_anim_img']\").getAttribute('src') !== src",
            arg=[value0, src0],
            timeout=5000,
        )
    except PlaywrightTimeout:
        pass  # the assertions below say which of the two did not change
    assert slider.input_value() != value0, "the slider did not move after pressing play"
    assert img.get_attribute("src") != src0, "the displayed frame did not change"
    page.locator("button[title='Pause']").click()
    assert not problems, "\n".join(problems)
    page.close()
