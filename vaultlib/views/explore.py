"""The cut-off explorer: raw, smoothed and true generalized coordinates as the cut-off moves.

:class:`ExplorerData` is the pure-numpy core, in :mod:`vaultlib.smoothing.explorer_data`
(re-exported here with its constants and :func:`axis_label`): built once from a list of trials (and
optionally their noise-free truth), it returns for any trial, coordinate x1..x7, derivative and
cut-off the curves of the thesis's Figs IV.1-IV.2 and the residual sign-change count. Two views sit
on it, both drawing with the same blitted Agg figure:

* :func:`explorer` - an ipywidgets box for a live kernel (dropdowns, a cut-off slider, the
  figure as a PNG in an ``ipywidgets.Image``, a label with the sign-change count);
* :func:`static_explorer` - an HTML string that works with no kernel and no network:
  precomputed PNG frames swapped by an ``<input type=range>`` and a few lines of JavaScript.

matplotlib and ipywidgets are imported inside the functions that draw, never at import time.
"""

from __future__ import annotations

import base64
import html
import io
import itertools
import json
import re

import numpy as np

from vaultlib.smoothing.explorer_data import (
    COORDINATES,
    DERIVATIVES,
    NAMES,
    UNITS,
    Curves,
    ExplorerData,
    axis_label,
    check_choice,
)
from vaultlib.views.style import DPI, SMALL_PT

__all__ = [
    "COORDINATES", "DERIVATIVES", "NAMES", "UNITS", "DEFAULT_CUTOFFS", "SLIDER", "ID_PREFIX",
    "Curves", "ExplorerData", "axis_label", "explorer", "static_explorer",
]  # fmt: skip

DEFAULT_CUTOFFS = np.arange(2.0, 15.5, 0.5)  # Hz, the explorer's range (the thesis tried 4-9)
SLIDER = (2.0, 15.0, 0.5)  # Hz: min, max, step of the live slider
ID_PREFIX = "vaultbook-explorer-"  # every static explorer's root element id starts with this
# zlib level of the static page's frames: the decoded pixels and palette are the same at every
# level, only the deflate stream differs. On chapter 3's 351 frames, level 9 (what
# optimize=True gives) took 11 ms a frame, two thirds of the page's time; level 8 4.3 ms for
# a page 2.6 % larger, level 7 1.9 ms for 12.5 % larger (about 14.6 kB of HTML a frame).
# Level 8: a reader on a phone downloads the page, the build pays ~1 s more once.
PNG_LEVEL = 8
# One frame layout for every screen: FRAME_PX CSS pixels at which its SMALL_PT text is 9 px,
# a phone's column (a 390 px phone less its margins) without scrolling; drawn at the book's 2x
# (style.DPI), so a 2x screen shows it sharp. A desktop shows it up to 1.5x (DESKTOP_MAX_PX).
FRAME_PX = (340, 290)
DESKTOP_MAX_PX = 510


class _Plot:
    """One Agg figure with raw, smoothed, truth lines; the smoothed line is blitted."""

    def __init__(self, data: ExplorerData, *, size=FRAME_PX, dpi=DPI):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.data = data
        width, height = size  # CSS px, at which 1 pt of text is 1 px: 72 px per inch
        self.fig = Figure(figsize=(width / 72, height / 72), dpi=dpi)
        FigureCanvasAgg(self.fig)
        # room (px of the 340 x 290 frame): 58 left for the ticks and the axis label, 34
        # below, 68 above for the two-row legend and the two-line title
        self.fig.subplots_adjust(
            left=58 / width, right=1 - 8 / width, bottom=34 / height, top=1 - 68 / height
        )
        ax = self.ax = self.fig.add_subplot()
        self.raw = ax.plot([], [], "o", color="0.6", ms=2.5, label="raw (central differences)")[0]
        self.truth = ax.plot([], [], "--", color="k", lw=1.2, label="truth (dashed)")[0]
        self.smooth = ax.plot([], [], "-", color="C0", lw=2.0, label="smoothed (solid)")[0]
        self.smooth.set_animated(True)
        self.truth.set_animated(True)  # drawn over the smoothed line
        self.events = [ax.axvline(0, color="0.8", lw=0.8, zorder=0) for _ in range(2)]
        ax.set_xlabel("time (s)")
        ax.grid(True, color="0.88")
        self.legend = self.fig.legend(
            loc="upper left", ncols=2, frameon=False, fontsize=SMALL_PT, borderaxespad=0.2,
            columnspacing=1.0, handlelength=1.6,
        )  # fmt: skip
        self._background = None

    def show(self, trial, coordinate, derivative, curves: Curves, limits) -> None:
        """Draw everything but the smoothed line for a new view; keep it as the background."""
        self.raw.set_data(curves.time, curves.raw)
        truth = curves.truth is not None
        self.truth.set_data(curves.time, curves.truth if truth else np.full_like(curves.time, 0))
        self.truth.set_visible(truth)
        events = self.data.events(trial)
        for line, key in zip(self.events, ("hand_contact", "takeoff"), strict=True):
            line.set_xdata([curves.time[events[key]]] * 2)
        self.ax.set_xlim(curves.time[0], curves.time[-1])
        self.ax.set_ylim(*limits)
        self.ax.set_ylabel(axis_label(coordinate, derivative))
        raw = "raw (dots)" if derivative == "position" else "raw (central diff., dots)"
        self.legend.get_texts()[0].set_text(raw)
        name = NAMES[COORDINATES.index(coordinate)]
        self.ax.set_title(
            f"{trial}: {derivative} of {coordinate} ({name})\ngrey lines: hand contact, take-off",
            fontsize=SMALL_PT,
            loc="left",
        )
        self.fig.canvas.draw()
        self._background = self.fig.canvas.copy_from_bbox(self.fig.bbox)

    def png(self, smoothed, *, optimize: bool = False) -> bytes:
        """The figure with ``smoothed`` drawn on the background, as PNG bytes."""
        from PIL import Image

        canvas = self.fig.canvas
        canvas.restore_region(self._background)
        self.smooth.set_data(self.raw.get_xdata(), smoothed)
        self.ax.draw_artist(self.smooth)
        if self.truth.get_visible():
            self.ax.draw_artist(self.truth)
        image = Image.frombuffer("RGBA", canvas.get_width_height(), canvas.buffer_rgba())
        out = io.BytesIO()
        if optimize:  # small frames for the static page: a 32-colour palette
            image = image.convert("RGB").quantize(32, method=Image.Quantize.FASTOCTREE)
            image.save(out, "png", compress_level=PNG_LEVEL)
        else:
            image.save(out, "png", compress_level=1)
        return out.getvalue()


def _data(trials, truths) -> ExplorerData:
    if not isinstance(trials, ExplorerData):
        return ExplorerData(trials, truths)
    if truths is not None:
        raise ValueError("truths must be None when trials is an ExplorerData (it holds them)")
    return trials


def _count_text(data: ExplorerData, trial: str, count: int) -> str:
    mean, sd = data.expected_sign_changes(trial)
    return f"{count} sign changes of the residual (white noise: {mean:.1f} ± {sd:.1f})"


def explorer(
    trials, truths=None, *, trial=None, coordinate="x2", derivative="velocity", cutoff=6.0
):
    """A live cut-off explorer for Jupyter: dropdowns, a cut-off slider, the figure, the count.

    Parameters
    ----------
    trials : sequence of Trial, or ExplorerData
        The trials (or a prepared :class:`ExplorerData`, with ``truths`` None).
    truths : sequence of Trial or mapping, optional
        Their noise-free versions (see :class:`ExplorerData`).
    trial, coordinate, derivative, cutoff : keyword-only
        The first view: trial name (default the first), ``"x1"``..``"x7"``, ``"position"`` /
        ``"velocity"`` / ``"acceleration"``, cut-off (Hz).

    Returns
    -------
    ipywidgets.VBox
        ``children`` = (HBox of the trial, coordinate and derivative Dropdowns, the cut-off
        FloatSlider (2-15 Hz, step 0.5), an Image holding the PNG figure, an HTML label with
        the sign-change count). A slider move redraws only the smoothed line (blitting).
    """
    import ipywidgets as w

    data = _data(trials, truths)
    trial = data.names[0] if trial is None else check_choice(trial, data.names, "trial")
    check_choice(coordinate, COORDINATES, "coordinate")
    check_choice(derivative, DERIVATIVES, "derivative")
    lo, hi, step = SLIDER
    if not lo <= cutoff <= hi:
        raise ValueError(f"cutoff must be in the slider's range [{lo:g}, {hi:g}] Hz, got {cutoff}")
    plot = _Plot(data)
    dd = dict(layout=w.Layout(width="auto"))
    menus = [
        w.Dropdown(options=data.names, value=trial, description="trial", **dd),
        w.Dropdown(options=COORDINATES, value=coordinate, description="coordinate", **dd),
        w.Dropdown(options=DERIVATIVES, value=derivative, description="derivative", **dd),
    ]
    slider = w.FloatSlider(
        value=float(cutoff), min=lo, max=hi, step=step, description="cut-off",
        readout_format=".1f", continuous_update=True, layout=w.Layout(width="60%"),
    )  # fmt: skip
    image = w.Image(format="png", width=DESKTOP_MAX_PX)
    label = w.HTML()

    busy = []  # non-empty while a new view is set up: slider events then wait for it

    def redraw(_=None):
        if busy:
            return
        c = data.curves(*[m.value for m in menus], slider.value)
        image.value = plot.png(c.smoothed)
        label.value = (
            f"cut-off {slider.value:.1f} Hz: {_count_text(data, menus[0].value, c.sign_changes)}"
        )

    def new_view(_=None):
        view = [m.value for m in menus]
        top = min(hi, step * np.floor((data.fs(view[0]) / 2 - 1e-9) / step))
        busy.append(True)
        try:
            slider.max, slider.value = top, min(slider.value, top)
            limits = data.limits(*view, [lo, slider.value, top])
            plot.show(*view, data.curves(*view, slider.value), limits)
        finally:
            busy.clear()
        redraw()

    for m in menus:
        m.observe(new_view, names="value")
    slider.observe(redraw, names="value")
    new_view()
    return w.VBox([w.HBox(menus), slider, image, label])


def _as_choices(value, options, name: str) -> tuple:
    values = (value,) if isinstance(value, str) else tuple(value)
    if not values:
        raise ValueError(f"{name} must name at least one of {options}")
    return tuple(check_choice(v, options, name) for v in values)


def static_explorer(
    trials,
    truths=None,
    *,
    trial=None,
    coordinate="x2",
    derivative="velocity",
    cutoffs=DEFAULT_CUTOFFS,
    cutoff=6.0,
    key="cutoff",
    start=None,
    max_frames=300,
) -> str:
    """A cut-off explorer as self-contained HTML (no kernel, no network): precomputed frames.

    Parameters
    ----------
    trials, truths
        As for :func:`explorer` (``trials`` may be an :class:`ExplorerData`).
    trial, coordinate, derivative : str or sequence of str, keyword-only
        The views to precompute (``trial`` None: the first trial). Where more than one value is
        given, a ``<select>`` lets the reader choose among them.
    cutoffs : array_like, shape (m,), keyword-only
        Cut-offs (Hz) of the frames, strictly increasing, in (0, fs/2): the range input steps
        through them.
    cutoff : float, keyword-only
        The cut-off shown first (the nearest of ``cutoffs``).
    start : mapping of str to str, optional, keyword-only
        The view shown first, by menu (``{"derivative": "velocity"}``); a menu it does not name
        starts at its first value.
    key : str, keyword-only
        Makes the element ids: the root is ``"vaultbook-explorer-" + key``; use distinct keys
        for several explorers on one page. Letters, digits, ``-`` and ``_``.
    max_frames : int, keyword-only
        Refuse more frames than this (views x cut-offs); a frame is 10-15 kB of HTML.

    Returns
    -------
    str
        HTML for ``IPython.display.HTML``. The same input gives the same string (no random ids,
        no timestamps); it holds no external URL.
    """
    data = _data(trials, truths)
    if not isinstance(key, str) or not re.fullmatch(r"[A-Za-z0-9][-A-Za-z0-9_]*", key):
        raise ValueError(f"key must be letters, digits, '-' or '_', got {key!r}")
    menus = {
        "trial": _as_choices(data.names[0] if trial is None else trial, data.names, "trial"),
        "coordinate": _as_choices(coordinate, COORDINATES, "coordinate"),
        "derivative": _as_choices(derivative, DERIVATIVES, "derivative"),
    }
    first = {name: 0 for name in menus}
    for name, value in (start or {}).items():
        if name not in menus or value not in menus[name]:
            raise ValueError(f"start: {name}={value!r} is not one of the views precomputed")
        first[name] = menus[name].index(value)
    fc = np.asarray(cutoffs, dtype=float)
    top = min(data.fs(t) for t in menus["trial"]) / 2
    if fc.ndim != 1 or fc.size < 2 or np.any(np.diff(fc) <= 0) or fc[0] <= 0 or fc[-1] >= top:
        raise ValueError(f"cutoffs must be >= 2 increasing values in (0, fs/2) = (0, {top:g}) Hz")
    views = list(itertools.product(*menus.values()))
    if len(views) * fc.size > max_frames:
        raise ValueError(f"{len(views)} views x {fc.size} cutoffs exceed max_frames={max_frames}")
    plot = _Plot(data)
    frames = []
    for view in views:
        curves = [data.curves(*view, f) for f in fc]
        plot.show(*view, curves[0], data.limits(*view, fc))
        frames.append(
            {
                "frames": [
                    base64.b64encode(plot.png(c.smoothed, optimize=True)).decode() for c in curves
                ],
                "counts": [_count_text(data, view[0], c.sign_changes) for c in curves],
            }
        )
    view0 = 0
    for name, opts in menus.items():  # row-major index of the first view, as the script's
        view0 = view0 * len(opts) + first[name]
    start = int(np.argmin(np.abs(fc - cutoff)))
    root = ID_PREFIX + key
    payload = {
        "cutoffs": [f"{f:.1f}" for f in fc],
        "sizes": [len(v) for v in menus.values()],
        "views": frames,
    }
    selects = "".join(
        f'<label>{name} <select id="{root}-{name}">'
        + "".join(
            f'<option value="{i}"{" selected" * (i == first[name])}>{html.escape(v)}</option>'
            for i, v in enumerate(opts)
        )
        + "</select></label> "
        for name, opts in menus.items()
        if len(opts) > 1
    )
    return _TEMPLATE.format(
        root=root,
        selects=selects,
        last=fc.size - 1,
        start=start,
        cutoff=payload["cutoffs"][start],
        count=html.escape(frames[view0]["counts"][start]),
        png=frames[view0]["frames"][start],
        dpi=plot.fig.dpi,
        width=FRAME_PX[0],
        height=FRAME_PX[1],
        shown=DESKTOP_MAX_PX,
        lo=payload["cutoffs"][0],
        hi=payload["cutoffs"][-1],
        data=json.dumps(payload, separators=(",", ":")).replace("</", "<\\/"),
    )


_TEMPLATE = """<div id="{root}" class="vaultbook-explorer">
<div>{selects}<label>cut-off <span class="vaultbook-explorer-end">{lo} Hz</span> \
<input type="range" id="{root}-slider" min="0" max="{last}" step="1" value="{start}" \
style="vertical-align:middle;width:16em;max-width:45%"> \
<span class="vaultbook-explorer-end">{hi} Hz</span></label><br>
<span id="{root}-text">shown: <span id="{root}-cutoff">{cutoff}</span> Hz: \
<span id="{root}-count">{count}</span></span></div>
<img id="{root}-img" width="{width}" height="{height}" data-dpi="{dpi:g}" \
style="width:{shown}px;max-width:100%;height:auto" \
alt="The chosen coordinate of the chosen trial against time: raw values as grey dots, the \
smoothed curve at the slider's cut-off as a solid blue line and, for synthetic data, the truth \
as a black dashed line" \
src="data:image/png;base64,{png}">
<script type="application/json" id="{root}-data">{data}</script>
<script>
(function () {{
  var el = function (s) {{ return document.getElementById("{root}-" + s); }};
  var d = JSON.parse(el("data").textContent), slider = el("slider");
  var menus = ["trial", "coordinate", "derivative"].map(el);
  function update() {{
    var v = 0, i = Number(slider.value);
    menus.forEach(function (m, k) {{ v = v * d.sizes[k] + (m ? Number(m.value) : 0); }});
    el("img").src = "data:image/png;base64," + d.views[v].frames[i];
    el("cutoff").textContent = d.cutoffs[i];
    el("count").textContent = d.views[v].counts[i];
  }}
  slider.addEventListener("input", update);
  menus.forEach(function (m) {{ if (m) m.addEventListener("change", update); }});
}})();
</script>
</div>"""
