"""Figures shared by the chapters: stick figures, the horse, kinegrams.

Plotting lives at the edge of the library: nothing in the mechanics imports this module.
Importing it applies the book's figure style (:mod:`vaultlib.views.style`: 2x resolution, no
text below 9 pt) and, in IPython, gives every figure its phone layout
(:mod:`vaultlib.views.narrow`).
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Patch, Rectangle

from vaultlib.constants import HORSE_HEIGHT, G
from vaultlib.views.narrow import DRAW_WIDTH_IN, narrow_version
from vaultlib.views.narrow import install as _install_narrow
from vaultlib.views.style import MAX_WIDTH_IN, SMALL_PT, apply_book_style

apply_book_style()
_install_narrow()  # in IPython, every figure's PNG carries its phone layout

HORSE_LENGTH = 1.60  # length of the men's long horse (m), FIG apparatus norms
HORSE_BODY_DEPTH = 0.35  # drawn depth of the horse body below its top (m), for the picture only


def draw_horse(ax: Axes, end_x: float, *, height: float = HORSE_HEIGHT, **kwargs) -> None:
    """Draw the long horse to scale: a body ending at ``end_x`` (m) with its top at ``height``.

    Parameters
    ----------
    ax : matplotlib Axes
    end_x : float
        Horizontal position of the far end of the horse (m).
    height : float, keyword-only
        Height of the top of the horse (m).
    """
    style = {"facecolor": "0.85", "edgecolor": "0.4", "zorder": 0} | kwargs
    ax.add_patch(
        Rectangle(
            (end_x - HORSE_LENGTH, height - HORSE_BODY_DEPTH),
            HORSE_LENGTH,
            HORSE_BODY_DEPTH,
            **style,
        )
    )
    for x in (end_x - HORSE_LENGTH + 0.25, end_x - 0.25):
        ax.plot([x, x], [0, height - HORSE_BODY_DEPTH], color="0.4", lw=2, zorder=0)
    ax.axhline(0.0, color="0.3", lw=1, zorder=0)


def draw_body(
    ax: Axes,
    joints: np.ndarray,
    *,
    cm: np.ndarray | None = None,
    color: str = "C0",
    alpha: float = 1.0,
    lw: float = 2.0,
    label: str | None = None,
) -> None:
    """Draw one stick figure.

    Parameters
    ----------
    ax : matplotlib Axes
    joints : ndarray, shape (6, 2)
        Wrist, elbow, shoulder, hip, knee and ankle positions (m).
    cm : ndarray, shape (2,), optional, keyword-only
        Whole-body centre of mass (m), drawn as a dot.
    """
    joints = np.asarray(joints)
    ax.plot(joints[:, 0], joints[:, 1], "-o", color=color, alpha=alpha, lw=lw, ms=3, label=label)
    ax.plot(*joints[2], "o", color=color, alpha=alpha, ms=9, mfc="white")  # head at shoulder
    if cm is not None:
        ax.plot(*cm, "o", color="k", alpha=alpha, ms=4)


def body_key(
    ax: Axes, *, cm: bool = True, color: str = "0.3", outside: bool = False, **legend
) -> None:
    """A legend that also says what the stick figures' markers are.

    Adds to the axes' labelled lines: a line with small dots (segments and joints), an open
    circle (the head, drawn at the shoulder) and, with ``cm``, a black dot (the centre of mass).

    Parameters
    ----------
    ax : matplotlib Axes
    cm : bool, keyword-only
        Include the centre-of-mass dot.
    color : str, keyword-only
        Colour of the key's stick and circle.
    outside : bool, keyword-only
        Put the key below the axes, outside them, where it hides nothing (the figure needs
        constrained layout); ``loc`` is then not used.
    **legend
        Passed to ``ax.legend`` (e.g. ``loc``, ``ncols``).
    """
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    key = [
        Line2D([], [], color=color, marker="o", ms=3, lw=2, label="segments, joints"),
        Line2D(
            [], [], color=color, marker="o", ms=9, mfc="white", ls="", label="head (at shoulder)"
        ),
    ]
    if cm:
        key.append(Line2D([], [], color="k", marker="o", ms=4, ls="", label="centre of mass"))
    handles, labels = handles + key, labels + [h.get_label() for h in key]
    if outside:
        legend.pop("loc", None)
        legend.setdefault("ncols", min(len(handles), 2))  # two columns fit a phone too
        ax.figure.legend(handles, labels, loc="outside lower center", frameon=False, **legend)
    else:
        ax.legend(handles=handles, labels=labels, **legend)


def kinegram(
    ax: Axes,
    joints: np.ndarray,
    every: int = 4,
    *,
    cm: np.ndarray | None = None,
    color: str = "C0",
    offset: float = 0.0,
) -> None:
    """Draw every ``every``-th stick figure of a motion, shifted right by ``offset`` (m).

    Parameters
    ----------
    joints : ndarray, shape (n, 6, 2)
    cm : ndarray, shape (n, 2), optional
    """
    joints = np.asarray(joints)
    for k in range(0, len(joints), every):
        shift = np.array([offset, 0.0])
        draw_body(
            ax,
            joints[k] + shift,
            cm=None if cm is None else cm[k] + shift,
            color=color,
            alpha=0.4 + 0.6 * k / max(len(joints) - 1, 1),
            lw=1.2,
        )


def scene(figsize=(8, 4)) -> tuple[plt.Figure, Axes]:
    """A figure with equal axes in metres, x forward and y up."""
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return fig, ax


def shown_name(variable: str) -> str:
    """A Table III.1 variable as the thesis prints it: ``DELTA_HVH`` is ΔHVH."""
    return variable.replace("DELTA_", "\N{GREEK CAPITAL LETTER DELTA}")


def deterministic_diagram(values=None, *, figsize=(8.5, 10.0)) -> plt.Figure:
    """Draw the deterministic model (Fig III.5) as a layered graph.

    Parameters
    ----------
    values : mapping, optional
        Table III.1 variable name -> text printed under the box's name, e.g. one line per
        trial (``"trial1: 3.41\ntrial2: 3.38"``).
    figsize : (float, float), keyword-only
        Figure size (in); the boxes' text is :data:`~vaultlib.views.style.SMALL_PT` points.
    """
    from vaultlib.deterministic import EDGES, NODES, layered_layout

    pos = layered_layout()
    n_levels = max(lv for _, lv in pos.values()) + 1
    fig, ax = plt.subplots(figsize=figsize, layout="constrained")
    ax.set_axis_off()
    xy = {k: (x, n_levels - 1 - lv) for k, (x, lv) in pos.items()}
    boxes = {}
    for node in NODES:
        x, y = xy[node.key]
        text = node.label
        if node.variable:
            text += f"\n[{shown_name(node.variable)}]"
            if values is not None and node.variable in values:
                text += f"\n{values[node.variable]}"
        face = "#dbe9f6" if node.variable else "#f2f2f2"
        boxes[node.key] = ax.text(
            x,
            y,
            text,
            ha="center",
            va="center",
            fontsize=SMALL_PT,
            linespacing=1.1,
            bbox={"boxstyle": "round,pad=0.25", "fc": face, "ec": "0.4"},
        )
    for parent, child in EDGES:  # from the top of the cause to the bottom of its effect
        ax.annotate(
            "",
            xy=(0.5, 0.0),
            xycoords=boxes[parent],
            xytext=(0.5, 1.0),
            textcoords=boxes[child],
            arrowprops={"arrowstyle": "->", "color": "0.5", "lw": 0.8, "shrinkA": 3, "shrinkB": 3},
            zorder=1,
        )
    ax.set_xlim(-0.02, 1.02)
    ax.set_ylim(-0.6, n_levels - 0.4)
    narrow_version(fig, lambda: deterministic_outline(values))
    return fig


def deterministic_outline(values=None, *, width_in: float = DRAW_WIDTH_IN) -> plt.Figure:
    """The deterministic model as an indented outline: the phone layout of Fig III.5.

    Each factor is listed under the box it is a factor of, one indent deeper, with its Table
    III.1 variable and values; a factor of two boxes is written out under the first and named
    again, "(above)", under the second.

    Parameters
    ----------
    values : mapping, optional
        As for :func:`deterministic_diagram`.
    width_in : float, keyword-only
        Width of the figure (in); its text is :data:`~vaultlib.views.style.SMALL_PT` points.
    """
    import textwrap

    from vaultlib.deterministic import EDGES, NODES

    nodes = {node.key: node for node in NODES}
    children: dict[str, list[str]] = {}
    for parent, child in EDGES:
        children.setdefault(parent, []).append(child)
    indent_in, char_in = 0.14, 0.078  # one level's indent; a 9 pt character's mean width (in)
    lines: list[tuple[int, str, bool]] = []  # (depth, text, is the box of a variable)
    seen: set[str] = set()

    def visit(key: str, depth: int) -> None:
        node = nodes[key]
        name = node.label.replace("\n", " ")
        name += f" [{shown_name(node.variable)}]" if node.variable else ""
        name += " (above)" if key in seen else ""
        room = max(12, int((width_in - depth * indent_in) / char_in))
        lines.extend((depth, part, bool(node.variable)) for part in textwrap.wrap(name, room))
        if key in seen:
            return
        seen.add(key)
        if values is not None and node.variable in values:
            room = max(12, int((width_in - (depth + 1) * indent_in) / char_in))
            text = "   ".join(str(values[node.variable]).splitlines())
            lines.extend((depth + 1, part, False) for part in textwrap.wrap(text, room))
        for child in children.get(key, []):
            visit(child, depth + 1)

    root = next(node.key for node in NODES if all(node.key != c for _, c in EDGES))
    visit(root, 0)
    line_in = SMALL_PT * 1.45 / 72
    fig = plt.figure(figsize=(width_in, line_in * (len(lines) + 0.6)))
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_axis_off()
    ax.set(xlim=(0, width_in), ylim=(len(lines) - 0.2, -0.6))
    for row, (depth, text, variable) in enumerate(lines):
        box = {"boxstyle": "round,pad=0.15", "fc": "#dbe9f6", "ec": "none"} if variable else None
        ax.text(depth * indent_in + 0.05, row, text, va="center", fontsize=SMALL_PT, bbox=box)
    return fig


def pushoff_sequence(
    ax: Axes,
    coefs,
    t_c: float,
    body,
    *,
    n: int = 6,
    color: str = "C0",
    offset: float = 0.0,
    label: str | None = None,
) -> np.ndarray:
    """Draw ``n`` stick figures of a polynomial push-off from hand contact to take-off.

    Parameters
    ----------
    coefs : ndarray, shape (7, 6)
        Quintic coefficients of x1..x7 (:mod:`vaultlib.optimize.ritz`).
    t_c : float
        Contact time (s).
    body : BodyModel
    offset : float, keyword-only
        Horizontal shift of the drawing (m), to set two sequences side by side.

    Returns
    -------
    ndarray, shape (n, 2)
        The CM positions drawn (m, before the offset).
    """
    from vaultlib import kinematics
    from vaultlib.optimize import ritz

    q, _, _ = ritz.evaluate(coefs, np.linspace(0.0, t_c, n))
    joints = kinematics.q_to_joints(q, body)
    cm = kinematics.center_of_mass(q, body)
    kinegram(ax, joints, 1, cm=cm, color=color, offset=offset)
    ax.plot(cm[:, 0] + offset, cm[:, 1], color=color, lw=1, label=label)
    return cm


def plot_events(time, events: dict, *, evidence: dict | None = None, joints=None, ax=None):
    """Plot the wrist speed and the CM vertical acceleration with the events marked.

    Parameters
    ----------
    time : array_like, shape (n,)
        Time (s).
    events : dict
        ``hand_contact``, ``takeoff``, ``landing`` row indices (e.g. from
        :func:`vaultlib.importers.events.suggest_events`).
    evidence : dict, optional, keyword-only
        The ``evidence`` of :func:`vaultlib.importers.events.suggest_events`; needed for the curves.
    joints : array_like, shape (n, 6, 2), optional, keyword-only
        Adds the wrist and ankle heights (m).
    ax : sequence of two matplotlib Axes, optional, keyword-only

    Returns
    -------
    matplotlib.figure.Figure
    """
    time = np.asarray(time, dtype=float)
    if ax is None:
        # a phone's width (vaultlib.views.narrow): the own-film page shows this figure
        fig, ax = plt.subplots(
            2, 1, sharex=True, figsize=(DRAW_WIDTH_IN, 6.6), layout="constrained"
        )
    else:
        fig = ax[0].figure
    if evidence is not None:
        ax[0].plot(time, evidence["wrist_speed"], label="wrist speed (m/s)")
        ax[0].axhline(evidence["speed_threshold"], ls=":", c="k", label="threshold")
        ax[1].plot(time, evidence["cm_acceleration"][:, 1], label="CM vertical acc. (m/s$^2$)")
        ax[1].axhspan(-G - evidence["accel_tolerance"], -G + evidence["accel_tolerance"],
                      color="0.9", label="$-g$ band")  # fmt: skip
    if joints is not None:
        j = np.asarray(joints, dtype=float)
        ax[0].plot(time, j[:, 0, 1], ls="--", label="wrist height (m)")
        ax[0].plot(time, j[:, 5, 1], ls="--", label="ankle height (m)")
    for name, style in (("hand_contact", "g"), ("takeoff", "r"), ("landing", "b")):
        for a in ax:  # named in the key, where no curve hides the name
            a.axvline(time[events[name]], c=style, lw=1, label=name.replace("_", " "))
    ax[1].set_xlabel("time (s)")
    # each key under its panel, covering no curve
    ax[0].legend(fontsize=SMALL_PT, loc="upper center", bbox_to_anchor=(0.5, -0.04), ncols=2,
                 frameon=False)  # fmt: skip
    handles, labels = ax[1].get_legend_handles_labels()
    keep = [i for i, label in enumerate(labels) if label not in ("hand contact", "takeoff",
                                                                  "landing")]  # fmt: skip
    fig.legend([handles[i] for i in keep], [labels[i] for i in keep], fontsize=SMALL_PT,
               loc="outside lower center", ncols=2, frameon=False)  # fmt: skip
    return fig


def sign_change_curve(
    ax: Axes,
    curve,
    *,
    target=None,
    marks: dict | None = None,
    band: bool = True,
) -> None:
    """Residual sign-change counts against the white-noise level, one line per cut-off.

    Parameters
    ----------
    ax : matplotlib Axes
    curve : vaultlib.synthetic.noise.SignChangeCurve
        Mean counts (and their standard deviation, drawn as a band) against the noise level,
        plotted in mm on a logarithmic axis from the first non-zero level; the counts of the
        noise alone are drawn dotted at the right.
    target : array_like, shape (k,), optional, keyword-only
        Published counts, one per cut-off, drawn dashed in the cut-off's colour.
    marks : dict, optional, keyword-only
        Label -> noise level (m), drawn as vertical grey lines (solid, dash-dot, dashed) named
        in the key below the axes with the cut-offs (the figure needs constrained layout).
    band : bool, keyword-only
        Draw the mean +- one standard deviation.
    """
    mm = 1000.0 * curve.levels[1:]
    for j, fc in enumerate(curve.cutoffs):
        color = f"C{j}"
        mean, sd = curve.mean[1:, j], curve.sd[1:, j]
        ax.plot(mm, mean, color=color, label=f"{fc:g} Hz")
        if band:
            ax.fill_between(mm, mean - sd, mean + sd, color=color, alpha=0.15, lw=0)
        ax.axhline(curve.noise_alone[j], color=color, ls=":", lw=1)
        if target is not None:
            ax.axhline(np.asarray(target, dtype=float)[j], color=color, ls="--", lw=1)
    for k, (label, level) in enumerate((marks or {}).items()):  # named in the key, not on
        # the curves
        ls = ("-", "-.", "--")[k % 3]
        ax.axvline(1000.0 * level, color="0.4", lw=0.8, ls=ls, label=label)
    ax.axhline((curve.n_points - 1) / 2, color="k", lw=0.6, alpha=0.5)
    ax.set_xscale("log")
    ax.set(xlabel="white digitizing error, standard deviation (mm)", ylabel="sign changes")
    handles, labels = ax.get_legend_handles_labels()
    ax.figure.legend(handles, labels, loc="outside lower center", ncols=3, frameon=False,
                     fontsize=SMALL_PT)  # fmt: skip


KEY_INSTANTS = ("hand contact", "take-off", "peak", "landing")


def key_frames(
    motions,
    *,
    horse_end_x: float,
    labels=("trial", "optimum"),
    figsize=(MAX_WIDTH_IN, 3.1),
) -> plt.Figure:
    """Two vaults at their key instants, one panel each: contact, take-off, peak, landing.

    Parameters
    ----------
    motions : sequence of two (joints, cm, frames)
        For each vault: joints, ndarray (n, 6, 2) (m); cm, ndarray (n, 2) (m); frames, four
        row indices of hand contact, take-off, the CM's peak and landing.
    horse_end_x : float, keyword-only
        Far end of the horse (m), drawn in every panel; both vaults share its frame.
    labels : two str, keyword-only

    Returns
    -------
    matplotlib Figure
        Four panels with equal axes in metres, all of the same width and height range, each
        centred on the two figures it shows (its ticks are positions along the run).
    """
    shown = [[joints[frames[i]] for joints, _, frames in motions] for i in range(4)]
    spans = [(np.min([p[:, 0] for p in ps]), np.max([p[:, 0] for p in ps])) for ps in shown]
    half = max(hi - lo for lo, hi in spans) / 2 + 0.4  # one scale: the widest panel's
    top = max(p[:, 1].max() for ps in shown for p in ps) + 0.25
    fig, axes = plt.subplots(1, 4, figsize=figsize, sharey=True, layout="constrained")
    for i, (ax, instant) in enumerate(zip(axes, KEY_INSTANTS, strict=True)):
        centre = sum(spans[i]) / 2
        draw_horse(ax, end_x=horse_end_x)
        for (joints, cm, frames), color, label in zip(motions, ("C0", "C1"), labels, strict=True):
            k = frames[i]
            draw_body(ax, joints[k], cm=cm[k], color=color, label=label if i == 0 else None)
        ax.set(xlim=(centre - half, centre + half), ylim=(-0.05, top), aspect="equal")
        ax.set_title(instant)
        ax.set_xlabel("x (m)")
    axes[0].set_ylabel("y (m)")
    fig.legend(loc="outside lower center", ncols=2, frameon=False)
    return fig


def limit_gains(ax: Axes, table) -> None:
    """What relaxing each limit buys: predicted and verified gains side by side (cm).

    Parameters
    ----------
    ax : matplotlib Axes
    table : pandas.DataFrame
        :func:`vaultlib.optimize.limiting_constraints` (``constraint``, ``predicted_gain_cm``
        and, if verified, ``verified_gain_cm`` and ``active_set_changed``): one pair of
        horizontal bars a limit, the largest at the top, its name written above them; a
        limit whose active set changed when relaxed is hatched. The key goes below the axes
        (the figure needs constrained layout).
    """
    y = np.arange(len(table))[::-1]
    h = 0.28
    ax.barh(y + h / 2, table["predicted_gain_cm"], h, color="0.7")
    handles = [Patch(color="0.7", label="predicted (multiplier)")]
    if "verified_gain_cm" in table:
        changed = table["active_set_changed"].to_numpy(bool)
        bars = ax.barh(y - h / 2, table["verified_gain_cm"], h, color="C0")
        for bar, c in zip(bars, changed, strict=True):
            if c:
                bar.set_hatch("//")
        handles.append(Patch(color="C0", label="verified (re-optimized)"))
        if changed.any():
            handles.append(Patch(facecolor="C0", hatch="//", label="verified, active set changed"))
    # each limit named above its bars, across the axes: long names need no margin, so the
    # figure keeps its bars wide at any width (a phone's too)
    for yk, c, t in zip(y, table["constraint"], table["table"], strict=True):
        ax.annotate(f"{c}\n({t})", (0, yk + h + 0.04), xycoords=("axes fraction", "data"),
                    va="bottom", ha="left", fontsize=SMALL_PT, annotation_clip=False)  # fmt: skip
    ax.set_yticks([])
    ax.set_ylim(-0.5, len(table) - 0.02)
    step = table.attrs.get("step")
    size = f"a {100 * step:g} % relaxation" if step else "the relaxation"
    ax.set_xlabel(f"gain for {size} (cm of height plus distance)")
    ax.axvline(0, color="k", lw=0.6)
    ax.figure.legend(handles=handles, fontsize=SMALL_PT, loc="outside lower center", ncols=2,
                     frameon=False)  # fmt: skip
