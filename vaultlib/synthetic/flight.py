"""Free flight for the synthetic reconstruction: prescribed joints, orientation from H = const.

In the air the only external force is gravity, so the CM follows a parabola and the angular
momentum about the CM is constant. The joint angles x4..x7 follow smooth prescribed histories
(the gymnast's choice); the forearm angle x3 is not prescribed but integrated from

.. math:: H = a(q)\\,\\dot x_3 + b(q, \\dot x_4, ..., \\dot x_7)
          \\quad\\Rightarrow\\quad \\dot x_3 = (H - b) / a,

(H is linear in the rates; a and b come from :func:`vaultlib.kinematics.angular_momentum`),
and the wrist is placed so that the CM is on its parabola.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from vaultlib import kinematics as kin
from vaultlib.constants import G
from vaultlib.segments import BodyModel
from vaultlib.synthetic.model import centroidal, chain_constants


def smoothstep(s, s0: float, s1: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Quintic step from 0 (s <= s0) to 1 (s >= s1) and its first two derivatives."""
    u = np.clip((np.asarray(s, dtype=float) - s0) / (s1 - s0), 0.0, 1.0)
    f = u**3 * (10 - 15 * u + 6 * u**2)
    df = 30 * u**2 * (1 - u) ** 2 / (s1 - s0)
    ddf = 60 * u * (1 - u) * (1 - 2 * u) / (s1 - s0) ** 2
    return f, df, ddf


def rate_fade(s, tau: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """phi(s) = s (1 - s/tau)^3 on [0, tau], 0 after: phi(0) = 0, phi'(0) = 1, C2 at tau."""
    s = np.asarray(s, dtype=float)
    u = np.clip(s / tau, 0.0, 1.0)
    f = s * (1 - u) ** 3
    df = (1 - u) ** 3 - 3 * u * (1 - u) ** 2
    ddf = (-6 * (1 - u) ** 2 + 6 * u * (1 - u)) / tau
    return f, df, ddf


@dataclass(frozen=True)
class JointPlan:
    """Prescribed history of x4..x7 from an event, in time s >= 0 away from it.

    ``x(s) = x0 + v0 phi(s) + sum_k delta_k step_k(s)``: the event's angles x0 and rates v0
    (rad, rad/s, along s), the rates fading over ``fade`` s, then steps (s0, s1, delta (4,)).
    """

    x0: np.ndarray
    v0: np.ndarray
    fade: float
    steps: tuple = ()

    def __call__(self, s) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Angles, rates and accelerations (n, 4) along s."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        f, df, ddf = rate_fade(s, self.fade)
        x = self.x0[None] + f[:, None] * self.v0[None]
        xd = df[:, None] * self.v0[None]
        xdd = ddf[:, None] * self.v0[None]
        if self.steps:
            # every step's quintic at once, (n, k): the same elementwise operations as
            # smoothstep (its scalar widths computed as it does), one NumPy call per operation
            # instead of one per step, as the integrator evaluates the plan at one s at a time
            s0 = np.array([float(s0) for s0, _, _ in self.steps])
            width = np.array([s1 - s0 for s0, s1, _ in self.steps], dtype=float)
            width2 = np.array([(s1 - s0) ** 2 for s0, s1, _ in self.steps], dtype=float)
            u = np.clip((s[:, None] - s0) / width, 0.0, 1.0)
            g = u**3 * (10 - 15 * u + 6 * u**2)
            dg = 30 * u**2 * (1 - u) ** 2 / width
            ddg = 60 * u * (1 - u) * (1 - 2 * u) / width2
            for k, (_, _, delta) in enumerate(self.steps):  # summed in the steps' order
                x = x + g[:, k, None] * delta
                xd = xd + dg[:, k, None] * delta
                xdd = xdd + ddg[:, k, None] * delta
        return x, xd, xdd


def _assemble(x3, joints):
    x, xd, _ = joints
    n = len(x)
    q = np.column_stack([np.zeros(n), np.zeros(n), x3, x])
    qd = np.column_stack([np.zeros((n, 3)), xd])
    return q, qd


def flight(
    s, state0: tuple[np.ndarray, np.ndarray], plan: JointPlan, body: BodyModel, *,
    direction: int = 1, g: float = G, rtol: float = 1e-12,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Free-flight motion from an event state, forward (direction=1) or backward (-1) in time.

    Parameters
    ----------
    s : array_like, shape (n,)
        Times away from the event (s >= 0); the motion is at time ``direction * s``.
    state0 : (q0, qd0), each shape (7,)
        State at the event; its CM velocity and angular momentum hold through the flight.
    plan : JointPlan
        x4..x7 along s (its ``v0`` must be ``direction * qd0[3:]``).
    body : BodyModel

    Returns
    -------
    q, qd, qdd : ndarray, shape (n, 7)
        Coordinates, rates and accelerations along real time at ``direction * s``.
    """
    q0, qd0 = (np.asarray(a, dtype=float) for a in state0)
    if direction not in (1, -1):
        raise ValueError(f"direction must be 1 or -1, got {direction!r}")
    if not np.allclose(plan.x0, q0[3:]) or not np.allclose(plan.v0, direction * qd0[3:]):
        raise ValueError("plan must start at the event's joint angles and rates (x0, v0)")
    h = float(kin.angular_momentum(q0, qd0, body))
    cm0 = kin.center_of_mass(q0, body)
    v0 = kin.center_of_mass_velocity(q0, qd0, body)
    e3 = np.zeros(7)
    e3[2] = 1.0

    def x3_rate(x3, joints):  # real-time rate of x3 given joint angles and real-time rates
        q, qd = _assemble(x3, joints)
        a = kin.angular_momentum(q, np.broadcast_to(e3, q.shape), body)
        b = kin.angular_momentum(q, qd, body)
        return (h - b) / a

    def rhs(si, y):
        x, xd, xdd = plan(si)
        return direction * x3_rate(np.array([y[0]]), (x, direction * xd, xdd))

    s = np.atleast_1d(np.asarray(s, dtype=float))
    span = (0.0, float(s.max()))
    sol = solve_ivp(rhs, span, [q0[2]], method="DOP853", t_eval=s, rtol=rtol, atol=rtol)
    if not sol.success:
        raise RuntimeError(f"flight integration failed: {sol.message}")
    x, xd, xdd = plan(s)
    joints = (x, direction * xd, xdd)
    x3 = sol.y[0]
    x3d = x3_rate(x3, joints)
    q, qd = _assemble(x3, joints)
    qd[:, 2] = x3d
    # x3ddot from dH/dt = 0, which is linear in x3ddot with the coefficient a of x3dot
    const = chain_constants(body)
    qdd = np.column_stack([np.zeros((len(s), 3)), xdd])
    hdot0 = centroidal(q, qd, qdd, const)["Hdot"]
    a = kin.angular_momentum(q, np.broadcast_to(e3, q.shape), body)
    qdd[:, 2] = -hdot0 / a
    # the wrist puts the CM on its parabola
    t = direction * s
    cm = cm0[None] + v0[None] * t[:, None] + 0.5 * np.outer(t**2, [0.0, -g])
    rel = centroidal(q, qd, qdd, const)  # wrist at rest at the origin: CM offset and its rates
    q[:, :2] = cm - rel["rho"]
    qd[:, :2] = v0[None] + np.outer(t, [0.0, -g]) - rel["v_cm"]
    qdd[:, :2] = np.array([0.0, -g])[None] - rel["a_cm"]
    return q, qd, qdd
