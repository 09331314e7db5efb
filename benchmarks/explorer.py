"""Redraw time of the live cut-off explorer against re-creating the figure on every change.

Builds :func:`vaultlib.views.explore.explorer` on the trials of ``vaultlib.film.load_trials()``
(with
their truth from ``data_dir()/truth`` when present), moves the cut-off slider 50 times and
prints the median redraw time, the same for a baseline that draws a new matplotlib figure and
saves it as PNG on every change (what a naive ``interact`` callback does), their ratio, and
whether the 50 ms target of the issue is met. The default (synthetic) trials ship with the
repository; ``VAULTBOOK_DATA`` points the benchmark at other trials.
Run: ``.venv/bin/python benchmarks/explorer.py``. No display is needed (Agg).
"""

from __future__ import annotations

import io
import time

import numpy as np

from vaultlib import film
from vaultlib.views import explore

CHANGES = 50
TARGET_MS = 50.0


def load() -> tuple[list, dict, str]:
    """The trials of the data directory and their truth (empty for film without truth)."""
    trials, truths = film.load_trials(), film.load_truths()
    names = ", ".join(t.name for t in trials)
    return trials, truths, f"trials {names} from {film.data_dir()} ({len(truths)} with truth)"


def baseline_redraw(data: explore.ExplorerData, trial, coordinate, derivative, cutoff) -> bytes:
    """A new figure per change: plot raw, smoothed, truth, save as PNG."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    c = data.curves(trial, coordinate, derivative, cutoff)
    fig = Figure(figsize=(8, 4), dpi=80)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.plot(c.time, c.raw, ".", color="0.55", ms=3, label="raw")
    ax.plot(c.time, c.smoothed, "-", label="smoothed")
    if c.truth is not None:
        ax.plot(c.time, c.truth, "--", label="truth")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(explore.axis_label(coordinate, derivative))
    ax.set_title(f"{c.sign_changes} sign changes")
    ax.legend()
    out = io.BytesIO()
    fig.savefig(out, format="png")
    return out.getvalue()


def main() -> None:
    trials, truths, source = load()
    print(source)
    data = explore.ExplorerData(trials, truths)
    box = explore.explorer(data, coordinate="x2", derivative="velocity")
    slider, image = box.children[1], box.children[2]
    cutoffs = np.resize(np.arange(2.0, 15.5, 0.5)[::-1], CHANGES)  # every change is a new value
    live, base = [], []
    for f in cutoffs:
        before = bytes(image.value)
        t0 = time.perf_counter()
        slider.value = float(f)
        live.append(time.perf_counter() - t0)
        assert bytes(image.value) != before, "the slider change did not redraw"
    for f in cutoffs:
        t0 = time.perf_counter()
        baseline_redraw(data, data.names[0], "x2", "velocity", float(f))
        base.append(time.perf_counter() - t0)
    live_ms, base_ms = 1e3 * np.median(live), 1e3 * np.median(base)
    print(f"live explorer, {CHANGES} slider changes: median redraw {live_ms:.1f} ms "
          f"(max {1e3 * max(live):.1f} ms)")  # fmt: skip
    print(f"baseline (new figure + savefig per change): median {base_ms:.1f} ms")
    print(f"speed-up: baseline / live = {base_ms / live_ms:.1f}x")
    verdict = "met" if live_ms <= TARGET_MS else "NOT met"
    print(f"target median <= {TARGET_MS:.0f} ms: {verdict}")


if __name__ == "__main__":
    main()
