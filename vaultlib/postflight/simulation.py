"""Displaying the simulated optimum beside a trial: the tuck, the push-off observations, frames.

The pieces of Chapter 5 that are more than plotting: a tuck taken from a trial's postflight and
scaled until the optimum's exact free flight (:func:`vaultlib.postflight.exact_flight`) turns
the trunk the somersaults of the vault (:mod:`vaultlib.postflight.tuck`, re-exported here for
the chapter) and opens to a stretched landing (:mod:`vaultlib.postflight.landing`); the thesis's
observations on Figures IV.7-IV.10 as a table of trial and simulated values; and the phase-by-
phase frames of the animation (:func:`resample_phases`).

Conventions are those of :mod:`vaultlib.kinematics` (x5 = 0 with the arms overhead, x6 > 0 hip
flexion) and :mod:`vaultlib.postflight` (turns positive forward, counted on the trunk).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from vaultlib.postflight.landing import (
    Landing,
    LandingMeasures,
    landing_measures,
    mat_ankle_height,
    stretched_landing,
)
from vaultlib.postflight.tuck import (
    AIMS,
    TrialTuck,
    TuckSolution,
    TurnsOutOfReach,
    tuck_depth_for_turns,
    tuck_flight,
    tuck_for_somersaults,
    tuck_from_trial,
)

__all__ = [
    "TrialTuck", "tuck_from_trial", "tuck_flight", "tuck_depth_for_turns", "TurnsOutOfReach",
    "TuckSolution", "tuck_for_somersaults", "AIMS", "OBSERVATIONS", "pushoff_metrics",
    "pushoff_observations", "animation_frames", "resample", "resample_phases", "Landing",
    "LandingMeasures", "landing_measures", "mat_ankle_height", "stretched_landing",
]  # fmt: skip


# The thesis's observations on Figures IV.7-IV.10: (metric, the simulation's value is ...
# than the trial's).
OBSERVATIONS = {
    "greater shoulder extension in the simulation": ("largest x5 (shoulder extension)", ">"),
    "more shoulder flexion at take-off in the trial": ("x5 at take-off", ">"),
    "slower peak shoulder flexion in the simulation": ("fastest shoulder flexion (rad/s)", "<"),
    "peak shoulder flexion earlier in the simulation": ("time of fastest shoulder flexion", "<"),
    "maximum hip extension earlier in the simulation": ("time of maximum hip extension", "<"),
    "maximum hip extension larger in the simulation": ("smallest x6 (hip extension)", "<"),
    "hips more flexed at take-off in the simulation": ("x6 at take-off", ">"),
    "larger hip velocity at take-off in the simulation": ("hip velocity at take-off", ">"),
    "lower take-off CM height in the simulation": ("take-off CM height (m)", "<"),
}


def pushoff_metrics(u, q, qdot, *, takeoff_cm_height: float) -> pd.Series:
    """Shoulder (x5) and hip (x6) extremes of a push-off, as named in :data:`OBSERVATIONS`.

    Parameters
    ----------
    u : array_like, shape (n,)
        Normalized push-off time, 0 at hand contact, 1 at take-off.
    q, qdot : array_like, shape (n, 7)
        Generalized coordinates (m, rad) and rates (m/s, rad/s) at ``u``.
    takeoff_cm_height : float, keyword-only
        CM height at take-off (m), HCMTO.

    Returns
    -------
    pandas.Series
        Angles (rad), velocities (rad/s; shoulder flexion speed positive), times (normalized)
        and the take-off CM height (m). An extreme reached on several frames takes the first.
    """
    u, q, qd = (np.asarray(a, dtype=float) for a in (u, q, qdot))
    if u.ndim != 1 or len(u) < 2:
        raise ValueError(f"u: expected shape (n >= 2,), got {u.shape}")
    for name, a in (("q", q), ("qdot", qd)):
        if a.shape != (len(u), 7) or not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: expected finite shape ({len(u)}, 7), got {a.shape}")
    i_sh, i_flex, i_hip = np.argmax(q[:, 4]), np.argmin(qd[:, 4]), np.argmin(q[:, 5])
    return pd.Series({
        "largest x5 (shoulder extension)": q[i_sh, 4],
        "x5 at take-off": q[-1, 4],
        "fastest shoulder flexion (rad/s)": -qd[i_flex, 4],
        "time of fastest shoulder flexion": u[i_flex],
        "time of maximum hip extension": u[i_hip],
        "smallest x6 (hip extension)": q[i_hip, 5],
        "x6 at take-off": q[-1, 5],
        "hip velocity at take-off": qd[-1, 5],
        "take-off CM height (m)": float(takeoff_cm_height),
    })  # fmt: skip


def pushoff_observations(trial: pd.Series, simulated: pd.Series) -> pd.DataFrame:
    """The thesis's observations checked: trial and simulated values and whether each holds.

    Parameters
    ----------
    trial, simulated : pandas.Series
        :func:`pushoff_metrics` of the trial and of the simulated optimum.

    Returns
    -------
    pandas.DataFrame
        One row per observation of :data:`OBSERVATIONS`; columns ``trial``, ``simulated``
        (float) and ``holds here`` (bool: simulated > trial for ">", < for "<").
    """
    metrics = [m for m, _ in OBSERVATIONS.values()]
    for name, s in (("trial", trial), ("simulated", simulated)):
        missing = [m for m in metrics if m not in s.index]
        if missing:
            raise ValueError(f"{name}: missing metrics {missing}")
    out = pd.DataFrame(
        {"trial": trial[metrics].to_numpy(float), "simulated": simulated[metrics].to_numpy(float)},
        index=list(OBSERVATIONS),
    )
    larger = np.array([r == ">" for _, r in OBSERVATIONS.values()])
    out["holds here"] = np.where(
        larger, out["simulated"] > out["trial"], out["simulated"] < out["trial"]
    )
    return out


def animation_frames(
    trial_joints, trial_cm, opt_joints, opt_cm, *, events: tuple[int, int, int], n_push: int,
    counts: tuple[int, int, int] = (10, 16, 34),
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Frames of the trial and the optimum, in step phase by phase (pre-, push-off, postflight).

    Parameters
    ----------
    trial_joints : array_like, shape (m, 6, 2)
        The trial's joint positions (m) over the whole film; ``trial_cm`` (m, 2) its CM (m).
    opt_joints : array_like, shape (k, 6, 2)
        The optimum from hand contact: push-off frames ``[:n_push]`` (the last one at
        take-off), then the postflight; ``opt_cm`` (k, 2) its CM (m).
    events : (int, int, int), keyword-only
        The trial's hand-contact, take-off and landing frames.
    n_push : int, keyword-only
        Number of push-off frames of the optimum, including take-off.
    counts : (int, int, int), keyword-only
        Frames in the preflight, the push-off and the postflight.

    Returns
    -------
    frames_a, frames_b : ndarray, shape (sum(counts), 6, 2)
        Trial and optimum joint positions (m).
    cm_a, cm_b : ndarray, shape (sum(counts), 2)
        Their CM (m).

    Notes
    -----
    The optimum's preflight is the trial's (the thesis optimized only the push-off), moved
    so that its hands at contact are the optimum's.
    """
    hc, to, ld = (int(e) for e in events)
    tj, oj = np.asarray(trial_joints, dtype=float), np.asarray(opt_joints, dtype=float)
    tc, oc = np.asarray(trial_cm, dtype=float), np.asarray(opt_cm, dtype=float)
    if not 0 < hc < to < ld < len(tj) or len(tc) != len(tj):
        raise ValueError(f"events: need 0 < hc < to < ld < {len(tj)} frames, got {events}")
    if not 1 < n_push < len(oj) or len(oc) != len(oj):
        raise ValueError(f"n_push: need 1 < n_push < {len(oj)} optimum frames, got {n_push}")
    grip = oj[0, 0] - tj[hc, 0]  # wrist offset, applied to the trial's preflight

    def both(tv: np.ndarray, ov: np.ndarray) -> list[np.ndarray]:
        trial = [tv[:hc], tv[hc:to], tv[to : ld + 1]]
        opt = [tv[:hc] + grip, ov[: n_push - 1], ov[n_push - 1 :]]
        return [resample_phases(p, list(counts)) for p in (trial, opt)]

    (frames_a, frames_b), (cm_a, cm_b) = both(tj, oj), both(tc, oc)
    return frames_a, frames_b, cm_a, cm_b


def resample(sequence, n: int) -> np.ndarray:
    """``n`` frames of a sequence, equally spaced in normalized time (nearest frame, no blend).

    Parameters
    ----------
    sequence : array_like, shape (m, ...)
        Frames along axis 0 (e.g. joint positions (m, 6, 2) in m), m >= 1.
    n : int
        Number of frames wanted, n >= 1; the first and last frames are always kept.

    Returns
    -------
    ndarray, shape (n, ...)
        A copy. Nearest frames, not interpolation: interpolating joint positions would shorten
        the segments of a rotating body.

    Examples
    --------
    >>> resample(np.arange(11), 3).tolist()
    [0, 5, 10]
    """
    a = np.asarray(sequence)
    if a.ndim == 0 or len(a) == 0:
        raise ValueError("sequence: need at least one frame along axis 0")
    if int(n) != n or n < 1:
        raise ValueError(f"n: need a positive integer number of frames, got {n!r}")
    idx = np.rint(np.linspace(0, len(a) - 1, int(n))).astype(int)
    return a[idx].copy()


def resample_phases(phases, counts) -> np.ndarray:
    """Resample each phase of a motion to its own frame count and join them.

    Two motions resampled with the same ``counts`` are in step phase by phase (preflight,
    push-off, postflight), each phase in its own normalized time.

    Parameters
    ----------
    phases : sequence of array_like, each shape (m_i, ...)
        Consecutive phases, frames along axis 0.
    counts : sequence of int
        Frames wanted in each phase (same length as ``phases``).

    Returns
    -------
    ndarray, shape (sum(counts), ...)

    Examples
    --------
    >>> resample_phases([np.arange(5), np.arange(10, 20)], [2, 3]).tolist()
    [0, 4, 10, 14, 19]
    """
    phases, counts = list(phases), list(counts)
    if len(phases) != len(counts) or not phases:
        raise ValueError(f"counts: need one count a phase ({len(phases)}), got {len(counts)}")
    return np.concatenate([resample(p, n) for p, n in zip(phases, counts, strict=True)])
