"""The phone layout of a figure: its panels restacked to a narrow width, carried in its PNG.

A chapter draws each figure once, at the desktop width. When IPython shows or glues a figure,
:func:`install`'s PNG formatter renders it twice: as drawn, and again restacked to
:data:`NARROW_WIDTH_IN` (the panels of a grid laid out in as many columns as fit, each keeping
its height, every text at its point size). The narrow PNG travels inside the wide one as a
private ancillary chunk (:data:`CHUNK`), which image viewers and browsers ignore; the book's
Sphinx extension (``book/_ext/vaultbook_sphinx.py``) takes it out into a file of its own and
serves it to screens narrower than :data:`PHONE_MAX_PX` with a ``<picture>`` element. So a
phone shows every panel with 9 px text and nothing to scroll, and Jupyter and nbval see one
ordinary PNG per figure.

A figure whose layout cannot be restacked (a diagram of placed boxes, an image) draws its own
narrow version: pass it to :func:`narrow_version` for the figure that :func:`install` uses.
"""

from __future__ import annotations

import io
import math
import pickle
import struct
import warnings
import zlib
from collections.abc import Callable

from vaultlib.views.style import DPI, MIN_TEXT_PX, SMALL_PT

__all__ = [
    "CHUNK",
    "DRAW_WIDTH_IN",
    "NARROW_WIDTH_IN",
    "PHONE_MAX_PX",
    "embed",
    "install",
    "narrow_png",
    "narrow_version",
    "restacked",
    "split",
]

PHONE_MAX_PX = 600  # screens up to this CSS width get the narrow figure
# the width at which a figure's smallest text is MIN_TEXT_PX on a 340 px column (a 390 px
# phone less the page's margins): 340 px * SMALL_PT / MIN_TEXT_PX / 72 px per inch
NARROW_WIDTH_IN = 340.0 * SMALL_PT / MIN_TEXT_PX / 72.0
PAD_IN = 0.1  # matplotlib's savefig.pad_inches: what bbox_inches="tight" adds on each side
DRAW_WIDTH_IN = NARROW_WIDTH_IN - 2 * PAD_IN  # the width a narrow layout is drawn at (in)
CHUNK = b"vbNw"  # PNG chunk type: ancillary, private, safe to copy (PNG spec, 5.4)
_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_BUILDER = "_vaultbook_narrow"  # attribute of a figure naming its own narrow version


def narrow_version(fig, draw: Callable[[], object]) -> None:
    """Give ``fig`` a narrow version drawn by ``draw()`` instead of its restacked panels.

    Parameters
    ----------
    fig : matplotlib Figure
        The desktop figure.
    draw : callable
        Returns the figure to show on a phone (at most :data:`DRAW_WIDTH_IN` wide); called
        when ``fig`` is rendered, and closed after.
    """
    setattr(fig, _BUILDER, draw)


def _png(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI, bbox_inches="tight", pad_inches=PAD_IN)
    return buffer.getvalue()


def _panels(fig):
    """The figure's grid axes and their grid (rows, columns), or None if it has none."""
    grid = [ax for ax in fig.axes if ax.get_subplotspec() is not None]
    specs = {id(ax.get_subplotspec().get_gridspec()) for ax in grid}
    if not grid or len(specs) != 1:
        return None
    gs = grid[0].get_subplotspec().get_gridspec()
    return grid, gs.get_geometry()


def restacked(fig, *, width_in: float = DRAW_WIDTH_IN):
    """Lay ``fig``'s panels out for a narrow screen, in place; return a function undoing it.

    Parameters
    ----------
    fig : matplotlib Figure
        A figure whose panels come from one grid (``plt.subplots``); colour bars follow their
        axes.
    width_in : float, keyword-only
        Width of the narrow figure (in).

    Returns
    -------
    callable
        Restores the figure's size, grid and tick labels.

    Notes
    -----
    A key below the panels (a figure legend) keeps its columns: draw it in at most two (or
    three short ones) so that it fits both widths. The panels keep their order (row by row)
    and their height; they are laid out in as many columns as fit at their desktop width (at
    least one), so a row of four tall panels becomes two by two and a row of two wide panels
    a column.
    """
    from matplotlib.gridspec import GridSpec

    width, height = fig.get_size_inches()
    found = _panels(fig)
    if found is None or width <= width_in:
        fig.set_size_inches(min(width, width_in), height)
        return lambda: fig.set_size_inches(width, height)
    grid, (rows, cols) = found
    panel_w, panel_h = width / cols, height / rows
    per_row = max(1, min(cols, math.floor((width_in + 0.05) / panel_w)))
    n_rows = math.ceil(len(grid) / per_row)
    specs = [ax.get_subplotspec() for ax in grid]
    labels = [
        (ax.xaxis.get_tick_params(), ax.yaxis.get_tick_params(), ax.get_xlabel(), ax.get_ylabel())
        for ax in grid
    ]
    ylabel = next((ax.get_ylabel() for ax in grid if ax.get_ylabel()), "")
    fig.set_size_inches(width_in, panel_h * n_rows)
    new = GridSpec(n_rows, per_row, figure=fig)
    order = sorted(range(len(grid)), key=lambda i: (specs[i].rowspan.start, specs[i].colspan.start))
    for k, i in enumerate(order):
        ax = grid[i]
        ax.set_subplotspec(new[k // per_row, k % per_row])
        # the desktop grid hid the inner tick labels of shared axes: a panel that now starts a
        # row shows its y labels, and every panel its x labels unless one column shares them
        first = k % per_row == 0
        ax.yaxis.set_tick_params(labelleft=first or not _shares(ax, "y"))
        if first and not ax.get_ylabel() and _shares(ax, "y"):
            ax.set_ylabel(ylabel)
        last_row = k // per_row == n_rows - 1 or k + per_row >= len(grid)
        ax.xaxis.set_tick_params(labelbottom=last_row or not _shares(ax, "x") or per_row > 1)
    _close_gaps(fig, grid)

    def undo():
        fig.set_size_inches(width, height)
        for ax, spec, (xt, yt, xl, yl) in zip(grid, specs, labels, strict=True):
            ax.set_subplotspec(spec)
            ax.xaxis.set_tick_params(labelbottom=xt.get("labelbottom", True))
            ax.yaxis.set_tick_params(labelleft=yt.get("labelleft", True))
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)

    return undo


def _close_gaps(fig, panels) -> None:
    """Shorten the figure to the height at which its equal-aspect panels fill their width.

    Constrained layout centres a panel of fixed aspect in its cell, so a cell taller than the
    panel needs stays empty above and below it; the height is found by bisection (the layout
    of titles and labels does not scale with it), to 0.05 in.
    """
    fixed = [ax for ax in panels if ax.get_aspect() != "auto"]
    if not fixed:
        return
    width = fig.get_figwidth()

    def fills(height: float) -> bool:
        fig.set_figheight(height)
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always")
            fig.draw_without_rendering()
        if said:  # constrained layout gave up (the axes collapsed): far too short
            return False
        return all(
            (ax.get_position(original=True).width - ax.get_position().width) * width < 0.02
            for ax in fixed
        )

    top = high = fig.get_figheight()
    if not fills(high):
        return
    low = 0.2 * high
    while high - low > 0.05:
        mid = (low + high) / 2
        if fills(mid):
            high = mid
        else:
            low = mid
    # constrained layout starts from the layout it last found, so a height that filled during
    # the search may not once set: step up until it fills where it stays
    while not fills(high) and high < top:
        high = min(top, high + 0.05)


def _shares(ax, which: str) -> bool:
    group = ax.get_shared_x_axes() if which == "x" else ax.get_shared_y_axes()
    return len(group.get_siblings(ax)) > 1


def narrow_png(fig) -> bytes:
    """The PNG of ``fig``'s narrow layout (its own narrow version, or its panels restacked)."""
    import matplotlib.pyplot as plt

    draw = getattr(fig, _BUILDER, None)
    if draw is not None:
        small = draw()
        try:
            return _png(small)
        finally:
            plt.close(small)
    try:  # restack a copy: the figure itself stays exactly as drawn, whatever matplotlib does
        copy = pickle.loads(pickle.dumps(fig))
    except Exception:  # an artist that cannot be pickled (a lambda formatter): restack in place
        copy = None
    if copy is not None:
        try:
            restacked(copy)
            return _png(copy)
        finally:
            plt.close(copy)
    undo = restacked(fig)
    try:
        return _png(fig)
    finally:
        undo()


def _chunk(kind: bytes, data: bytes) -> bytes:
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))


def embed(wide: bytes, narrow: bytes) -> bytes:
    """``wide`` with ``narrow`` carried in a :data:`CHUNK` chunk just before its ``IEND``."""
    if not wide.startswith(_SIGNATURE) or wide[-12:-8] != b"\x00\x00\x00\x00":
        raise ValueError("not a PNG ending in its IEND chunk")
    return wide[:-12] + _chunk(CHUNK, narrow) + wide[-12:]


def split(png: bytes) -> tuple[bytes, bytes | None]:
    """The PNG without its narrow chunk, and the narrow PNG it carried (None if none).

    Examples
    --------
    >>> wide = _SIGNATURE + _chunk(b"IEND", b"")
    >>> split(embed(wide, b"narrow")) == (wide, b"narrow")
    True
    >>> split(wide) == (wide, None)
    True
    """
    if not png.startswith(_SIGNATURE):
        return png, None
    pos, kept, narrow = len(_SIGNATURE), [png[: len(_SIGNATURE)]], None
    while pos + 12 <= len(png):
        (length,) = struct.unpack(">I", png[pos : pos + 4])
        end = pos + 12 + length
        if png[pos + 4 : pos + 8] == CHUNK:
            narrow = png[pos + 8 : pos + 8 + length]
        else:
            kept.append(png[pos:end])
        pos = end
    return b"".join(kept), narrow


def _format(fig) -> bytes:
    return embed(_png(fig), narrow_png(fig))


def install() -> bool:
    """Make IPython's PNG of every matplotlib figure carry its narrow layout.

    Returns
    -------
    bool
        False outside IPython (nothing to do).
    """
    try:
        from IPython import get_ipython
    except ImportError:  # pragma: no cover - IPython comes with the notebooks' kernel
        return False
    shell = get_ipython()
    if shell is None:
        return False
    import matplotlib
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    # load the backend now: the inline backend registers its own PNG formatter when it loads,
    # which would otherwise replace this one at the chapter's first figure
    plt.switch_backend(matplotlib.get_backend())
    shell.display_formatter.formatters["image/png"].for_type(Figure, _format)
    return True
