"""The frame grid of an export: frame numbers of its rows, missing frames, the gap report.

A tool's rows carry frame numbers (DLTdv, DeepLabCut, Kinovea's frames) or times (Kinovea,
Tracker). :func:`frame_numbers` puts times on the grid of the frame rate, :func:`regular` lays
the rows out on consecutive frames first..last (missing frames as NaN rows) and
:func:`gap_report` lists, joint by joint, the frames without a position. Frame numbers are
checked against :mod:`vaultlib.film.limits` before any grid is allocated, so a corrupt frame
or time column (0 then 5e7) is refused at its row instead of costing gigabytes.
"""

from __future__ import annotations

import numpy as np

from vaultlib.film import limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.formats import Tracks
from vaultlib.segments import JOINT_NAMES

GRID_TOLERANCE = 0.25  # frames: how far a row's time * fps may lie from a whole frame number

__all__ = ["GRID_TOLERANCE", "beyond_frames", "frame_numbers", "regular", "gap_report", "ranges"]


def beyond_frames(scaled) -> int | None:
    """Index of the first frame number (times ``fps``) that is not finite or lies beyond
    :data:`~vaultlib.film.limits.MAX_FRAME_NUMBER`, or None: the readers' bound before a grid."""
    bad = np.flatnonzero(~(np.abs(np.asarray(scaled, dtype=float)) <= limits.MAX_FRAME_NUMBER))
    return int(bad[0]) if bad.size else None


def frame_numbers(tracks: Tracks, fps: float) -> np.ndarray:
    """Frame numbers (n,) of the rows: the file's, or its times (s) times ``fps``, rounded.

    Raises TrialFormatError, naming the row, for a time that is not finite, lies beyond
    :data:`~vaultlib.film.limits.MAX_FRAME_NUMBER` frames, or is off the frame grid by more
    than :data:`GRID_TOLERANCE` frames.
    """
    if tracks.frames is not None:
        return np.asarray(tracks.frames)
    scaled = np.asarray(tracks.time, dtype=float) * fps
    if (i := beyond_frames(scaled)) is not None:
        raise TrialFormatError(
            f"{tracks.source}: row {i + 1}: time {tracks.time[i]:g} s is frame {scaled[i]:g} at "
            f"fps = {fps:g}, beyond +-{limits.MAX_FRAME_NUMBER:g}: the time column is corrupt "
            "or in another unit (--time-unit)"
        )
    frames = np.round(scaled).astype(np.int64)
    off = np.flatnonzero(np.abs(scaled - frames) > GRID_TOLERANCE)
    if off.size:
        raise TrialFormatError(
            f"{tracks.source}: row {off[0] + 1}: time {tracks.time[off[0]]:g} s is not on the "
            f"frame grid of fps = {fps:g}; check fps or the time unit"
        )
    return frames


def regular(tracks: Tracks, frames: np.ndarray, xy: np.ndarray):
    """Consecutive frames first..last, missing frames as NaN rows: (frames (m,), xy (m, 6, 2)).

    The rows must go forward (a repeated or earlier frame is refused, naming the row), and the
    grid is allocated only after :func:`vaultlib.film.limits.check_frame_span`.
    """
    if len(frames) == 0:
        raise TrialFormatError(f"{tracks.source}: no data rows")
    step = np.diff(frames)
    if (step <= 0).any():
        i = int(np.flatnonzero(step <= 0)[0]) + 1
        raise TrialFormatError(
            f"{tracks.source}: row {i + 1}: frame {frames[i]} repeats or goes back after frame "
            f"{frames[i - 1]}; rows are never reordered or dropped"
        )
    limits.check_frame_span(frames, source=tracks.source)
    full = np.arange(frames[0], frames[-1] + 1, dtype=np.int64)
    out = np.full((len(full), 6, 2), np.nan)
    out[frames - frames[0]] = xy
    return full, out


def ranges(frames) -> str:
    """``"3-5, 9"`` for frames 3, 4, 5, 9."""
    frames = list(frames)
    parts, start = [], frames[0]
    for a, b in zip(frames, frames[1:] + [None], strict=True):
        if b != a + 1:
            parts.append(f"{start}" if start == a else f"{start}-{a}")
            start = b
    return ", ".join(parts)


def gap_report(raw, frames, mapping, tracks: Tracks) -> list[str]:
    """One line a joint with missing frames: ``"knee ('Body/Knee'): frames 57-58"``."""
    lines = []
    for k, joint in enumerate(JOINT_NAMES):
        gap = np.isnan(raw[:, k]).any(axis=1)
        if gap.any():
            low = tracks.low_confidence.get(mapping[joint])
            why = " (some for a low likelihood)" if low else ""
            lines.append(f"{joint} ({mapping[joint]!r}): frames {ranges(frames[gap])}{why}")
    return lines
