"""Checks of a sequential postflight: exact replay, side-by-side report, bounds from trials.

The sequential reconstruction of :mod:`vaultlib.postflight.sequential` (the thesis's 9
Complex optimizations) only approximates the laws of mechanics. :func:`replay_exact` drives
the exact free flight of :mod:`vaultlib.postflight` with its joint angles, :func:`flight_report`
puts the two side by side, and :func:`derived_bounds` builds Table IV.8-style bounds from one's
own trials.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline

from vaultlib import thesis
from vaultlib.kinematics import angular_momentum, center_of_mass, joints_to_q
from vaultlib.postflight.exact import FlightResult, exact_flight
from vaultlib.postflight.sequential import SequentialResult
from vaultlib.segments import BodyModel

__all__ = ["replay_exact", "flight_report", "derived_bounds"]


def replay_exact(seq: SequentialResult, body: BodyModel, *, n_points: int = 201) -> FlightResult:
    """The exact free flight driven by the sequential solution's joint angles x4..x7.

    x4..x7 are interpolated through the N+1 states by cubic splines whose slope at take-off
    is the take-off rates; x3 and the wrist then follow from the laws of mechanics, from the
    take-off state (:func:`vaultlib.postflight.exact_flight`). Comparing x3 with the
    sequential solution's shows whether its body orientation is one mechanics allows.
    """
    spline = CubicSpline(seq.t, seq.q[:, 3:], bc_type=((1, seq.qdot[0, 3:]), "not-a-knot"))
    t = np.linspace(seq.t[0], seq.t[-1], int(n_points))
    return exact_flight(seq.q[0], seq.qdot[0], (spline(t), spline(t, 1)), t, body)


def flight_report(
    seq: SequentialResult,
    exact: FlightResult,
    body: BodyModel,
    *,
    target_turns: float = 1.5,
    landing_cm_height: float | None = None,
) -> pd.Series:
    """Sequential reconstruction versus exact flight, one number a row.

    ``landing_cm_height`` defaults to Table IV.6's (1.184 m). Rows: turns (target,
    sequential, exact), landing CM height (thesis, sequential, exact), maximum CM error from
    the projectile path (m), angular momentum (target and each method's min and max), and
    whether the sequential states stay inside the bounds.
    """
    if landing_cm_height is None:
        landing_cm_height = float(thesis.table("IV.6").loc["landing_cm_height", "value"])
    h_exact = angular_momentum(exact.q, exact.qdot, body)
    cm_err_exact = np.linalg.norm(center_of_mass(exact.q, body) - exact.cm, axis=1).max()
    c = seq.checks
    return pd.Series({
        "turns_target": float(target_turns),
        "turns_sequential": c["turns"],
        "turns_exact": exact.turns,
        "landing_cm_height_thesis": float(landing_cm_height),
        "landing_cm_height_sequential": float(seq.cm[-1, 1]),
        "landing_cm_height_exact": exact.landing_cm_height,
        "max_cm_error_sequential": c["max_cm_error"],
        "max_cm_error_exact": float(cm_err_exact),
        "H_target": c["h_target"],
        "H_min_sequential": float(seq.H.min()),
        "H_max_sequential": float(seq.H.max()),
        "H_min_exact": float(h_exact.min()),
        "H_max_exact": float(h_exact.max()),
        "inside_bounds_sequential": bool(c["inside_positions"].all()
                                         and c["inside_velocities"].all()),
    }, dtype=object)  # fmt: skip


def derived_bounds(trials) -> tuple[np.ndarray, np.ndarray]:
    """Table IV.8-style bounds from trials' postflight phases.

    Parameters
    ----------
    trials : sequence of :class:`vaultlib.film.Trial`
        Smoothed trials (raw film makes the velocities noisy); each postflight needs >= 3
        frames.

    Returns
    -------
    lower, upper : ndarray, shape (2, 7)
        Rows positions and velocities: the mean over trials of each trial's minimum and
        maximum of q and qdot (central differences, ``numpy.gradient``) over its postflight,
        as the thesis built Table IV.8.
    """
    trials = list(trials)
    if not trials:
        raise ValueError("trials: need at least one trial")
    mins, maxs = [], []
    for i, tr in enumerate(trials):
        rows = tr.postflight
        q = joints_to_q(tr.joints[rows])
        if len(q) < 3:
            raise ValueError(f"trials[{i}] ({tr.name!r}): postflight has {len(q)} frames, need 3")
        qd = np.gradient(q, tr.time[rows], axis=0)
        mins.append(np.stack([q.min(0), qd.min(0)]))
        maxs.append(np.stack([q.max(0), qd.max(0)]))
    return np.mean(mins, axis=0), np.mean(maxs, axis=0)
