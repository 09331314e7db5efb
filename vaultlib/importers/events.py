"""Suggested events (hand contact, take-off, landing) from the kinematics; the frame-rate check.

The suggestions are for the user to confirm on a plot
(:func:`vaultlib.views.plotting.plot_events`), never silently trusted: a film's events are the
user's call, and can always be given as frame numbers.

* Hand contact: the first frame of the first run of frames in which the wrist speed falls
  below ``speed_threshold`` (the hands are on the horse, the wrist stops).
* Take-off: the first frame of free flight after the hand contact, free flight meaning a CM
  acceleration close to (0, -g); it must start before the wrist speed has risen again above
  the threshold for long (``wrist_leaves`` in the evidence). The wrist speed alone rises only
  gradually after take-off (the wrist starts from rest), the CM acceleration changes at once.
* Landing: the first frame whose CM (and the next frame's) lies off the free-fall parabola
  fitted to the flight so far by more than ``position_tolerance``: the end of free flight.
  Every row's fit comes from running sums, so the search is linear in the number of frames.

Whether given or suggested, the events are then checked as the loader checks them: the
postflight must be a free flight (:mod:`vaultlib.film.plausibility`).
"""

from __future__ import annotations

import numpy as np

from vaultlib import kinematics
from vaultlib.constants import G
from vaultlib.film import checks
from vaultlib.segments import BodyModel
from vaultlib.smoothing import butterworth, central_difference

# plausible frame rates (frames/s): from 10 (24 fps film and 25 fps PAL video pass) to high-speed
FPS_RANGE = (10.0, 10000.0)
SPEED_THRESHOLD = 1.0  # wrist speed (m/s) below which the hands are taken to be on the horse
ACCEL_TOLERANCE = 0.5 * G  # |a_cm - (0, -g)| (m/s^2) accepted as free flight (filtered)
POSITION_TOLERANCE = 0.03  # CM off its free-fall parabola (m) that marks the landing

__all__ = ["suggest_events", "check_frame_rate", "FPS_RANGE"]


def check_frame_rate(fps: float, *, source: str = "trial") -> float:
    """Refuse a frame rate outside :data:`FPS_RANGE` (a typo, or frames/s confused with s)."""
    fps = checks.check_positive_number(fps, source=source, key="fps", unit="frames/s")
    lo, hi = FPS_RANGE
    if not lo <= fps <= hi:
        raise checks.TrialFormatError(
            f"{source}: fps = {fps:g} frames/s is implausible for a film of a vault (expected "
            f"{lo:g} to {hi:g}); check the frame rate or the time column's unit"
        )
    return fps


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(start, stop) of each run of True in a boolean array (stop exclusive)."""
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def _kinematics(joints, fps: float, body: BodyModel, cutoff: float | None):
    """Filtered joints, forward-difference wrist speed (n,), CM (n, 2) and its acceleration."""
    j = np.asarray(joints, dtype=float)
    n = len(j)
    flat = j.reshape(n, 12)
    if cutoff is not None:
        if n <= 12:
            raise ValueError(f"need more than 12 frames to filter, got {n}")
        flat = butterworth(flat, fps, min(cutoff, 0.45 * fps))
    j = flat.reshape(n, 6, 2)
    step = np.linalg.norm(np.diff(j[:, 0], axis=0), axis=1) * fps
    wrist_speed = np.r_[step, step[-1:]]  # row i: from frame i to frame i + 1
    cm = kinematics.center_of_mass(kinematics.joints_to_q(j), body)
    cm_acc = central_difference(cm, 1.0 / fps, order=2)
    return j, wrist_speed, cm, cm_acc


def _merge(runs: list[tuple[int, int]], gap: int) -> list[tuple[int, int]]:
    """Join runs separated by at most ``gap`` rows (noise spikes in a flight)."""
    out: list[list[int]] = []
    for a, b in runs:
        if out and a - out[-1][1] <= gap:
            out[-1][1] = b
        else:
            out.append([a, b])
    return [(a, b) for a, b in out]


def _end_of_flight(cm: np.ndarray, start: int, fps: float, tolerance: float) -> int | None:
    """First row after ``start`` (and the one after it) off the free-fall parabola through
    rows start..row-1 by more than ``tolerance`` (m); None if the film ends first.

    The parabola through rows start..row-1 is the least-squares fit of c + v t - g t^2 / 2
    (c, v free, g fixed). Its normal equations need only running sums of the CM and of time
    times the CM, so every row's fit comes from cumulative sums: linear in the number of
    frames, where refitting each window was quadratic. Positions are taken relative to row
    ``start`` and time from it, so the sums stay small (no cancellation).
    """
    n = len(cm)
    rows = np.arange(start + 4, n - 1)
    if rows.size == 0:
        return None
    tau = np.arange(n - start) / fps
    z = cm[start:] - cm[start]
    z[:, 1] += 0.5 * G * tau**2  # what is left once the known fall is taken out: c + v t
    sum_z = np.cumsum(z, axis=0)
    sum_tz = np.cumsum(tau[:, None] * z, axis=0)
    m = (rows - start).astype(float)[:, None]  # window size: rows start..row-1
    k = rows - start - 1  # last row of each window, relative to start
    sum_t = m * (m - 1) / (2 * fps)
    det = m * m * (m * m - 1) / (12 * fps**2)
    slope = (m * sum_tz[k] - sum_t * sum_z[k]) / det
    intercept = (sum_z[k] - slope * sum_t) / m
    off = []
    for ahead in (0, 1):
        pred = intercept + slope * ((m + ahead) / fps)
        off.append(np.linalg.norm(z[k + 1 + ahead] - pred, axis=1) > tolerance)
    found = np.flatnonzero(off[0] & off[1])
    return int(rows[found[0]]) if found.size else None


def suggest_events(
    time,
    joints,
    *,
    fps: float,
    body: BodyModel,
    cutoff: float | None = 6.0,
    speed_threshold: float = SPEED_THRESHOLD,
    accel_tolerance: float = ACCEL_TOLERANCE,
    position_tolerance: float = POSITION_TOLERANCE,
    min_frames: int = 3,
) -> dict:
    """Suggest hand contact, take-off and landing from the wrist speed and the CM acceleration.

    Parameters
    ----------
    time : array_like, shape (n,)
        Time of each frame (s).
    joints : array_like, shape (n, 6, 2)
        Wrist ... ankle positions (m), x forward, y up.
    fps : float, keyword-only
        Frame rate (frames/s).
    body : BodyModel, keyword-only
        Body model (only its mass fractions and lengths matter for the CM).
    cutoff : float or None, keyword-only
        Cut-off (Hz) of the dual-pass Butterworth applied before differentiating (6 Hz, as
        the thesis); None for noise-free data. Filtering blurs hand contact and take-off by a
        few frames: confirm on the plot. The landing is found on the unfiltered CM.
    speed_threshold : float, keyword-only
        Wrist speed (m/s) below which the hands are on the horse.
    accel_tolerance : float, keyword-only
        Largest distance (m/s^2) of the CM acceleration from (0, -g) accepted as free flight.
    position_tolerance : float, keyword-only
        Distance (m) of the unfiltered CM from the free-fall parabola fitted to the flight so
        far that marks the landing (two frames in a row); a few times the CM's digitizing noise.
    min_frames : int, keyword-only
        Fewest frames of a contact run and of a flight run.

    Returns
    -------
    dict
        ``hand_contact``, ``takeoff``, ``landing``: 0-based row indices; ``evidence``: a dict
        with ``wrist_speed`` (n,) m/s, ``cm_acceleration`` (n, 2) m/s^2, ``flight`` (n,) bool,
        the thresholds, ``ankle_lowest`` (row of the ankle's lowest point after take-off) and
        ``notes`` (list of str).

    Raises
    ------
    ValueError
        When no horse contact, no flight phase or no landing can be found (the message says
        what was looked for); give the events as frame numbers then.
    """
    time = np.asarray(time, dtype=float)
    j = np.asarray(joints, dtype=float)
    if j.ndim != 3 or j.shape[1:] != (6, 2) or len(time) != len(j):
        raise ValueError(f"need time (n,) and joints (n, 6, 2), got {time.shape}, {j.shape}")
    fps = check_frame_rate(fps)
    _, speed, _, acc = _kinematics(j, fps, body, cutoff)
    cm_raw = kinematics.center_of_mass(kinematics.joints_to_q(j), body)
    slow = speed < speed_threshold
    contact = [(a, b) for a, b in _runs(slow) if b - a >= min_frames and a > 0]
    if not contact:
        raise ValueError(
            f"no horse contact found: the wrist speed never stays below {speed_threshold:g} m/s "
            f"for {min_frames} frames after moving (minimum {speed.min():.2f} m/s); does the "
            "film include the hand contact? Give the events as frame numbers"
        )
    hand_contact, stop = contact[0]
    off = np.linalg.norm(acc - np.array([0.0, -G]), axis=1)
    flight = off < accel_tolerance
    window = max(min_frames, int(round(0.1 * fps)))
    runs = _merge(_runs(flight), 2)
    runs = [(a, b) for a, b in runs if b - a >= min_frames and a >= hand_contact + 2]
    after = [(a, b) for a, b in runs if a <= stop + window]
    if not after:
        raise ValueError(
            f"no flight phase after the horse contact (rows {hand_contact}-{stop - 1}): the CM "
            f"acceleration is never within {accel_tolerance:.2f} m/s^2 of (0, -g) for "
            f"{min_frames} frames; check the joint mapping and the units, or give the events"
        )
    takeoff = after[0][0] - 1  # the first centred window inside the flight is one row later
    landing = _end_of_flight(cm_raw, takeoff + 2, fps, position_tolerance)
    if landing is None:
        raise ValueError(
            "the film ends in flight: the landing is not filmed (the CM is still on its "
            "free-fall parabola at the last frames); give the landing frame or use a longer film"
        )
    notes = []
    pre = flight[:hand_contact]
    if pre.size and pre.mean() < 0.5:
        notes.append(
            f"only {pre.mean():.0%} of the preflight frames look ballistic: check the preflight"
        )
    ankle_lowest = takeoff + int(np.argmin(j[takeoff:, 5, 1]))
    evidence = dict(
        wrist_speed=speed,
        cm_acceleration=acc,
        cm=cm_raw,
        flight=flight,
        speed_threshold=speed_threshold,
        accel_tolerance=accel_tolerance,
        cutoff=cutoff,
        ankle_lowest=ankle_lowest,
        wrist_leaves=int(stop),
        time=time,
        notes=notes,
    )
    return {
        "hand_contact": int(hand_contact),
        "takeoff": int(takeoff),
        "landing": int(landing),
        "evidence": evidence,
    }
