"""Consistency checks on film data, shared by the trial reader and writer (``vaultlib.film``).

Every check raises :class:`TrialFormatError` (a ``ValueError``) whose message names the source
(file or in-memory trial) and the column, frame or key at fault. Nothing is repaired here: a
check either passes or refuses.
"""

from __future__ import annotations

import difflib

import numpy as np

from vaultlib.segments import JOINT_NAMES, SEGMENT_NAMES

FORMAT = "vaultbook-trial/1"  # the format version this module reads and writes
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "pixel": None}  # metres per unit (pixel: scale)
FROM_FILM = "from film"  # segment_lengths_m value: measure the lengths on the film
KEY_ORDER = (
    "format", "name", "data_file", "synthetic", "description", "fps", "units",
    "scale_m_per_unit", "origin", "y_down", "subject_mass_kg", "segment_lengths_m", "events",
    "horse", "truth",
)  # fmt: skip
EXTRA_KEYS = ("converted_from", "gaps_filled", "subject", "data_sha256")  # kept by the writer;
# subject: squad; data_sha256: the CSV's SHA-256, written by save_trial (vaultlib.film.pair)
OPTIONAL_KEYS = ("direction",)  # read when given, never written (saved trials are forward)
LOADER_KEYS = ("source",)  # added by load_trial, not written back by save_trial
EVENT_NAMES = ("hand_contact", "takeoff", "landing")
# 'direction': which way the gymnast runs along the file's x axis; "right-to-left" mirrors x
DIRECTIONS = ("left-to-right", "right-to-left")

MAX_COORDINATE_M = 20.0  # larger |x| or |y| (m) means the units are wrong: a vault spans ~10 m
# time steps may differ from 1/fps by this fraction frame by frame (times rounded in the file)
STEP_RTOL = 0.01
# the frame rate must match the time column's mean step to this fraction: over 1000 frames the
# last frame's time is then right to one frame
FPS_RTOL = 0.001
BODY_LENGTH_RANGE_M = (0.5, 3.0)  # plausible wrist-to-ankle chain length (m), summed segments


class TrialFormatError(ValueError):
    """Film data that the loader refuses; the message names the file and column/frame/key."""


class TrialFileNotFoundError(TrialFormatError, FileNotFoundError):
    """A file of a trial or an export that does not exist (both a TrialFormatError and a
    FileNotFoundError, so either ``except`` catches it)."""


def closest(name: str, choices, *, cutoff: float = 0.6) -> str:
    """A ``" (did you mean 'x'?)"`` hint for a misspelt name, or an empty string."""
    match = difflib.get_close_matches(str(name), list(choices), n=1, cutoff=cutoff)
    return f" (did you mean {match[0]!r}?)" if match else ""


def where(frames: np.ndarray, i: int, first_line: int | None) -> str:
    """Human-readable position of row ``i``: its frame and, for a file, its line number."""
    if first_line is None:
        return f"frame {int(frames[i])} (row {i})"
    return f"frame {int(frames[i])} (line {first_line + i})"


def joint_distances(joints) -> np.ndarray:
    """Segment lengths from joint positions, frame by frame.

    Parameters
    ----------
    joints : array_like, shape (n, 6, 2)
        Wrist, elbow, shoulder, hip, knee and ankle positions (m).

    Returns
    -------
    ndarray, shape (n, 5)
        Distance between consecutive joints (m), in the order of ``SEGMENT_NAMES``.
    """
    j = np.asarray(joints, dtype=float)
    step = np.diff(j, axis=1)
    return np.hypot(step[..., 0], step[..., 1])


def is_number(value) -> bool:
    """True for a finite int or float (not a bool, a string, or an int too large for a float)."""
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        return False
    try:
        return bool(np.isfinite(float(value)))
    except OverflowError:
        return False


def short(value, limit: int = 60) -> str:
    """``repr`` of a value from a file, cut to ``limit`` characters for a message."""
    text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}... ({len(text)} characters)"


def mean_segment_lengths(joints, takeoff: int, *, distances=None) -> np.ndarray:
    """Segment lengths (m), shape (5,), measured on the film: the mean joint distances over the
    preflight and contact rows (``0 .. takeoff - 1``), as ``"from film"`` means."""
    if distances is None:
        distances = joint_distances(np.asarray(joints)[:takeoff])
    else:
        distances = distances[:takeoff]
    return distances.mean(axis=0)


def check_positive_number(value, *, source: str, key: str, unit: str) -> float:
    """A finite number > 0 (not a bool or a string), else TrialFormatError naming ``key``."""
    if not is_number(value):
        raise TrialFormatError(f"{source}: {key!r} must be a number of {unit}, got {short(value)}")
    if value <= 0:
        raise TrialFormatError(f"{source}: {key!r} must be positive ({unit}), got {value!r}")
    return float(value)


def check_frames_and_time(
    frames: np.ndarray,
    time: np.ndarray,
    fps: float,
    *,
    source: str,
    first_line: int | None = None,
    rtol: float = STEP_RTOL,
    fps_rtol: float = FPS_RTOL,
) -> None:
    """Frames consecutive (step 1); time strictly increasing with step 1/fps within ``rtol``,
    and its mean step 1/fps within ``fps_rtol``."""
    if len(frames) == 0:
        raise TrialFormatError(f"{source}: no frames (no data rows)")
    for name, col in (("frame", frames), ("time", time)):
        step = np.diff(col)
        bad = np.flatnonzero(step <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            kind = "duplicate" if step[bad[0]] == 0 else "decreasing"
            now, before = col[i].item(), col[i - 1].item()
            raise TrialFormatError(
                f"{source}: column {name!r} is not strictly increasing: {kind} value {now!r} "
                f"at {where(frames, i, first_line)} after {before!r}; rows are never reordered "
                "or dropped by the loader"
            )
    gap = np.flatnonzero(np.diff(frames) != 1)
    if gap.size:
        i = int(gap[0]) + 1
        raise TrialFormatError(
            f"{source}: column 'frame' jumps from {int(frames[i - 1])} to {int(frames[i])} at "
            f"{where(frames, i, first_line)}: frames must be consecutive (no missing rows)"
        )
    dt = np.diff(time)
    off = np.flatnonzero(np.abs(dt * fps - 1.0) > rtol)
    if off.size:
        i = int(off[0]) + 1
        raise TrialFormatError(
            f"{source}: column 'time' steps by {dt[off[0]]:.6g} s at "
            f"{where(frames, i, first_line)}, but fps = {fps:g} needs {1.0 / fps:.6g} s "
            f"(tolerance {rtol:.0%}); check 'fps' or the time column"
        )
    if len(time) > 1:
        rate = (len(time) - 1) / float(time[-1] - time[0])
        if abs(rate / fps - 1.0) > fps_rtol:
            raise TrialFormatError(
                f"{source}: the time column runs at {rate:.6g} frames/s over frames "
                f"{int(frames[0])}..{int(frames[-1])}, but fps = {fps:g} (tolerance "
                f"{fps_rtol:.1%}); check 'fps' or the time column"
            )


def check_magnitude(
    joints: np.ndarray,
    frames: np.ndarray,
    *,
    source: str,
    units: str,
    first_line: int | None = None,
    distances: np.ndarray | None = None,
) -> None:
    """Refuse coordinates whose size says the units (or the pixel scale) are wrong.

    ``distances`` are the :func:`joint_distances` of ``joints`` when already computed."""
    if max(float(joints.max()), -float(joints.min())) > MAX_COORDINATE_M:
        size = np.abs(joints)
        i, k, a = np.unravel_index(int(np.argmax(size > MAX_COORDINATE_M)), size.shape)
        col = f"{JOINT_NAMES[k]}_{'xy'[a]}"
        hint = "looks like mm or cm" if units == "m" else "check 'units' and 'scale_m_per_unit'"
        raise TrialFormatError(
            f"{source}: column {col!r} is {joints[i, k, a]:.4g} m at "
            f"{where(frames, int(i), first_line)}, more than {MAX_COORDINATE_M:g} m from the "
            f"origin after converting from {units!r}: {hint}"
        )
    distances = joint_distances(joints) if distances is None else distances
    body = float(np.median(distances.sum(axis=1)))
    lo, hi = BODY_LENGTH_RANGE_M
    if not lo <= body <= hi:
        raise TrialFormatError(
            f"{source}: the wrist-to-ankle chain is {body:.4g} m long (median over frames) "
            f"after converting from {units!r}, outside [{lo:g}, {hi:g}] m: wrong 'units' or "
            "'scale_m_per_unit'?"
        )


def check_events(
    events: dict,
    frames: np.ndarray,
    *,
    source: str,
    min_phase_frames: int = 6,
) -> dict[str, int]:
    """Event frame numbers -> row indices, checking presence, order, range and phase lengths.

    Parameters
    ----------
    events : dict
        ``hand_contact``, ``takeoff``, ``landing`` -> values of the ``frame`` column (int).
    frames : ndarray, shape (n,)
        The frame column (consecutive integers).
    min_phase_frames : int, keyword-only
        Fewest frames allowed in each of preflight (rows before hand contact), contact
        (hand_contact..takeoff-1) and postflight (takeoff..landing inclusive).

    Returns
    -------
    dict
        Event name -> 0-based row index.
    """
    if not isinstance(events, dict):
        raise TrialFormatError(
            f"{source}: 'events' must be an object {EVENT_NAMES}, got {short(events)}"
        )
    for name in events:
        if name not in EVENT_NAMES:
            raise TrialFormatError(
                f"{source}: unknown event {short(name)}{closest(name, EVENT_NAMES)}; "
                f"expected {EVENT_NAMES}"
            )
    rows = {}
    for name in EVENT_NAMES:
        value = events.get(name)
        if value is None:
            raise TrialFormatError(f"{source}: event {name!r} is missing (a frame number)")
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise TrialFormatError(
                f"{source}: event {name!r} must be an integer frame number, got {short(value)}"
            )
        value = int(value)
        if not int(frames[0]) <= value <= int(frames[-1]):
            raise TrialFormatError(
                f"{source}: event {name!r} = frame {short(value)} is outside the data "
                f"(frames {int(frames[0])}..{int(frames[-1])})"
            )
        rows[name] = value - int(frames[0])
    hc, to, ld = (rows[k] for k in EVENT_NAMES)
    if not hc < to < ld:
        raise TrialFormatError(
            f"{source}: events out of order: hand_contact = {events['hand_contact']}, takeoff = "
            f"{events['takeoff']}, landing = {events['landing']}; need hand_contact < takeoff "
            "< landing"
        )
    lengths = {"preflight": hc, "contact": to - hc, "postflight": ld - to + 1}
    for phase, count in lengths.items():
        if count < min_phase_frames:
            raise TrialFormatError(
                f"{source}: phase {phase!r} has {count} frames, fewer than min_phase_frames = "
                f"{min_phase_frames} needed to filter and differentiate it; check 'events'"
            )
    return rows


def check_segments(
    joints: np.ndarray,
    frames: np.ndarray,
    *,
    source: str,
    rtol: float = 0.3,
    atol: float = 0.08,
    first_line: int | None = None,
    distances: np.ndarray | None = None,
) -> None:
    """Refuse segment lengths that jump: swapped or mislabelled joints.

    A frame is refused when a segment's length differs from that segment's median length by
    more than ``max(rtol * median, atol)`` (m): both the relative and the absolute tolerance
    must be exceeded, so a short segment's digitizing error is not mistaken for a swap.
    ``distances`` are the :func:`joint_distances` of ``joints`` when already computed.
    """
    lengths = joint_distances(joints) if distances is None else distances
    median = np.median(lengths, axis=0)
    off = lengths - median
    np.abs(off, out=off)
    bad = off > np.maximum(rtol * median, atol)
    del off
    if bad.any():
        i, s = np.argwhere(bad)[0]
        raise TrialFormatError(
            f"{source}: segment {SEGMENT_NAMES[s]!r} ({JOINT_NAMES[s]}-{JOINT_NAMES[s + 1]}) is "
            f"{lengths[i, s]:.3f} m long at {where(frames, int(i), first_line)}, but its "
            f"median over all frames is {median[s]:.3f} m (off in {np.count_nonzero(bad[:, s])} "
            f"of {len(lengths)} frames): joints swapped or mislabelled?"
        )
