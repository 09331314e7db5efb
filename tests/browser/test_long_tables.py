"""A long table on a phone keeps its header and row labels in view while it scrolls (#28).

report.table marks a table of more than 15 rows ``vaultbook-long``; below 600 px
book/_css/vaultbook.css bounds the height of the box it scrolls in and makes its header row and
first column sticky. Checked as a reader scrolls: after the box is scrolled down and right, the
header cell is still at the box's top and the first row label still at its left.
"""

from __future__ import annotations

PAGE = "notebooks/01_assessment.html"  # Table IV.1: 18 rows, wider than a phone
PHONE = {"width": 390, "height": 844}

STATE = """box => {
  const top = box.getBoundingClientRect();
  const head = box.querySelector('thead th:first-child').getBoundingClientRect();
  const label = [...box.querySelectorAll('tbody th.row_heading')].find(th => {
    const r = th.getBoundingClientRect(); return r.bottom > top.top + 40 && r.top < top.bottom;
  });
  return {scrolled: [box.scrollTop, box.scrollLeft],
          can: [box.scrollHeight > box.clientHeight, box.scrollWidth > box.clientWidth],
          head: [head.top - top.top, head.left - top.left],
          label: label ? label.getBoundingClientRect().left - top.left : null};
}"""


def test_a_long_tables_header_and_labels_stay_in_view_while_it_scrolls(built_book, browser):
    context = browser.new_context(viewport=PHONE, has_touch=True)
    try:
        page = context.new_page()
        page.goto((built_book / PAGE).as_uri(), wait_until="load")
        boxes = page.locator("div.cell_output div.output.text_html:has(> table.vaultbook-long)")
        assert boxes.count() >= 1, f"{PAGE} has no long table (report.table's vaultbook-long)"
        box = boxes.first
        box.scroll_into_view_if_needed()
        before = box.evaluate(STATE)
        assert before["can"][0], "the long table's box does not bound its height on a phone"
        box.evaluate("b => { b.scrollTop = 300; b.scrollLeft = 200; }")
        after = box.evaluate(STATE)
        assert after["scrolled"][0] > 0, f"the box did not scroll down: {after}"
        assert abs(after["head"][0]) <= 2, f"the header row left the box's top: {after}"
        if after["can"][1]:  # wider than the phone: scrolled right, the labels stay at the left
            assert after["scrolled"][1] > 0 and after["label"] is not None
            assert abs(after["label"]) <= 2, f"the row labels left the box's left: {after}"
    finally:
        context.close()
