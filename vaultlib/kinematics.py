"""Joint coordinates, generalized coordinates, centre of mass and angular momentum.

Conventions (Gervais 1986, eqs 4-6 and 9, with the corrections of REPRODUCTION-NOTES §2)
--------------------------------------------------------------------------------------
* Axes: x forward (the direction of the run-up), y up, metres; time along axis 0.
* Generalized coordinates q = (x1, ..., x7): x1, x2 the wrist position (m); x3 = theta_1 the
  forearm angle (rad); x4..x7 the elbow, shoulder, hip and knee angles (rad).
* Segment i runs from joint i to joint i+1 along the unit vector e_i = (-cos theta_i,
  sin theta_i): theta is measured from the *negative* x axis and grows **clockwise**. Segment
  angles chain as theta_1 = x3 and theta_i = theta_(i-1) - x_(i+2), i = 2..5.
* Angular velocities and momenta are reported counter-clockwise positive (z out of the page,
  the usual right-handed convention): a segment's angular velocity is omega_i = -d theta_i/dt.
  A forward somersault of a gymnast travelling in +x turns clockwise, so its angular momentum
  is negative, as in Table IV.3. (The thesis writes omega_1 = x3-dot; that mixes the clockwise
  angle with the counter-clockwise cross products of eq 6 and is not used here.)
"""

from __future__ import annotations

import numpy as np

from vaultlib.segments import BodyModel


def as_2d(a, width: int, name: str) -> tuple[np.ndarray, bool]:
    a = np.asarray(a, dtype=float)
    single = a.ndim == 1
    a = np.atleast_2d(a)
    if a.ndim != 2 or a.shape[1] != width:
        raise ValueError(f"{name} must have shape (n, {width}) or ({width},), got {np.shape(a)}")
    return a, single


def _angles(q: np.ndarray) -> np.ndarray:
    """:func:`segment_angles` of a checked (n, 7) array (also maps rates to rates)."""
    chain = np.empty((len(q), 5))
    chain[:, 0] = 0.0
    np.cumsum(q[:, 3:7], axis=1, out=chain[:, 1:])  # x4, x4 + x5, ...: the same running sums
    return q[:, 2:3] - chain


def segment_angles(q) -> np.ndarray:
    """Absolute segment angles theta_i (rad, clockwise from -x), shape (n, 5)."""
    q, single = as_2d(q, 7, "q")
    theta = _angles(q)
    return theta[0] if single else theta


def joints_to_q(joints, *, unwrap: bool = True) -> np.ndarray:
    """Generalized coordinates from joint positions.

    Parameters
    ----------
    joints : array_like, shape (n, 6, 2)
        Wrist, elbow, shoulder, hip, knee and ankle positions (m), time along axis 0.
    unwrap : bool, keyword-only
        Unwrap the forearm angle x3 along time so that somersaults accumulate (default).

    Returns
    -------
    ndarray, shape (n, 7)
        x1, x2 (m) the wrist; x3 (rad) the forearm angle; x4..x7 (rad) the relative joint
        angles, wrapped to (-pi, pi].
    """
    j = np.asarray(joints, dtype=float)
    if j.ndim != 3 or j.shape[1:] != (6, 2):
        raise ValueError(f"joints must have shape (n, 6, 2), got {j.shape}")
    seg = np.diff(j, axis=1)  # (n, 5, 2)
    theta = np.arctan2(seg[..., 1], -seg[..., 0])
    rel = theta[:, :-1] - theta[:, 1:]
    rel = (rel + np.pi) % (2 * np.pi) - np.pi
    x3 = np.unwrap(theta[:, 0]) if unwrap else theta[:, 0]
    return np.column_stack([j[:, 0, 0], j[:, 0, 1], x3, rel])


def _directions(theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit vectors e_i (n, 5, 2) and their derivatives de_i/dtheta_i (n, 5, 2)."""
    c, s = np.cos(theta), np.sin(theta)
    e, de = np.empty(theta.shape + (2,)), np.empty(theta.shape + (2,))
    np.negative(c, out=e[..., 0])
    e[..., 1] = de[..., 0] = s
    de[..., 1] = c
    return e, de


def _joints(q: np.ndarray, e: np.ndarray, body: BodyModel) -> np.ndarray:
    """Joint positions (n, 6, 2) of a checked q (n, 7) whose unit vectors e are (n, 5, 2)."""
    steps = body.length[None, :, None] * e
    return q[:, None, :2] + np.concatenate([np.zeros((len(q), 1, 2)), np.cumsum(steps, 1)], 1)


def _com(q: np.ndarray, e: np.ndarray, body: BodyModel) -> np.ndarray:
    """Segment centres of mass (n, 5, 2) of a checked q (n, 7) with unit vectors e."""
    return _joints(q, e, body)[:, :5] + body.com[None, :, None] * e


def _com_velocity(qdot, de, thetadot, body: BodyModel) -> np.ndarray:
    """Segment CM velocities (n, 5, 2) from checked qdot, de_i/dtheta_i and the angle rates."""
    rate = de * thetadot[..., None]  # d e_i / dt
    joint_vel = np.cumsum(body.length[None, :, None] * rate, axis=1)
    joint_vel = np.concatenate([np.zeros((len(de), 1, 2)), joint_vel[:, :-1]], axis=1)
    return qdot[:, None, :2] + joint_vel + body.com[None, :, None] * rate


def _mass_average(x: np.ndarray, body: BodyModel) -> np.ndarray:
    """Mass-weighted mean over the segment axis: (..., 5, 2) -> (..., 2).

    ``np.tensordot(x, body.mass, axes=([-2], [0]))``, written out as tensordot computes it
    (the same transpose, reshape and ``np.dot``) without its argument handling.
    """
    at = np.swapaxes(x, -1, -2).reshape(-1, x.shape[-2])
    res = np.dot(at, body.mass.reshape(-1, 1)).reshape(x.shape[:-2] + x.shape[-1:])
    return res / body.total_mass


def q_to_joints(q, body: BodyModel) -> np.ndarray:
    """Joint positions (m) from generalized coordinates, shape (n, 6, 2)."""
    q, single = as_2d(q, 7, "q")
    e, _ = _directions(_angles(q))
    joints = _joints(q, e, body)
    return joints[0] if single else joints


def segment_com(q, body: BodyModel) -> np.ndarray:
    """Segment centre-of-mass positions (m), shape (n, 5, 2) (eq 9 corrected)."""
    q, single = as_2d(q, 7, "q")
    e, _ = _directions(_angles(q))
    com = _com(q, e, body)
    return com[0] if single else com


def segment_com_velocity(q, qdot, body: BodyModel) -> np.ndarray:
    """Segment centre-of-mass velocities (m/s), shape (n, 5, 2)."""
    q, single = as_2d(q, 7, "q")
    qdot, _ = as_2d(qdot, 7, "qdot")
    _, de = _directions(_angles(q))
    v = _com_velocity(qdot, de, _angles(qdot), body)  # the chain rule is linear: same map
    return v[0] if single else v


def center_of_mass(q, body: BodyModel) -> np.ndarray:
    """Whole-body centre of mass (m), shape (n, 2) (eqs 4-5 corrected)."""
    return _mass_average(segment_com(q, body), body)


def center_of_mass_velocity(q, qdot, body: BodyModel) -> np.ndarray:
    """Whole-body centre-of-mass velocity (m/s), shape (n, 2)."""
    return _mass_average(segment_com_velocity(q, qdot, body), body)


def center_of_mass_and_angular_momentum(q, qdot, body: BodyModel) -> tuple[np.ndarray, np.ndarray]:
    """:func:`center_of_mass` and :func:`angular_momentum` about it, in one pass.

    Parameters
    ----------
    q, qdot : array_like, shape (n, 7) or (7,)
        Generalized coordinates and their rates.
    body : BodyModel

    Returns
    -------
    cm : ndarray, shape (n, 2) or (2,)
        Whole-body centre of mass (m).
    h : ndarray, shape (n,) or ()
        Angular momentum about it (kg m^2/s, counter-clockwise positive).

    Notes
    -----
    The two functions' own arithmetic, each intermediate computed once: the values are
    bit-identical to ``center_of_mass(q, body)`` and ``angular_momentum(q, qdot, body)``, at
    a fraction of their cost for a single configuration (an optimizer's inner loop).
    """
    single, r, v, thetadot = _segment_motion(q, qdot, body)
    cm = _mass_average(r, body)
    h = _spin(r - cm[:, None, :], v - _mass_average(v, body)[:, None, :], thetadot, body)
    return (cm[0], h[0]) if single else (cm, h)


def _segment_motion(q, qdot, body: BodyModel):
    """(single, segment CMs (n, 5, 2), their velocities (n, 5, 2), angle rates (n, 5))."""
    q, single = as_2d(q, 7, "q")
    qdot, _ = as_2d(qdot, 7, "qdot")
    e, de = _directions(_angles(q))
    thetadot = _angles(qdot)
    return single, _com(q, e, body), _com_velocity(qdot, de, thetadot, body), thetadot


def _spin(r, v, thetadot, body: BodyModel) -> np.ndarray:
    """Angular momentum (n,) of segments at r (n, 5, 2) from a point, velocities v relative."""
    cross = r[..., 0] * v[..., 1] - r[..., 1] * v[..., 0]
    return cross @ body.mass - thetadot @ body.inertia


def angular_momentum(q, qdot, body: BodyModel, *, about=None) -> np.ndarray:
    """Angular momentum of the body (kg m^2/s, counter-clockwise positive), shape (n,).

    Parameters
    ----------
    q, qdot : array_like, shape (n, 7)
        Generalized coordinates and their rates.
    body : BodyModel
    about : array_like, shape (n, 2) or (2,), optional, keyword-only
        A point fixed in the inertial frame at the instant considered. Default: the
        whole-body centre of mass (eq 6), the quantity conserved in flight.

    Notes
    -----
    .. math:: H = \\sum_i (r_i - r_P) \\times m_i (v_i - v_P) + I_i \\omega_i,
              \\quad \\omega_i = -\\dot\\theta_i

    with v_P the velocity of the CM when P is the CM, and zero for a fixed point P.
    """
    if about is None:
        return center_of_mass_and_angular_momentum(q, qdot, body)[1]
    single, r, v, thetadot = _segment_motion(q, qdot, body)
    h = _spin(r - np.broadcast_to(np.asarray(about, dtype=float), (len(r), 2))[:, None, :], v,
              thetadot, body)  # fmt: skip
    return h[0] if single else h


def moment_of_inertia(q, body: BodyModel) -> np.ndarray:
    """Whole-body moment of inertia about the centre of mass (kg m^2), shape (n,)."""
    q, single = as_2d(q, 7, "q")
    r = segment_com(q, body) - center_of_mass(q, body)[:, None, :]
    i = (r**2).sum(-1) @ body.mass + body.inertia.sum()
    return i[0] if single else i


def hand_cm_angle(q, body: BodyModel) -> np.ndarray:
    """Angle of the wrist-to-CM line (rad), shape (n,): AHC at contact, AHD at take-off.

    Measured from the negative-x horizontal (the side the gymnast comes from), as Dillman et
    al. and the thesis describe it (REPRODUCTION-NOTES §8): atan2(y_cm - y_w, -(x_cm - x_w)).
    """
    q, single = as_2d(q, 7, "q")
    d = center_of_mass(q, body) - q[:, :2]
    a = np.arctan2(d[:, 1], -d[:, 0])
    return a[0] if single else a
