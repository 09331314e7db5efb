"""Every page as its readers see it, at a desktop (1280 px) and a phone (390 px) width.

Fails on what makes a page hard to read rather than broken (issue #14):

* page-level horizontal overflow at either width (wide tables and outputs must scroll in
  their own box);
* an image whose smallest text would be displayed under ``MIN_TEXT_PX`` (9) CSS px at either
  width: the plotting style (:mod:`vaultlib.views.style`) draws no text under ``SMALL_PT``
  points at ``DPI`` (or at an image's own ``data-dpi``), so the displayed/natural width ratio
  says how large that text is on the page. On a phone the theme would shrink a figure to the
  column; book/_css/vaultbook.js keeps it wide enough and its box scrolls sideways instead;
* an output image without alt text, or a chapter figure without a numbered caption;
* pandas truncation (``…`` in a table, ``rows ×``), dtype footers (``dtype:``) or dict reprs
  (``{'``) in outputs, and ``NBVAL`` in the rendered code.

The page is loaded once for this file and test_book.py, at 1280 px then resized to 390 px
(browser/visit.py, the ``page_visit`` fixture).
"""

from __future__ import annotations

import pytest
from browser.pages import toc_pages
from browser.visit import WIDTHS, group

from vaultlib.views.style import DPI, MIN_TEXT_PX, SMALL_PT


def name_of(img: dict) -> str:
    return img["src"] if not img["src"].startswith("data:") else "an embedded image"


@pytest.mark.parametrize("doc", group(toc_pages()))
def test_page_is_readable_on_desktop_and_phone(built_book, page_visit, doc):
    path = built_book / f"{doc}.html"
    assert path.exists(), f"{doc} is in _toc.yml but {path} was not built"
    seen = page_visit(path, doc)
    problems: list[str] = []
    for width in WIDTHS:  # 390 last: the JS must relayout on resize, not only on load
        extra = seen["overflow"][width]
        if extra > 1:
            problems.append(f"{width} px: the page scrolls sideways by {extra} px")
        for img in seen["images"][width]:
            if width == WIDTHS[0] and img["widened"]:  # the desktop page stays as it was
                problems.append(f"{name_of(img)}: widened to {img['widened']} at {width} px")
            if img["natural"] > 0:
                dpi = img["dpi"] or DPI
                text_px = SMALL_PT * dpi / 72 * img["shown"] / img["natural"]
                if text_px < MIN_TEXT_PX - 0.01:
                    problems.append(
                        f"{name_of(img)}: its {SMALL_PT:g} pt text is {text_px:.1f} px at "
                        f"{width} px ({img['natural']} px wide shown at {img['shown']:.0f} px, "
                        f"{dpi:g} dpi)"
                    )

    for img in seen["final_images"]:
        name = name_of(img)
        if img["output"] and not img["alt"]:
            problems.append(f"{name}: an output image without alt text")
        if img["output"] and not img["interactive"] and not img["caption"]:
            problems.append(f"{name}: a figure without a caption (mystnb: figure: caption)")

    if "…" in seen["tables"]:
        problems.append("a table is truncated (… in a table)")
    outputs = seen["output_text"]
    for marker, what in (("rows ×", "a truncated DataFrame"), ("dtype:", "a Series footer"),
                         ("{'", "a dict repr")):  # fmt: skip
        if marker in outputs:
            at = outputs.index(marker)
            problems.append(f"{what} in an output: …{outputs[max(0, at - 60) : at + 40]}…")
    if "NBVAL" in seen["inputs"]:
        problems.append("NBVAL in rendered code: use the nbval-ignore-output cell tag")
    assert not problems, f"{doc}:\n" + "\n".join(problems)
