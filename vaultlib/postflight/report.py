"""Checks of a sequential postflight: exact replay, side-by-side report, Table IV.8's extrema.

The sequential reconstruction of :mod:`vaultlib.postflight.sequential` (the thesis's 9
Complex optimizations) only approximates the laws of mechanics. :func:`replay_exact` drives
the exact free flight of :mod:`vaultlib.postflight` with its joint angles, :func:`flight_report`
puts the two side by side (somersaults counted on the trunk), :func:`derived_bounds` builds
Table IV.8-style bounds from one's own trials and :func:`table_iv8_comparison` prints Table
IV.8 beside the extrema of other postflights.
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

__all__ = ["replay_exact", "flight_report", "derived_bounds", "table_iv8_comparison"]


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

    ``landing_cm_height`` defaults to Table IV.6's (1.184 m). Rows: trunk somersaults
    (:func:`vaultlib.postflight.trunk_turns`: target, sequential, exact), landing CM height
    (thesis, sequential, exact), maximum CM error from the projectile path (m), angular
    momentum (target and each method's min and max), and whether the sequential states stay
    inside the bounds.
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
    pairs = []
    for i, tr in enumerate(trials):
        rows = tr.postflight
        q = joints_to_q(tr.joints[rows])
        if len(q) < 3:
            raise ValueError(f"trials[{i}] ({tr.name!r}): postflight has {len(q)} frames, need 3")
        pairs.append((q, np.gradient(q, tr.time[rows], axis=0)))
    return _mean_extrema(pairs, "trials")


def _mean_extrema(pairs, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Mean over (q, qdot) pairs of each pair's minimum and maximum, rows position, velocity."""
    mins, maxs = [], []
    for i, pair in enumerate(pairs):
        try:
            q, qd = (np.asarray(a, dtype=float) for a in pair)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name}[{i}]: expected a (q, qdot) pair of (n, 7) arrays") from exc
        if q.ndim != 2 or q.shape[1] != 7 or qd.shape != q.shape or len(q) < 2:
            raise ValueError(f"{name}[{i}]: q, qdot must share a shape (n >= 2, 7), got "
                             f"{q.shape}, {qd.shape}")  # fmt: skip
        mins.append(np.stack([q.min(0), qd.min(0)]))
        maxs.append(np.stack([q.max(0), qd.max(0)]))
    if not mins:
        raise ValueError(f"{name}: need at least one (q, qdot) pair")
    return np.mean(mins, axis=0), np.mean(maxs, axis=0)


def table_iv8_comparison(sources) -> pd.DataFrame:
    """Table IV.8 (the thesis's postflight extrema) beside the same extrema of other flights.

    Parameters
    ----------
    sources : mapping of str to sequence of (q, qdot)
        Name (a column label, e.g. "synthetic truth", "simulation") -> postflights, each a
        pair of arrays of shape (n, 7): coordinates (m, rad) and rates (m/s, rad/s) from
        take-off to landing. With several postflights the extremes are averaged over them,
        as the thesis built Table IV.8 from its three trials.

    Returns
    -------
    pandas.DataFrame
        Index (kind, coordinate, unit) as Table IV.8: position and velocity of x1..x7;
        columns (source, "min" | "max"), Table IV.8's first (``("Table IV.8", "min")``, ...).
        x1, x2 depend on where the film's origin is, x3 on the forearm's angle at take-off
        (and counts the forearm's rotation, not the body's).
    """
    iv8 = thesis.table("IV.8")
    rows = pd.MultiIndex.from_product([("position", "velocity"), thesis.COORDINATES])
    units = iv8.loc[rows, "unit"].to_numpy()
    index = pd.MultiIndex.from_arrays(
        [rows.get_level_values(0), rows.get_level_values(1), units],
        names=["kind", "coordinate", "unit"],
    )
    cols = {("Table IV.8", k): iv8.loc[rows, k].to_numpy(float) for k in ("min", "max")}
    for name, pairs in dict(sources).items():
        lo, hi = _mean_extrema(list(pairs), f"sources[{name!r}]")
        cols[(str(name), "min")], cols[(str(name), "max")] = lo.ravel(), hi.ravel()
    return pd.DataFrame(cols, index=index)
