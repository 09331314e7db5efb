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


def segment_angles(q) -> np.ndarray:
    """Absolute segment angles theta_i (rad, clockwise from -x), shape (n, 5)."""
    q, single = as_2d(q, 7, "q")
    theta = q[:, 2:3] - np.concatenate([np.zeros((len(q), 1)), np.cumsum(q[:, 3:7], axis=1)], 1)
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
    return np.stack([-c, s], axis=-1), np.stack([s, c], axis=-1)


def q_to_joints(q, body: BodyModel) -> np.ndarray:
    """Joint positions (m) from generalized coordinates, shape (n, 6, 2)."""
    q, single = as_2d(q, 7, "q")
    e, _ = _directions(segment_angles(q))
    steps = body.length[None, :, None] * e
    joints = q[:, None, :2] + np.concatenate([np.zeros((len(q), 1, 2)), np.cumsum(steps, 1)], 1)
    return joints[0] if single else joints


def segment_com(q, body: BodyModel) -> np.ndarray:
    """Segment centre-of-mass positions (m), shape (n, 5, 2) (eq 9 corrected)."""
    q, single = as_2d(q, 7, "q")
    e, _ = _directions(segment_angles(q))
    joints = q_to_joints(q, body)
    com = joints[:, :5] + body.com[None, :, None] * e
    return com[0] if single else com


def segment_com_velocity(q, qdot, body: BodyModel) -> np.ndarray:
    """Segment centre-of-mass velocities (m/s), shape (n, 5, 2)."""
    q, single = as_2d(q, 7, "q")
    qdot, _ = as_2d(qdot, 7, "qdot")
    theta = segment_angles(q)
    thetadot = segment_angles(qdot)  # the chain rule is linear: same map on rates
    _, de = _directions(theta)
    rate = de * thetadot[..., None]  # d e_i / dt
    joint_vel = np.cumsum(body.length[None, :, None] * rate, axis=1)
    joint_vel = np.concatenate([np.zeros((len(q), 1, 2)), joint_vel[:, :-1]], axis=1)
    v = qdot[:, None, :2] + joint_vel + body.com[None, :, None] * rate
    return v[0] if single else v


def center_of_mass(q, body: BodyModel) -> np.ndarray:
    """Whole-body centre of mass (m), shape (n, 2) (eqs 4-5 corrected)."""
    com = segment_com(q, body)
    return np.tensordot(com, body.mass, axes=([-2], [0])) / body.total_mass


def center_of_mass_velocity(q, qdot, body: BodyModel) -> np.ndarray:
    """Whole-body centre-of-mass velocity (m/s), shape (n, 2)."""
    v = segment_com_velocity(q, qdot, body)
    return np.tensordot(v, body.mass, axes=([-2], [0])) / body.total_mass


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
    q, single = as_2d(q, 7, "q")
    qdot, _ = as_2d(qdot, 7, "qdot")
    r = segment_com(q, body)
    v = segment_com_velocity(q, qdot, body)
    if about is None:  # center_of_mass and center_of_mass_velocity, on the r and v above
        cm = np.tensordot(r, body.mass, axes=([-2], [0])) / body.total_mass
        v_cm = np.tensordot(v, body.mass, axes=([-2], [0])) / body.total_mass
        r = r - cm[:, None, :]
        v = v - v_cm[:, None, :]
    else:
        r = r - np.broadcast_to(np.asarray(about, dtype=float), (len(q), 2))[:, None, :]
    cross = r[..., 0] * v[..., 1] - r[..., 1] * v[..., 0]
    h = cross @ body.mass - segment_angles(qdot) @ body.inertia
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
