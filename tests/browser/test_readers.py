"""Every page as its readers see it, at a desktop (1280 px) and a phone (390 px) width.

Fails on what makes a page hard to read rather than broken (issue #14):

* page-level horizontal overflow at either width (wide tables and outputs must scroll in
  their own box);
* an image whose smallest text would be displayed under ``MIN_TEXT_PX`` (9) CSS px at either
  width: the plotting style (:mod:`vaultlib.views.style`) draws no text under ``SMALL_PT``
  points at ``DPI`` (or at an image's own ``data-dpi``), so the displayed/natural width ratio
  says how large that text is on the page. On a phone the theme would shrink a figure to the
  column; book/_css/vaultbook.js keeps it wide enough, and a figure drawn for the desktop
  has a narrow layout (vaultlib.views.narrow) that a phone is shown instead, so that at
  390 px no figure scrolls sideways (issue #28);
* an output image without alt text, or a chapter figure without a numbered caption;
* pandas truncation (``…`` in a table, ``rows ×``), dtype footers (``dtype:``) or dict reprs
  (``{'``) in outputs, and ``NBVAL`` in the rendered code.

The page is loaded once for this file and test_book.py, at 1280 px then resized to 390 px
(browser/visit.py, the ``page_visit`` fixture).
"""

from __future__ import annotations

import re

import pytest
from browser.pages import toc_pages
from browser.visit import WIDTHS, group

from vaultlib.views.style import DPI, MIN_TEXT_PX, SMALL_PT

PHONE = 390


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
        if width == WIDTHS[0]:  # on a phone a long table scrolls in its box, on purpose
            problems += [f"{width} px: a table wider than the text column ({heads}): split, "
                         "transpose or mark it wide (report.table(wide=True))"
                         for heads in seen["wide_tables"][width]]  # fmt: skip
        if seen["unhinted_equations"][width]:
            problems.append(f"{width} px: {seen['unhinted_equations'][width]} equation(s) wider "
                            "than the column with no scroll hint")  # fmt: skip
        for img in seen["images"][width]:
            if width == WIDTHS[0] and img["widened"]:  # the desktop page stays as it was
                problems.append(f"{name_of(img)}: widened to {img['widened']} at {width} px")
            if width == PHONE and img["widened"]:  # issue #28: no figure scrolls on a phone
                problems.append(
                    f"{name_of(img)}: scrolls sideways at {width} px (widened to "
                    f"{img['widened']}): give it a narrow layout (vaultlib.views.narrow)"
                )
            if (
                width == PHONE
                and img["phone_source"]
                and not img["current"].endswith(".narrow.png")
            ):
                problems.append(f"{name_of(img)}: a phone is shown {img['current']}, not its "
                                "narrow layout")  # fmt: skip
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
        if img["output"] and not img["caption"]:  # the explorer and the animation too
            problems.append(f"{name}: a figure without a caption (mystnb: figure: caption)")
        elif img["output"] and not re.search(r"\bthesis|\bNew\b", img["caption"]):
            problems.append(f"{name}: its caption does not say whether it is a thesis figure "
                            f"or new: {img['caption'][:80]}")  # fmt: skip
        elif img["output"] and not re.match(r"(Fig\.|Figure) \d+(\.\d+)?", img["caption"]):
            problems.append(f"{name}: a figure without a number: {img['caption'][:60]}")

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
