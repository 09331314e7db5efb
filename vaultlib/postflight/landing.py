"""The simulated vault's landing: opened from the tuck to a stretched body before the mat.

The thesis asks for "a stretched body position prior to landing" and sets narrow bounds on
the final interval of its postflight for it (one ninth of the flight: nine sequential
intervals, :mod:`vaultlib.postflight.sequential`). :class:`Landing` says which stretched pose
(hips and knees straight, the arms as the gymnast lands them), how long before landing it is
reached, and how fast the joints may open (a quintic step of size d over a time D peaks at
1.875 d / D, so D follows from the joint-rate bounds of a Table IV.8); :func:`opening_window`
places the opening. :func:`mat_ankle_height` puts the mat where the landing height puts the
ankles of that stretched, upright body, and :func:`landing_measures` reads from a simulated
flight how close it comes (ankles above the mat, hip and knee flexion, trunk from upright) and
when it opens: the coach's "when to open".

Conventions are those of :mod:`vaultlib.kinematics` (x6 > 0 hip flexion, x7 < 0 knee
flexion; 0 is straight) and :mod:`vaultlib.postflight.somersault` (trunk angle from the
upright vertical).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vaultlib.kinematics import center_of_mass, q_to_joints
from vaultlib.postflight.somersault import trunk_from_upright_deg
from vaultlib.segments import BodyModel

__all__ = [
    "FINAL_INTERVAL", "STRETCHED_TOL_DEG", "MAT_TOL_M", "QUINTIC_PEAK", "Landing",
    "stretched_landing", "opening_window", "mat_ankle_height", "LandingMeasures",
    "landing_measures",
]  # fmt: skip

FINAL_INTERVAL = 1.0 / 9.0  # the thesis's last of nine postflight intervals (fraction of flight)
STRETCHED_TOL_DEG = 10.0  # a hip or knee within 10 deg of straight counts as stretched
MAT_TOL_M = 0.02  # ankles within 2 cm of the mat count as "at the mat"
QUINTIC_PEAK = 1.875  # peak of the quintic smoothstep's derivative (vaultlib.postflight.smoothstep)
_OPENING_STARTED = 0.10  # the hip has opened 10 % of the way from its deepest flexion to landing


@dataclass(frozen=True, eq=False)
class Landing:
    """How the simulated postflight lands (angles in rad, rates in rad/s).

    Attributes
    ----------
    pose : ndarray, shape (4,)
        x4..x7 at landing: the stretched body (x6 = x7 = 0) with the given arms.
    hold : float
        Fraction of the flight, before landing, through which the pose is held (in (0, 1)).
    rate_lo, rate_hi : ndarray, shape (4,)
        Most negative and most positive joint rates x4..x7 allowed while opening.
    """

    pose: np.ndarray
    hold: float
    rate_lo: np.ndarray
    rate_hi: np.ndarray


def stretched_landing(
    arms, *, rate_lo, rate_hi, hold: float = FINAL_INTERVAL
) -> Landing:  # fmt: skip
    """The stretched landing: hips and knees straight, the arms (x4, x5) given.

    Parameters
    ----------
    arms : array_like, shape (2,)
        Elbow and shoulder angles x4, x5 at landing (rad), e.g. the trial's own at landing.
    rate_lo, rate_hi : array_like, shape (4,), keyword-only
        Joint-rate bounds x4..x7 (rad/s) of the opening, ``rate_lo < 0 < rate_hi``, e.g. the
        velocity rows of Table IV.8 or of the trials' own postflights.
    hold : float, keyword-only
        Fraction of the flight held stretched before landing (default the thesis's final
        interval, 1/9).

    Returns
    -------
    Landing
    """
    arms = np.asarray(arms, dtype=float)
    lo, hi = (np.asarray(r, dtype=float) for r in (rate_lo, rate_hi))
    if arms.shape != (2,) or not np.all(np.isfinite(arms)):
        raise ValueError(f"arms: expected 2 finite angles x4, x5 (rad), got {arms!r}")
    for name, r in (("rate_lo", lo), ("rate_hi", hi)):
        if r.shape != (4,) or not np.all(np.isfinite(r)):
            raise ValueError(f"{name}: expected 4 finite joint rates (rad/s), got {r!r}")
    if not (np.all(lo < 0) and np.all(hi > 0)):
        raise ValueError(f"rate_lo, rate_hi: need rate_lo < 0 < rate_hi, got {lo}, {hi}")
    if not 0.0 < hold < 1.0:
        raise ValueError(f"hold: must lie in (0, 1) of the flight, got {hold!r}")
    return Landing(pose=np.r_[arms, 0.0, 0.0], hold=float(hold), rate_lo=lo, rate_hi=hi)


def opening_window(tuck_pose, landing: Landing, t_tucked: float, t_land: float, span: float):
    """Start and end (s) of the opening from ``tuck_pose`` to ``landing.pose``.

    The opening ends ``landing.hold * span`` before ``t_land`` and lasts as long as the
    joint-rate bounds need (each joint's step d over D peaks at 1.875 d / D); it never starts
    before the tuck is reached (``t_tucked``), in which case it is faster than the bounds.

    Returns
    -------
    (float, float)
        Start and end of the opening (s).
    """
    d = np.asarray(landing.pose, dtype=float) - np.asarray(tuck_pose, dtype=float)
    rate = np.where(d > 0, landing.rate_hi, -landing.rate_lo)
    duration = float(np.max(QUINTIC_PEAK * np.abs(d) / rate))
    end = float(t_land) - landing.hold * float(span)
    start = max(end - duration, float(t_tucked))
    if not start < end:
        raise ValueError(
            f"landing.hold: the stretched pose must be reached after the tuck ({t_tucked:.3f} s)"
            f" and before landing, but the opening would end at {end:.3f} s"
        )
    return start, end


def mat_ankle_height(pose, landing_cm_height: float, body: BodyModel) -> float:
    """Height (m) of the ankles of the upright body in ``pose`` whose CM is at the landing height.

    The film shows no mat; the mat is put where the landing height puts the feet of the
    stretched body held upright (trunk vertical, head up).

    Parameters
    ----------
    pose : array_like, shape (4,)
        x4..x7 (rad).
    landing_cm_height : float
        CM height at landing (m).
    body : BodyModel
    """
    pose = np.asarray(pose, dtype=float)
    # the trunk's angle theta_3 = x3 - x4 - x5 is 270 deg upright (trunk_from_upright_deg)
    q = np.r_[0.0, 0.0, 1.5 * np.pi + pose[0] + pose[1], pose][None]
    joints, cm = q_to_joints(q, body)[0], center_of_mass(q, body)[0]
    return float(landing_cm_height - (cm[1] - joints[5, 1]))


@dataclass(frozen=True)
class LandingMeasures:
    """How a simulated flight lands and when it opens (times in s after take-off).

    Attributes
    ----------
    ankle_above_mat : float
        The ankles' height above :func:`mat_ankle_height` at the end of the flight (m).
    hip_flexion_deg, knee_flexion_deg : float
        Hip and knee flexion at landing (deg, 0 straight, positive flexed).
    trunk_deg : float
        Trunk from the upright vertical at landing (deg).
    open_time : float
        When the hips start to open: the first time after their deepest flexion at which they
        have opened 10 % of the way to their landing angle (s).
    stretched_time : float
        From when hips and knees stay within :data:`STRETCHED_TOL_DEG` of straight (s); nan
        if they never do.
    open_cm_height : float
        CM height at ``open_time`` (m).
    stretched : bool
        Hips and knees within :data:`STRETCHED_TOL_DEG` of straight at landing.
    at_mat : bool
        ``|ankle_above_mat| <= MAT_TOL_M``.
    """

    ankle_above_mat: float
    hip_flexion_deg: float
    knee_flexion_deg: float
    trunk_deg: float
    open_time: float
    stretched_time: float
    open_cm_height: float
    stretched: bool
    at_mat: bool


def landing_measures(flight, body: BodyModel, *, mat_height: float) -> LandingMeasures:
    """The landing of a simulated flight, and when it opens.

    Parameters
    ----------
    flight : vaultlib.postflight.FlightResult
        An exact flight from take-off (``flight.t[0]``) to landing (``flight.t[-1]``).
    body : BodyModel
    mat_height : float, keyword-only
        Height of the ankles at the mat (m), :func:`mat_ankle_height`.

    Returns
    -------
    LandingMeasures
    """
    q, t = np.asarray(flight.q, dtype=float), np.asarray(flight.t, dtype=float)
    hip, knee = np.degrees(q[:, 5]), -np.degrees(q[:, 6])
    ankle = float(q_to_joints(q[-1:], body)[0, 5, 1])
    deepest = int(np.argmax(hip))
    opened = (hip[deepest] - hip) >= _OPENING_STARTED * (hip[deepest] - hip[-1])
    after = np.flatnonzero(opened[deepest:] & (hip[deepest:] < hip[deepest]))
    i_open = deepest + int(after[0]) if after.size else len(t) - 1
    bent = np.flatnonzero((np.abs(hip) > STRETCHED_TOL_DEG) | (np.abs(knee) > STRETCHED_TOL_DEG))
    stretched_time = (
        np.nan if bent.size and bent[-1] == len(t) - 1
        else float(t[bent[-1] + 1] - t[0]) if bent.size else 0.0
    )  # fmt: skip
    above = ankle - float(mat_height)
    return LandingMeasures(
        ankle_above_mat=above,
        hip_flexion_deg=float(hip[-1]) + 0.0,  # + 0.0: no "-0" for a straight joint
        knee_flexion_deg=float(knee[-1]) + 0.0,
        trunk_deg=float(trunk_from_upright_deg(q[-1])),
        open_time=float(t[i_open] - t[0]),
        stretched_time=stretched_time,
        open_cm_height=float(flight.cm[i_open, 1]),
        stretched=bool(max(abs(hip[-1]), abs(knee[-1])) <= STRETCHED_TOL_DEG),
        at_mat=bool(abs(above) <= MAT_TOL_M),
    )
