"""The postflight as a free flight: the physically exact model beside the thesis's method.

In the air the only external force is gravity, so the centre of mass (CM) follows the parabola
of its take-off state and the angular momentum about the CM, H, is constant (the approach of
Yeadon's aerial models). Given the joint-angle histories x4..x7 (t), the forearm angle x3
(which, with them, fixes the body's orientation) follows from H, and the wrist (x1, x2) from
the CM and the configuration. Somersaults are counted on the trunk
(:mod:`vaultlib.postflight.somersault`), not on x3. The thesis's own sequential
reconstruction (eqs 44-47) is in :mod:`vaultlib.postflight.sequential`.

Conventions are those of :mod:`vaultlib.kinematics`: x3 grows clockwise, H is counter-clockwise
positive, so a forward somersault has H < 0 and the segment angles increasing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline

from vaultlib import deterministic
from vaultlib.constants import G
from vaultlib.kinematics import (
    angular_momentum,
    center_of_mass,
    center_of_mass_velocity,
    moment_of_inertia,
)
from vaultlib.postflight.somersault import forearm_turns, trunk_from_upright_deg, trunk_turns
from vaultlib.segments import BodyModel

__all__ = [
    "FlightResult", "exact_flight", "tuck_profile", "takeoff_state", "landing_time",
    "rotation_needed", "smoothstep",
]  # fmt: skip

_IVP_TOL = 1e-12  # rtol = atol of the x3 quadrature by solve_ivp (rad): far below film error


@dataclass(frozen=True, eq=False)
class FlightResult:
    """A free flight on a time grid (arrays read-only by convention, time along axis 0).

    Attributes
    ----------
    t : ndarray, shape (n,)
        Time (s), the take-off at ``t[0]``.
    q, qdot : ndarray, shape (n, 7)
        Generalized coordinates and rates (m, rad; m/s, rad/s).
    cm, cm_velocity : ndarray, shape (n, 2)
        CM position (m) and velocity (m/s), on the take-off parabola.
    H : float
        Angular momentum about the CM (kg m^2/s), that of the take-off state.
    inertia : ndarray, shape (n,)
        Whole-body moment of inertia about the CM (kg m^2).
    turns : float
        Trunk somersaults from ``t[0]`` to ``t[-1]``
        (:func:`vaultlib.postflight.trunk_turns`; turns, positive forward).
    landing_cm_height : float
        CM height at ``t[-1]`` (m).
    forearm_turns : float
        The forearm's (x3's) turns over the same time, for comparison only: the arms swing
        relative to the trunk, so it is not the body's somersault.
    landing_trunk_deg : float
        Trunk angle from the upright vertical at ``t[-1]``
        (:func:`vaultlib.postflight.trunk_from_upright_deg`; deg, negative short of upright).
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    cm: np.ndarray
    cm_velocity: np.ndarray
    H: float
    inertia: np.ndarray
    turns: float
    landing_cm_height: float
    forearm_turns: float
    landing_trunk_deg: float


def smoothstep(u) -> tuple[np.ndarray, np.ndarray]:
    """Quintic smoothstep s(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1] (clipped) and ds/du.

    C2 at both ends: s' and s'' vanish at u = 0 and u = 1.
    """
    u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    return u**3 * (10 - 15 * u + 6 * u**2), 30 * u**2 * (1 - u) ** 2


def tuck_profile(
    t, t_tuck, t_open, tuck_pose, open_pose, *, landing_pose=None
) -> tuple[np.ndarray, np.ndarray]:
    """Joint-angle histories of a tucked salto: open, tuck, hold, open again (C2 in time).

    Parameters
    ----------
    t : array_like, shape (n,) or scalar
        Times (s).
    t_tuck, t_open : (float, float)
        Start and end (s) of the tucking and of the opening movement,
        ``t_tuck[0] < t_tuck[1] <= t_open[0] < t_open[1]``.
    tuck_pose, open_pose : array_like, shape (4,)
        Elbow, shoulder, hip and knee angles x4..x7 (rad) of the tuck and at take-off.
    landing_pose : array_like, shape (4,), optional, keyword-only
        Angles after opening (the stretched landing position); default ``open_pose``.

    Returns
    -------
    angles, rates : ndarray, shape (n, 4)
        x4..x7 (rad) and their rates (rad/s). Each transition is a quintic smoothstep, so
        angles, rates and accelerations are continuous.
    """
    t_arr = np.atleast_1d(np.asarray(t, dtype=float))
    (a0, a1), (b0, b1) = (map(float, t_tuck), map(float, t_open))
    if not a0 < a1 <= b0 < b1:
        raise ValueError(
            f"t_tuck, t_open: need t_tuck[0] < t_tuck[1] <= t_open[0] < t_open[1], "
            f"got {(a0, a1)}, {(b0, b1)}"
        )
    poses = {"tuck_pose": tuck_pose, "open_pose": open_pose}
    poses["landing_pose"] = open_pose if landing_pose is None else landing_pose
    p = {}
    for name, v in poses.items():
        p[name] = np.asarray(v, dtype=float)
        if p[name].shape != (4,) or not np.all(np.isfinite(p[name])):
            raise ValueError(f"{name}: expected 4 finite joint angles (rad), got {v!r}")
    s1, ds1 = smoothstep((t_arr - a0) / (a1 - a0))
    s2, ds2 = smoothstep((t_arr - b0) / (b1 - b0))
    d1 = p["tuck_pose"] - p["open_pose"]
    d2 = p["landing_pose"] - p["tuck_pose"]
    angles = p["open_pose"] + s1[:, None] * d1 + s2[:, None] * d2
    rates = (ds1 / (a1 - a0))[:, None] * d1 + (ds2 / (b1 - b0))[:, None] * d2
    return angles, rates


def takeoff_state(
    pose, x3, cm, cm_velocity, H, body: BodyModel, *, joint_rates=None
) -> tuple[np.ndarray, np.ndarray]:
    """The state (q, qdot) with a given configuration, CM state and angular momentum.

    Parameters
    ----------
    pose : array_like, shape (4,)
        Joint angles x4..x7 (rad).
    x3 : float
        Forearm angle (rad).
    cm, cm_velocity : array_like, shape (2,)
        CM position (m) and velocity (m/s), e.g. (0, HCMTO) and (HVTO, VVTO) of Table IV.7.
    H : float
        Angular momentum about the CM (kg m^2/s), e.g. AMPSF.
    body : BodyModel
    joint_rates : array_like, shape (4,), optional, keyword-only
        Rates of x4..x7 (rad/s); default zero (the body momentarily rigid).

    Returns
    -------
    q, qdot : ndarray, shape (7,)
    """
    rates = np.zeros(4) if joint_rates is None else np.asarray(joint_rates, dtype=float)
    q = np.concatenate([[0.0, 0.0, float(x3)], np.asarray(pose, dtype=float)])
    qd = np.concatenate([[0.0, 0.0, 0.0], rates])
    b = angular_momentum(q, qd, body)
    qd[2] = (b - float(H)) / moment_of_inertia(q, body)
    q[:2] = np.asarray(cm, dtype=float) - center_of_mass(q, body)
    qd[:2] = np.asarray(cm_velocity, dtype=float) - center_of_mass_velocity(q, qd, body)
    return q, qd


def landing_time(cm0, v0, y_land, *, g: float = G) -> float:
    """Flight time (s) from the take-off CM state to a landing CM height (eq 47).

    A thin wrapper over :func:`vaultlib.deterministic.flight_time`: cm0 (2,) m, v0 (2,) m/s.

    Examples
    --------
    >>> round(landing_time((0.0, 2.321), (4.286, 3.150), 1.184), 3)  # Table IV.7: TPSF 0.900
    0.9
    """
    return float(deterministic.flight_time(cm0[1], v0[1], y_land, g=g))


def rotation_needed(turns: float, t_flight: float, H: float, *, shape_turns: float = 0.0) -> float:
    """Mean moment of inertia (kg m^2) that turns the trunk ``turns`` times in ``t_flight`` s.

    ``turns`` (> 0) are trunk somersaults (:func:`vaultlib.postflight.trunk_turns`), t_flight
    (s) > 0, H (kg m^2/s) the angular momentum about the CM (its sign ignored). Keyword-only
    ``shape_turns`` (turns) is the trunk's rotation relative to the whole body's caused by the
    joint motion, ``trunk_turns(q) - whole_body_turns(q, qdot, t, body)`` of a flight with that
    joint motion; default 0, exact for a rigid body.

    Notes
    -----
    The whole body turns at -H / I(t) (:func:`vaultlib.postflight.whole_body_turns`) and the
    trunk ``shape_turns`` more, so the required harmonic time mean of I is

    .. math:: 2 \\pi (n - n_{shape}) = |H| \\int_0^T dt / I(t) = |H| T / \\bar I

    Examples
    --------
    >>> round(rotation_needed(1.5, 0.900, -87.696), 2)  # Table IV.7's optimum, rigid
    8.37
    """
    body_turns = float(turns) - float(shape_turns)
    if turns <= 0 or t_flight <= 0:
        raise ValueError(f"turns and t_flight must be > 0, got {turns}, {t_flight}")
    if not body_turns > 0:
        raise ValueError(f"shape_turns: {shape_turns} leaves the whole body no rotation")
    return abs(float(H)) * float(t_flight) / (2 * np.pi * body_turns)


def _shape(angles: np.ndarray, x3=0.0) -> np.ndarray:
    q = np.zeros((len(angles), 7))
    q[:, 2], q[:, 3:] = x3, angles
    return q


def _x3_rate(angles: np.ndarray, rates: np.ndarray, H: float, body: BodyModel) -> np.ndarray:
    """x3dot = (b - H) / I; b (relative AM of the joint rates) and I do not depend on x3."""
    q = _shape(angles)
    b = angular_momentum(q, _shape(rates), body)
    return (b - H) / moment_of_inertia(q, body)


def _joint_histories(joint_angles, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    out = joint_angles(t) if callable(joint_angles) else joint_angles
    try:
        angles, rates = (np.asarray(a, dtype=float) for a in out)
    except (TypeError, ValueError) as exc:
        raise ValueError("joint_angles: expected (angles, rates), each of shape (n, 4)") from exc
    for name, a in (("angles", angles), ("rates", rates)):
        if a.shape != (len(t), 4) or not np.all(np.isfinite(a)):
            raise ValueError(
                f"joint_angles: {name} must be finite with shape ({len(t)}, 4), got {a.shape}"
            )
    return angles, rates


def exact_flight(
    q0,
    qdot0,
    joint_angles: Callable | tuple,
    t,
    body: BodyModel,
    *,
    g: float = G,
    atol: float = 1e-6,
) -> FlightResult:
    """Free flight from a take-off state, driven by joint-angle histories.

    Parameters
    ----------
    q0, qdot0 : array_like, shape (7,)
        Take-off state at ``t[0]``. It fixes the CM parabola and H (about the CM, eq 6).
    joint_angles : callable or (angles, rates)
        ``joint_angles(t)`` with t of shape (n,) returning x4..x7 (rad) and their rates
        (rad/s), each (n, 4) (e.g. a ``functools.partial`` of :func:`tuck_profile`); or the
        two arrays on the grid ``t``. At ``t[0]`` they must equal q0[3:7] and qdot0[3:7].
    t : array_like, shape (n,)
        Strictly increasing times (s), n >= 2.
    body : BodyModel
    g : float, keyword-only
        Gravitational acceleration (m/s^2).
    atol : float, keyword-only
        Tolerance (rad, rad/s) of the match between the histories and the take-off state.

    Returns
    -------
    FlightResult

    Notes
    -----
    With H about the CM, :math:`H = -I(q)\\,\\dot x_3 + b(q, \\dot q)`, where the inertia I and
    the joint-rate term b depend only on x4..x7 and their rates, not on x3 or the wrist. So

    .. math:: x_3(t) = x_3(0) + \\int_0^t \\frac{b - H}{I}\\,dt'

    is a quadrature: by ``solve_ivp`` (DOP853, tolerance 1e-12) when ``joint_angles`` is a
    callable, by the antiderivative of a cubic spline of the rate when it is arrays. The
    rates x3dot on the grid are exact, so H is constant to rounding. The CM is
    :math:`c_0 + v_0 t - \\tfrac12 g t^2 \\hat y`; the wrist is the CM minus the CM's offset
    from the wrist in the current configuration.
    """
    q0, qdot0 = (np.asarray(a, dtype=float) for a in (q0, qdot0))
    for name, a in (("q0", q0), ("qdot0", qdot0)):
        if a.shape != (7,) or not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: expected 7 finite values, got shape {a.shape}")
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or len(t) < 2 or not np.all(np.diff(t) > 0):
        raise ValueError("t: need a strictly increasing 1-D time grid of at least 2 points")
    angles, rates = _joint_histories(joint_angles, t)
    for name, a, b in (("angles", angles[0], q0[3:]), ("rates", rates[0], qdot0[3:])):
        if np.max(np.abs(a - b)) > atol:
            raise ValueError(
                f"joint_angles: {name} at t[0] {a.tolist()} differ from the take-off state's "
                f"{b.tolist()} by more than atol={atol}"
            )
    H = float(angular_momentum(q0, qdot0, body))
    cm0 = center_of_mass(q0, body)
    v0 = center_of_mass_velocity(q0, qdot0, body)

    x3dot = _x3_rate(angles, rates, H, body)
    if callable(joint_angles):

        def rhs(s, _y):
            a, r = _joint_histories(joint_angles, np.array([s]))
            return _x3_rate(a, r, H, body)

        sol = solve_ivp(
            rhs, (t[0], t[-1]), [q0[2]], method="DOP853", t_eval=t, rtol=_IVP_TOL, atol=_IVP_TOL
        )
        if not sol.success:  # pragma: no cover - a smooth scalar quadrature does not fail
            raise RuntimeError(f"exact_flight: x3 quadrature failed: {sol.message}")
        x3 = sol.y[0]
    else:
        x3 = q0[2] + CubicSpline(t, x3dot).antiderivative()(t)

    s = t - t[0]
    cm = cm0 + np.outer(s, v0) - 0.5 * g * np.outer(s**2, [0.0, 1.0])
    cm_v = v0 + np.outer(s, [0.0, -g])
    q = _shape(angles, x3)
    qdot = _shape(rates, x3dot)
    q[:, :2] = cm - center_of_mass(q, body)
    qdot[:, :2] = cm_v - center_of_mass_velocity(q, qdot, body)
    return FlightResult(
        t=t.copy(),
        q=q,
        qdot=qdot,
        cm=cm,
        cm_velocity=cm_v,
        H=H,
        inertia=moment_of_inertia(q, body),
        turns=trunk_turns(q),
        landing_cm_height=float(cm[-1, 1]),
        forearm_turns=forearm_turns(q),
        landing_trunk_deg=trunk_from_upright_deg(q[-1]),
    )
