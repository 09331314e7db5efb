"""Somersaults measured on the body: the trunk's rotation, and the whole body's as a check.

The forearm angle x3 is not the body's orientation: in the postflight the arms swing relative
to the trunk, so x3 over-counts the somersault (REPRODUCTION-NOTES §10; on the synthetic truth
of trial 2 the forearm turns about 1.68 times while the trunk turns 1.49). Somersaults are
counted here on the trunk, the shoulder-to-hip segment, and cross-checked with the rotation
of the whole body, the integral of H / I over the flight.

Sign convention (that of :mod:`vaultlib.kinematics`): segment angles theta_i are measured from
the negative x axis and grow clockwise, the trunk's being theta_3 = x3 - x4 - x5. A forward
somersault of a gymnast travelling along +x turns clockwise, so **turns are positive
forward**; its angular momentum H (counter-clockwise positive) is negative. The trunk points
from the shoulder to the hip, so it is inverted (handstand) at theta_3 = 90 deg and upright
(shoulders above hips) at theta_3 = 270 deg, modulo 360 deg.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.integrate import simpson

from vaultlib.kinematics import (
    angular_momentum,
    as_2d,
    moment_of_inertia,
    segment_angles,
)
from vaultlib.segments import BodyModel

__all__ = [
    "UPRIGHT_TOL_DEG", "UPRIGHT_TRUNK", "trunk_angle", "trunk_turns", "forearm_turns",
    "whole_body_turns", "trunk_from_upright_deg", "turns_to_upright", "somersault_counts",
]  # fmt: skip

TRUNK = 2  # index of the trunk (shoulder -> hip) among the five segments of the chain
UPRIGHT_TRUNK = 1.5 * np.pi  # trunk angle theta_3 (rad, mod 2 pi) with the shoulders above the hips
# A landing counts as upright when the trunk is within this angle of the vertical (deg). It is
# wider than the +/- 7.2 deg of a +/- 0.02-turn tolerance on 1.5 somersaults, because a trunk
# that leaves the horse a few degrees off the handstand and turns 1.5 times lands that far off
# the vertical: the synthetic truths leave up to 8 deg short of the handstand and land 3-8 deg
# short of upright (tests/synthetic/test_check.py); a 10 deg lean reads as upright in a figure.
UPRIGHT_TOL_DEG = 10.0


def _rows(q) -> np.ndarray:
    q, _ = as_2d(q, 7, "q")
    if len(q) < 2 or not np.all(np.isfinite(q)):
        raise ValueError(f"q: need at least 2 finite rows (take-off .. landing), got {q.shape}")
    return q


def trunk_angle(q) -> np.ndarray:
    """The trunk's absolute angle theta_3 = x3 - x4 - x5 along time, unwrapped (rad).

    Parameters
    ----------
    q : array_like, shape (n, 7)
        Generalized coordinates (m, rad) along time, n >= 2, sampled finely enough that the
        trunk turns less than pi between rows (any film rate does).

    Returns
    -------
    ndarray, shape (n,)
        theta_3 (rad, clockwise from -x: forward rotation positive), unwrapped along time so
        that it accumulates through +/- pi whether x3 was unwrapped or wrapped and whatever
        the wrapping of x4, x5 (:func:`vaultlib.kinematics.joints_to_q` wraps them).

    Examples
    --------
    >>> q = np.zeros((3, 7))
    >>> q[:, 2] = [3.0, 3.2, -2.9]  # x3 wrapped through pi: the trunk keeps turning forward
    >>> np.round(trunk_angle(q), 4).tolist()
    [3.0, 3.2, 3.3832]
    """
    return np.unwrap(segment_angles(_rows(q))[:, TRUNK])


def trunk_turns(q) -> float:
    """Trunk somersaults between the first and last rows of ``q`` (turns, positive forward).

    Parameters
    ----------
    q : array_like, shape (n, 7)
        Generalized coordinates (m, rad) from take-off (first row) to landing (last row),
        n >= 2, the trunk turning less than pi between rows.

    Returns
    -------
    float
        (theta_3[-1] - theta_3[0]) / (2 pi) of the unwrapped trunk angle
        (:func:`trunk_angle`): 1.5 for a 1 1/2 front salto from a handstand to an upright
        landing.

    Notes
    -----
    .. math:: n_{trunk} = \\frac{\\theta_3(T) - \\theta_3(0)}{2\\pi},
              \\qquad \\theta_3 = x_3 - x_4 - x_5

    For a rigid body it equals the forearm's turns and :func:`whole_body_turns`.

    Examples
    --------
    >>> q = np.zeros((5, 7))
    >>> q[:, 2] = np.linspace(0.0, 3 * np.pi, 5)  # the forearm turns 1.5 times ...
    >>> q[:, 4] = np.linspace(0.0, np.pi / 2, 5)  # ... while the shoulder opens a quarter
    >>> round(trunk_turns(q), 3)
    1.25
    """
    theta = trunk_angle(q)
    return float((theta[-1] - theta[0]) / (2 * np.pi))


def forearm_turns(q) -> float:
    """Forearm (x3) turns between the first and last rows, unwrapped: a comparison only.

    The thesis's and the first book's count; it over-counts the somersault when the arms swing
    relative to the trunk. Same input and sign as :func:`trunk_turns`.
    """
    x3 = np.unwrap(_rows(q)[:, 2])
    return float((x3[-1] - x3[0]) / (2 * np.pi))


def whole_body_turns(q, qdot, t, body: BodyModel) -> float:
    """Whole-body rotation over a flight, -integral(H / I dt) / (2 pi) (turns, positive forward).

    Parameters
    ----------
    q, qdot : array_like, shape (n, 7)
        Generalized coordinates (m, rad) and rates (m/s, rad/s) from take-off to landing.
    t : array_like, shape (n,)
        Strictly increasing times (s), n >= 2.
    body : BodyModel

    Returns
    -------
    float
        The rotation of the body's mean orientation: H about the CM
        (:func:`vaultlib.kinematics.angular_momentum`, kg m^2/s, counter-clockwise positive)
        over the moment of inertia about the CM (:func:`vaultlib.kinematics.moment_of_inertia`,
        kg m^2), integrated by Simpson's rule (a thin wrapper over
        :func:`scipy.integrate.simpson`).

    Notes
    -----
    .. math:: n_{body} = -\\frac{1}{2\\pi} \\int_0^T \\frac{H}{I(t)}\\,dt

    For a rigid body every segment turns at -H / I, so this equals :func:`trunk_turns`. With
    the joints moving the two differ by the trunk's rotation relative to the body's mean
    orientation, the integral of (b / I - x4dot - x5dot) where b is the angular momentum of
    the joint rates alone: a few hundredths of a turn for a tuck and opening
    (``trunk_turns(q) - whole_body_turns(...)`` is the ``shape_turns`` of
    :func:`vaultlib.postflight.rotation_needed`).

    Examples
    --------
    >>> from vaultlib.segments import thesis_body
    >>> q = np.zeros((3, 7)); qdot = np.zeros((3, 7)); qdot[:, 2] = 2 * np.pi  # rigid spin
    >>> q[:, 2] = 2 * np.pi * np.array([0.0, 0.25, 0.5])
    >>> round(whole_body_turns(q, qdot, [0.0, 0.25, 0.5], thesis_body()), 6)
    0.5
    """
    q = _rows(q)
    qdot, _ = as_2d(qdot, 7, "qdot")
    t = np.asarray(t, dtype=float)
    if qdot.shape != q.shape or not np.all(np.isfinite(qdot)):
        raise ValueError(f"qdot: expected finite shape {q.shape}, got {qdot.shape}")
    if t.shape != (len(q),) or not np.all(np.diff(t) > 0):
        raise ValueError(f"t: need {len(q)} strictly increasing times (s)")
    rate = -angular_momentum(q, qdot, body) / moment_of_inertia(q, body)
    return float(simpson(rate, x=t) / (2 * np.pi))


def trunk_from_upright_deg(q) -> np.ndarray | float:
    """Trunk angle from the upright vertical (deg, in (-180, 180], positive forward).

    Parameters
    ----------
    q : array_like, shape (n, 7) or (7,)
        Generalized coordinates (m, rad).

    Returns
    -------
    ndarray, shape (n,), or float for a single configuration
        theta_3 - 270 deg wrapped to (-180, 180]: 0 with the shoulders straight above the
        hips, negative short of upright (under-rotated: leaning back), positive past it
        (over-rotated: leaning forward), +/-90 with the trunk horizontal. The landing's is
        ``trunk_from_upright_deg(q[-1])``; a landing is upright when its magnitude is at most
        :data:`UPRIGHT_TOL_DEG`.

    Examples
    --------
    >>> q = np.zeros(7); q[2] = np.radians(260.0)
    >>> round(trunk_from_upright_deg(q), 6)
    -10.0
    """
    q, single = as_2d(q, 7, "q")
    tilt = 180.0 - (180.0 - np.degrees(segment_angles(q)[:, TRUNK] - UPRIGHT_TRUNK)) % 360.0
    return float(tilt[0]) if single else tilt


def turns_to_upright(q0, *, turns: float = 1.5) -> float:
    """Trunk turns from a take-off configuration to the upright landing nearest ``turns``.

    Parameters
    ----------
    q0 : array_like, shape (7,)
        The take-off configuration (m, rad).
    turns : float, keyword-only
        Nominal somersaults (1.5 for the 1 1/2 salto, counted from the handstand).

    Returns
    -------
    float
        n with theta_3(0) + 2 pi n = 270 deg (mod 360 deg) and |n - turns| <= 0.5: ``turns``
        itself when the take-off trunk is exactly inverted, more when the body leaves the
        horse short of the handstand.

    Examples
    --------
    >>> q0 = np.zeros(7); q0[2] = np.radians(54.0)  # the trunk 36 deg short of the handstand
    >>> round(turns_to_upright(q0), 3)
    1.6
    """
    if not np.isfinite(turns):
        raise ValueError(f"turns: must be finite, got {turns!r}")
    lean = trunk_from_upright_deg(np.asarray(q0, dtype=float).reshape(7))
    miss = (lean + 360.0 * float(turns) + 180.0) % 360.0 - 180.0  # tilt after `turns` (deg)
    return float(turns) - miss / 360.0


def somersault_counts(t, q, qdot, body: BodyModel) -> pd.Series:
    """A flight's somersaults, counted on the trunk, with the cross-check and comparison beside.

    Parameters
    ----------
    t, q, qdot, body
        As for :func:`whole_body_turns`: take-off (first row) to landing (last row).

    Returns
    -------
    pandas.Series
        ``trunk`` (:func:`trunk_turns`, the count), ``whole body`` (:func:`whole_body_turns`,
        the cross-check), ``forearm (x3)`` (:func:`forearm_turns`, a comparison only), in
        turns (positive forward), and ``landing trunk (deg)``
        (:func:`trunk_from_upright_deg` of the last row).
    """
    return pd.Series({
        "trunk": trunk_turns(q),
        "whole body": whole_body_turns(q, qdot, t, body),
        "forearm (x3)": forearm_turns(q),
        "landing trunk (deg)": trunk_from_upright_deg(np.asarray(q, dtype=float)[-1]),
    })  # fmt: skip
