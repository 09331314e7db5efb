"""Closed-form centroidal quantities of the five-segment chain, for the synthetic reconstruction.

The reconstruction's solver needs the centre of mass, its acceleration, the angular momentum
about the CM and its rate, and their exact derivatives, at many instants. They are written here
in closed form, in terms of the absolute segment angles, so that they accept complex input
(complex-step derivatives, exact to rounding). The same quantities are computed by
:mod:`vaultlib.kinematics` (the reference); ``tests/test_synthetic.py`` checks that both agree to
rounding, and every number the reconstruction reports is recomputed with ``vaultlib.kinematics``.

Notes
-----
With e(theta) = (-cos theta, sin theta) (the conventions of :mod:`vaultlib.kinematics`) the
CM is the wrist plus a fixed combination of the segment directions, and the angular momentum
about the CM (counter-clockwise positive) is a quadratic form:

.. math::
    r_{cm} = r_w + \\sum_j w_j e_j, \\qquad
    H = -\\sum_k \\Big(I_k + \\sum_j K_{jk}\\cos(\\theta_j - \\theta_k)\\Big)\\dot\\theta_k,

with w_j = (m_j d_j + l_j sum_{i>j} m_i) / M, D_ij = [j<i] l_j + [j=i] d_i - w_j (segment i's
CM relative to the whole-body CM) and K_jk = sum_i m_i D_ij D_ik. The horse's reaction is
F = M (a_cm + g y), and its centre of pressure, a distance s along the horizontal through the
wrist, satisfies dH/dt = (r_w - r_cm) x F + s F_y.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from vaultlib.constants import G
from vaultlib.segments import BodyModel

# theta = THETA_MAP @ q[2:7]: theta_1 = x3, theta_i = theta_(i-1) - x_(i+2)
THETA_MAP = np.tril(-np.ones((5, 5)), 0)
THETA_MAP[:, 0] = 1.0


class ChainConstants(NamedTuple):
    """Mass-geometry constants of the closed forms (see the module Notes)."""

    w: np.ndarray  # (5,) m
    K: np.ndarray  # (5, 5) kg m^2
    inertia: np.ndarray  # (5,) kg m^2
    mass: float  # kg


def chain_constants(body: BodyModel) -> ChainConstants:
    """The constants w (5,), K (5, 5), I (5,) and M of the closed forms for ``body``."""
    m, d, length = body.mass, body.com, body.length
    total = body.total_mass
    outer = np.array([m[i + 1 :].sum() for i in range(5)])
    w = (m * d + length * outer) / total
    lower = np.tril(np.ones((5, 5)), -1) * length[None, :]  # [j < i] l_j
    dmat = lower + np.diag(d) - w[None, :]
    k = dmat.T @ (m[:, None] * dmat)
    return ChainConstants(w=w, K=k, inertia=body.inertia.copy(), mass=total)


def centroidal(q, qd, qdd, const: ChainConstants, *, g: float = G) -> dict:
    """CM offset, velocity, acceleration, H, dH/dt and the reaction force, pointwise.

    Parameters
    ----------
    q, qd, qdd : ndarray, shape (n, 7)
        Coordinates, rates and accelerations (SI); real or complex (complex-step).
    const : ChainConstants
    g : float, keyword-only
        Gravitational acceleration (m/s^2).

    Returns
    -------
    dict of ndarray
        ``rho`` (n, 2) r_cm - r_w (m); ``cm`` (n, 2); ``v_cm`` (n, 2) m/s; ``a_cm`` (n, 2)
        m/s^2; ``H`` (n,) and ``Hdot`` (n,) (kg m^2/s, /s^2, counter-clockwise positive);
        ``F`` (n, 2) the external non-gravitational force (N); ``cop_moment`` (n,) the moment
        dH/dt - (r_w - r_cm) x F = s F_y (N m) that the centre of pressure must supply.
    """
    th, thd, thdd = q[:, 2:] @ THETA_MAP.T, qd[:, 2:] @ THETA_MAP.T, qdd[:, 2:] @ THETA_MAP.T
    c, s = np.cos(th), np.sin(th)
    e = np.stack([-c, s], -1)
    de = np.stack([s, c], -1)
    w = const.w[None, :, None]
    rho = (w * e).sum(1)
    v_cm = qd[:, :2] + (w * de * thd[..., None]).sum(1)
    a_cm = qdd[:, :2] + (w * (de * thdd[..., None] - e * (thd**2)[..., None])).sum(1)
    diff = th[:, :, None] - th[:, None, :]  # theta_j - theta_k
    cd, sd = np.cos(diff), np.sin(diff)
    kk = const.K[None]
    h = -np.einsum("njk,nk->n", kk * cd, thd) - thd @ const.inertia
    rel = thd[:, :, None] - thd[:, None, :]
    hdot = (
        -np.einsum("njk,nk->n", kk * cd, thdd)
        + np.einsum("njk,nk->n", kk * sd * rel, thd)
        - thdd @ const.inertia
    )
    force = const.mass * (a_cm + np.array([0.0, g]))
    moment = -(rho[:, 0] * force[:, 1] - rho[:, 1] * force[:, 0])  # (r_w - r_cm) x F
    return {
        "rho": rho,
        "cm": q[:, :2] + rho,
        "v_cm": v_cm,
        "a_cm": a_cm,
        "H": h,
        "Hdot": hdot,
        "F": force,
        "cop_moment": hdot - moment,
    }


def complex_step_jacobian(fun, q, qd, qdd, *, step: float = 1e-30) -> tuple[np.ndarray, ...]:
    """Pointwise derivatives of ``fun(q, qd, qdd) -> (n, m)`` by the complex step.

    Returns
    -------
    value : ndarray, shape (n, m)
    dq, dqd, dqdd : ndarray, shape (n, m, 7)
        d value / d q_c (and the rates), exact to rounding for analytic ``fun``.
    """
    args = [np.asarray(a, dtype=complex) for a in (q, qd, qdd)]
    n = args[0].shape[0]
    batch = [np.tile(a, (22, 1)) for a in args]  # block 0 unperturbed, then 21 channels
    for k in range(3):
        for c in range(7):
            batch[k][(1 + 7 * k + c) * n : (2 + 7 * k + c) * n, c] += 1j * step
    out = fun(*batch).reshape(22, n, -1)
    derivs = out[1:].imag.reshape(3, 7, n, -1).transpose(0, 2, 3, 1) / step
    return (out[0].real, derivs[0], derivs[1], derivs[2])
