"""Animations for the static book: two stick-figure sequences side by side, the horse to scale.

The animation is a matplotlib ``FuncAnimation`` turned into self-contained HTML by
``to_jshtml`` (frames embedded as PNG, played by a small script, no kernel needed).
:func:`animation_html` makes that HTML fit an offline, reproducible book: the Font Awesome
stylesheet it links from a CDN is removed (the book's theme already draws the buttons), the
random id matplotlib gives each animation is replaced by a fixed one, and each embedded frame is
written on one line so a sanitizer can shorten it as a whole.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from html import escape

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation

from vaultlib.constants import HORSE_HEIGHT
from vaultlib.views.narrow import NARROW_WIDTH_IN
from vaultlib.views.plotting import draw_horse
from vaultlib.views.style import SMALL_PT

__all__ = ["vault_animation", "animation_html"]

MAX_FRAMES = 60  # default frame limit: at the default size and 144 dpi the HTML is about 3.5 MB
_FA_LINK = re.compile(r"<link[^>]*font-awesome[^>]*>\s*", re.IGNORECASE)
_URL = re.compile(r"https?://", re.IGNORECASE)
_B64_BREAK = re.compile(r"(?<=[A-Za-z0-9+/=])\\\n(?=[A-Za-z0-9+/=\"])")
_UID = re.compile(r"[A-Za-z][A-Za-z0-9_]*")


def _check_frames(name: str, frames) -> np.ndarray:
    a = np.asarray(frames, dtype=float)
    if a.ndim != 3 or a.shape[1:] != (6, 2):
        raise ValueError(f"{name}: expected joint positions of shape (n, 6, 2), got {a.shape}")
    if not np.all(np.isfinite(a)):
        bad = int(np.flatnonzero(~np.isfinite(a).all(axis=(1, 2)))[0])
        raise ValueError(f"{name}: frame {bad} holds a non-finite joint position")
    return a


def _check_cm(name: str, cm, n: int) -> np.ndarray | None:
    if cm is None:
        return None
    c = np.asarray(cm, dtype=float)
    if c.shape != (n, 2) or not np.all(np.isfinite(c)):
        raise ValueError(f"{name}: expected finite CM positions of shape ({n}, 2), got {c.shape}")
    return c


def _panels(a, b, cms, labels, horse_end_x, horse_height, figsize, dpi):
    """The two stacked panels with the horse, equal axes in metres, and empty artists."""
    both = np.concatenate([a, b]).reshape(-1, 2)
    x_lo = min(both[:, 0].min(), horse_end_x - 1.7) - 0.2
    x_hi = both[:, 0].max() + 0.2
    y_hi = both[:, 1].max() + 0.2
    fig, axes = plt.subplots(
        2, 1, figsize=figsize, dpi=dpi, sharex=True, sharey=True, layout="constrained"
    )
    artists = []
    for ax, label, frames, cm, color in zip(axes, labels, (a, b), cms, ("C0", "C1"), strict=True):
        draw_horse(ax, end_x=horse_end_x, height=horse_height)
        ax.set(xlim=(x_lo, x_hi), ylim=(-0.05, y_hi), aspect="equal", ylabel="y (m)")
        ax.set_title(label, loc="left", fontsize=SMALL_PT)
        (body,) = ax.plot([], [], "-o", color=color, lw=2, ms=3)
        (head,) = ax.plot([], [], "o", color=color, ms=8, mfc="white")
        (dot,) = ax.plot([], [], "ko", ms=3)
        (trace,) = ax.plot([], [], "k-", lw=0.8)
        artists.append((frames, cm, body, head, dot, trace))
    axes[-1].set_xlabel("x (m)")
    return fig, axes, artists


LAYOUT_PASSES = 40  # at most this many constrained-layout passes before the layout is frozen


def _freeze_layout(fig, axes, title, captions) -> None:
    """Settle the constrained layout once, with the longest caption shown, then fix it.

    The two equal-aspect panels make constrained layout move the axes a little at every draw
    (it approaches its fixed point over some 25 passes), so a layout run for every frame made
    the panels shift by a few pixels over the first frames, and cost a third of each frame's
    time. The passes run without rendering until no axes moves by more than 1e-9 of the
    figure; every frame is then drawn with the same positions.
    """
    title.set_text(max((str(c) for c in captions), key=len) if captions is not None else "")
    before = None
    for _ in range(LAYOUT_PASSES):
        fig.draw_without_rendering()
        now = np.array([ax.get_position().bounds for ax in axes])
        if before is not None and np.max(np.abs(now - before)) <= 1e-9:
            break
        before = now
    fig.set_layout_engine("none")
    title.set_text("")


def vault_animation(
    frames_a,
    frames_b,
    *,
    horse_end_x: float,
    labels: Sequence[str] = ("trial", "optimum"),
    fps: float = 12.0,
    cm_a=None,
    cm_b=None,
    captions: Sequence[str] | None = None,
    horse_height: float = HORSE_HEIGHT,
    figsize: tuple[float, float] = (NARROW_WIDTH_IN, 5.2),
    dpi: float = 100.0,
    max_frames: int = MAX_FRAMES,
) -> FuncAnimation:
    """Two stick-figure sequences side by side, frame by frame, each with the horse to scale.

    Parameters
    ----------
    frames_a, frames_b : array_like, shape (n, 6, 2)
        Wrist, elbow, shoulder, hip, knee and ankle positions (m) of the two motions, in the
        same floor frame (x forward, y up); frame k of one is shown beside frame k of the other,
        so sample both at the same normalized times
        (:func:`vaultlib.postflight.simulation.resample`).
    horse_end_x : float, keyword-only
        x of the far end of the horse (m), the same for both panels.
    labels : (str, str)
        Panel titles.
    fps : float
        Frames per second of playback (> 0).
    cm_a, cm_b : array_like, shape (n, 2), optional
        CM positions (m): drawn as a dot and, up to the current frame, as a path.
    captions : sequence of str, length n, optional
        Text shown above the panels at each frame (e.g. the phase).
    horse_height : float
        Height of the top of the horse (m).
    figsize, dpi
        Figure size (inches) and resolution of the frames: the two panels one above the other.
        The default width is a phone's (:data:`~vaultlib.views.narrow.NARROW_WIDTH_IN`), so
        one set of frames shows 9 pt text at 9 px there without scrolling, and the HTML
        stays small.
    max_frames : int
        Refuse more frames than this (the HTML grows with every frame).

    Returns
    -------
    matplotlib.animation.FuncAnimation
        With exactly n frames; its figure is closed, so a notebook shows only the animation.

    Raises
    ------
    ValueError
        Frames of the wrong shape, non-finite, of different lengths, fewer than 2 or more than
        ``max_frames``; a bad ``cm_a``, ``cm_b``, ``captions``, ``labels`` or ``fps``.
    """
    a, b = _check_frames("frames_a", frames_a), _check_frames("frames_b", frames_b)
    n = len(a)
    if len(b) != n:
        raise ValueError(f"frames_b: has {len(b)} frames, frames_a has {n}; they must match")
    if not 2 <= n <= max_frames:
        raise ValueError(f"frames_a: need 2 to max_frames={max_frames} frames, got {n}")
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps: must be a positive number, got {fps!r}")
    labels = list(labels)
    if len(labels) != 2:
        raise ValueError(f"labels: need two panel titles, got {labels!r}")
    cms = [_check_cm("cm_a", cm_a, n), _check_cm("cm_b", cm_b, n)]
    if captions is not None and len(captions) != n:
        raise ValueError(f"captions: need one caption a frame ({n}), got {len(captions)}")

    fig, axes, artists = _panels(a, b, cms, labels, horse_end_x, horse_height, figsize, dpi)
    title = fig.suptitle("", fontsize=SMALL_PT)
    _freeze_layout(fig, axes, title, captions)

    def update(k):
        for frames, cm, body, head, dot, trace in artists:
            body.set_data(frames[k, :, 0], frames[k, :, 1])
            head.set_data(frames[k, 2:3, 0], frames[k, 2:3, 1])
            if cm is not None:
                dot.set_data(cm[k : k + 1, 0], cm[k : k + 1, 1])
                trace.set_data(cm[: k + 1, 0], cm[: k + 1, 1])
        if captions is not None:
            title.set_text(str(captions[k]))
        return ()

    anim = FuncAnimation(fig, update, frames=n, interval=1000.0 / fps, blit=False)
    plt.close(fig)
    return anim


def animation_html(anim: FuncAnimation, *, uid: str = "vault", alt: str = "animation") -> str:
    """``anim.to_jshtml()`` made offline and reproducible.

    Parameters
    ----------
    anim : matplotlib.animation.Animation
    uid : str, keyword-only
        Replaces matplotlib's random 32-hex id in the element ids and the script's variable
        name (a letter, then letters, digits or ``_``). Give each animation on one page its
        own ``uid``.
    alt : str, keyword-only
        Alternative text of the frame image, for readers who cannot see it; the image also
        carries its resolution as ``data-dpi`` (the browser test checks text size with it).

    Returns
    -------
    str
        The HTML, with the Font Awesome ``<link>`` removed, no ``http(s)://`` address left,
        the id fixed and each embedded PNG frame's base64 text on a single line.

    Raises
    ------
    ValueError
        A bad ``uid``, or an address other than Font Awesome's in the HTML (a matplotlib
        version that fetches something else must be looked at, not shipped).
    """
    if not isinstance(uid, str) or not _UID.fullmatch(uid):
        raise ValueError(f"uid: need a letter then letters, digits or '_', got {uid!r}")
    # the resolution to_jshtml renders the frames at: savefig.dpi, as Animation.save reads it
    dpi = plt.rcParams["savefig.dpi"]
    dpi = anim._fig.dpi if dpi == "figure" else float(dpi)
    html = _FA_LINK.sub("", anim.to_jshtml())
    ids = set(re.findall(r"_anim_img([0-9a-f]{32})", html))
    for random_id in ids:
        html = html.replace(random_id, uid)
    html = _B64_BREAK.sub("", html)
    html = html.replace(
        f'<img id="_anim_img{uid}"',
        f'<img id="_anim_img{uid}" alt="{escape(alt, quote=True)}" data-dpi="{dpi:g}"',
    )
    found = _URL.search(html)
    if found:
        line = html[found.start() : html.find("\n", found.start())]
        raise ValueError(f"anim: its HTML still refers to a web address: {line[:120]!r}")
    return html
