"""The phone layout of the book's figures (vaultlib.views.narrow, book/_ext/vaultbook_narrow)."""

from __future__ import annotations

import io
import sys
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from PIL import Image

matplotlib.use("agg")
import matplotlib.pyplot as plt  # noqa: E402

from vaultlib.views import narrow, plotting  # noqa: E402
from vaultlib.views.style import DPI  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "book" / "_ext"))
import vaultbook_narrow  # noqa: E402

NARROW_PX = narrow.NARROW_WIDTH_IN * DPI


def size(png: bytes) -> tuple[int, int]:
    return Image.open(io.BytesIO(png)).size


def grid(rows, cols, figsize, **kw):
    fig, axes = plt.subplots(rows, cols, figsize=figsize, layout="constrained", **kw)
    for k, ax in enumerate(np.ravel(axes)):
        ax.plot([0, 1], [k, k + 1])
        ax.set_title(f"panel {k}")
    return fig, np.ravel(axes)


@pytest.fixture(autouse=True)
def close():
    yield
    plt.close("all")


def cells(axes):
    """Each axes' (row, column) in its grid."""
    return [(ax.get_subplotspec().rowspan.start, ax.get_subplotspec().colspan.start) for ax in axes]


def test_a_row_of_two_wide_panels_becomes_a_column_and_is_restored():
    fig, axes = grid(1, 2, (9, 3.4))
    undo = narrow.restacked(fig)
    assert cells(axes) == [(0, 0), (1, 0)]
    assert fig.get_figwidth() == pytest.approx(narrow.DRAW_WIDTH_IN)
    assert fig.get_figheight() == pytest.approx(2 * 3.4)  # each panel keeps its height
    undo()
    assert cells(axes) == [(0, 0), (0, 1)]
    assert tuple(fig.get_size_inches()) == pytest.approx((9, 3.4))


def test_a_row_of_four_tall_panels_becomes_two_by_two_in_reading_order():
    fig, axes = grid(1, 4, (9, 3.1), sharey=True)
    narrow.restacked(fig)
    assert cells(axes) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    # the desktop grid hid the shared y labels of panels 2-4: a panel starting a row shows them
    shows = [ax.yaxis.get_tick_params()["labelleft"] for ax in axes]
    assert shows == [True, False, True, False]


def test_equal_aspect_panels_leave_no_empty_band_between_rows():
    fig, axes = grid(1, 4, (9, 3.1), sharey=True)
    for ax in axes:
        ax.set(xlim=(0, 2), ylim=(0, 1), aspect="equal")
    narrow.restacked(fig)
    fig.draw_without_rendering()
    for ax in axes:  # the panel fills its cell's width, and its cell is no taller than needed
        full, shown = ax.get_position(original=True), ax.get_position()
        assert shown.width == pytest.approx(full.width, abs=0.02)
        assert (full.height - shown.height) * fig.get_figheight() < 0.1


def test_the_narrow_png_is_a_phone_width_and_the_wide_one_is_unchanged():
    fig, _ = grid(2, 2, (9, 5.5), sharex=True)
    wide = narrow._png(fig)
    carried = narrow._format(fig)
    again, small = narrow.split(carried)
    assert again == wide  # what Jupyter, nbval and a desktop reader get is the figure as drawn
    w, h = size(small)
    assert w <= NARROW_PX + 2 and h > size(wide)[1]
    assert narrow._png(fig) == wide  # rendering the narrow layout left the figure as it was


def test_a_figure_already_narrow_keeps_its_layout():
    fig, axes = grid(2, 1, (4.0, 5.0))
    narrow.restacked(fig)
    assert cells(axes) == [(0, 0), (1, 0)] and fig.get_figwidth() == 4.0


def test_the_deterministic_diagram_narrows_to_its_outline():
    fig = plotting.deterministic_diagram({"HCM": "trial1: 2.75\ntrial2: 2.70"})
    w, h = size(narrow.narrow_png(fig))
    assert w <= NARROW_PX + 2 and h > w  # one line per box, not the diagram squeezed
    outline = plotting.deterministic_outline({"HCM": "trial1: 2.75\ntrial2: 2.70"})
    texts = [t.get_text() for t in outline.axes[0].texts]
    assert "peak CM height [HCM]" in texts and "trial1: 2.75   trial2: 2.70" in texts
    assert "contact time [THC] (above)" in texts  # a factor of two boxes is written out once
    assert sum(t.startswith("contact time [THC]") for t in texts) == 2
    assert "horizontal impulse / M [ΔHVH]" in texts  # the thesis's name, not DELTA_HVH


def test_ipython_shows_every_figure_with_its_narrow_layout():
    from IPython.core.interactiveshell import InteractiveShell

    shell = InteractiveShell.instance()
    assert narrow.install()
    fig, _ = grid(1, 2, (9, 3.4))
    data, _ = shell.display_formatter.format(fig)
    png = data["image/png"]
    png = png if isinstance(png, bytes) else __import__("base64").b64decode(png)
    wide, small = narrow.split(png)
    assert small is not None and size(small)[0] <= NARROW_PX + 2
    assert size(wide)[0] > size(small)[0]


def test_split_leaves_other_pngs_and_other_files_alone():
    fig, _ = grid(1, 1, (4, 3))
    plain = narrow._png(fig)
    assert narrow.split(plain) == (plain, None)
    assert narrow.split(b"GIF89a") == (b"GIF89a", None)
    with pytest.raises(ValueError, match="PNG"):
        narrow.embed(b"not a png", plain)


def test_the_book_serves_the_narrow_file_to_a_phone(tmp_path):
    fig, _ = grid(1, 2, (9, 3.4))
    images = tmp_path / "_images"
    images.mkdir()
    (images / "abc.png").write_bytes(narrow._format(fig))
    (images / "plain.png").write_bytes(narrow._png(fig))
    assert vaultbook_narrow.split_images(images) == {"abc"}
    assert narrow.split((images / "abc.png").read_bytes())[1] is None  # the chunk is taken out
    assert size((images / "abc.narrow.png").read_bytes())[0] <= NARROW_PX + 2
    page = (
        '<figure><img alt="two panels" class="x" src="../_images/abc.png" /></figure>'
        '<img src="../_images/plain.png">'
    )
    out = vaultbook_narrow.wrap(page, {"abc"})
    assert out == (
        '<figure><picture><source media="(max-width: 600px)" srcset="../_images/abc.narrow.png">'
        '<img alt="two panels" class="x" src="../_images/abc.png" /></picture></figure>'
        '<img src="../_images/plain.png">'
    )
