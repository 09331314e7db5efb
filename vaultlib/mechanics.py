"""Numeric Lagrangian mechanics of the seven-coordinate planar chain (Gervais 1986, eqs 9-17).

The Lagrangian derived with sympy in :mod:`vaultlib.lagrangian` (from the segment
centre-of-mass positions of eq 9, corrected in REPRODUCTION-NOTES §2) gives the generalized
forces of eq 14 (corrected: d/dt(dL/dqdot) - dL/dq = Q); they are lambdified here to vectorized
numpy in the standard form of inverse dynamics,

.. math:: Q = M(q)\\,\\ddot q + C(q, \\dot q) + G(q).

The symbolic work is done once per process (``functools.lru_cache``): about 1 s to derive and
1 s to lambdify. The symbolic names (:func:`lagrangian_symbolic`,
:func:`equations_of_motion_symbolic`, :func:`to_latex`, ...) are re-exported from
:mod:`vaultlib.lagrangian`, so ``mechanics.lagrangian_symbolic`` keeps working.

Conventions
-----------
* q = (x1, ..., x7) as in :mod:`vaultlib.kinematics`: x1, x2 the wrist (m), x3 the forearm angle
  (rad, clockwise from -x), x4..x7 the elbow, shoulder, hip and knee angles (rad).
* Q1, Q2 (N) are the horizontal and vertical components of the total non-gravitational
  external force on the body (the horse's reaction on the hands): Q1 = M xddot_cm,
  Q2 = M (yddot_cm + g).
* Q3 (N m) is conjugate to the **clockwise** angle x3: it is the clockwise moment about the
  wrist of the external forces other than gravity (a couple the horse exerts on the hand).
  In the counter-clockwise convention of the angular momenta (Table IV.3, negative for a
  forward salto) that moment is -Q3 (REPRODUCTION-NOTES §9).
* Q4..Q7 (N m) are the joint torques conjugate to the relative joint angles.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import sympy as sp

from vaultlib.constants import G
from vaultlib.kinematics import as_2d  # shared (n, width) or (width,) input check
from vaultlib.lagrangian import (
    N_Q,
    N_SEG,
    ChainSymbols,
    Derivation,
    chain_symbols,
    derivation,
    equations_of_motion_symbolic,
    grouping_constants_symbolic,
    lagrangian_symbolic,
    segment_angles_symbolic,
    to_latex,
)
from vaultlib.segments import BodyModel

__all__ = [
    "N_Q", "N_SEG", "ChainSymbols", "Derivation", "bias_forces", "chain_symbols", "derivation",
    "energy", "equations_of_motion_symbolic", "forward_dynamics", "grouping_constants",
    "grouping_constants_symbolic", "inverse_dynamics", "lagrangian_symbolic", "mass_matrix",
    "parameter_values", "segment_angles_symbolic", "to_latex",
]  # fmt: skip


def grouping_constants(body: BodyModel) -> dict[str, float]:
    """Numerical values of eq 13's constants M (kg), A1-A5 (kg m), B1-B10, F1-F5 (kg m^2).

    Examples
    --------
    >>> from vaultlib.segments import thesis_body
    >>> round(grouping_constants(thesis_body())["M"], 2)
    68.92
    """
    s = chain_symbols()
    values = dict(zip(s.params, parameter_values(body, G), strict=True))
    return {k: float(v.subs(values)) for k, v in grouping_constants_symbolic().items()}


def parameter_values(body: BodyModel, g: float = G) -> list[float]:
    """Numbers for ``chain_symbols().params``: m1..m5, d1..d5, l1..l5, I1..I5 (SI), g."""
    return [*body.mass, *body.com, *body.length, *body.inertia, float(g)]


@lru_cache(maxsize=1)
def _numeric():
    """Lambdified M(q) (upper triangle), C + G, T and V (cached)."""
    der = derivation()
    s = der.symbols
    upper = [der.mass_matrix[i, j] for i in range(N_Q) for j in range(i, N_Q)]
    args_q = (*s.q, *s.params)
    args_qd = (*s.q, *s.qdot, *s.params)
    f_mass = sp.lambdify(args_q, upper, modules="numpy", cse=True)
    f_bias = sp.lambdify(args_qd, list(der.bias), modules="numpy", cse=True)
    f_energy = sp.lambdify(args_qd, [der.kinetic, der.potential], modules="numpy", cse=True)
    return f_mass, f_bias, f_energy


def _check_same(n: int, **arrays: np.ndarray) -> None:
    for name, arr in arrays.items():
        if len(arr) != n:
            raise ValueError(f"{name} has {len(arr)} rows, expected {n} like q")


def _stack(values: list, n: int) -> np.ndarray:
    """Stack lambdified outputs (scalars for constant entries) into shape (n, k)."""
    return np.stack([np.broadcast_to(np.asarray(v, dtype=float), (n,)) for v in values], -1)


def mass_matrix(q, body: BodyModel) -> np.ndarray:
    """Mass matrix M(q) of the chain (SI units), shape (n, 7, 7), symmetric positive definite.

    Parameters
    ----------
    q : array_like, shape (n, 7) or (7,)
        Generalized coordinates (m, rad); time along axis 0.
    body : BodyModel
    """
    q, single = as_2d(q, N_Q, "q")
    f_mass, _, _ = _numeric()
    upper = _stack(f_mass(*q.T, *parameter_values(body, G)), len(q))
    out = np.empty((len(q), N_Q, N_Q))
    iu = np.triu_indices(N_Q)
    out[:, iu[0], iu[1]] = upper
    out[:, iu[1], iu[0]] = upper
    return out[0] if single else out


def bias_forces(q, qdot, body: BodyModel, *, g: float = G) -> np.ndarray:
    """Velocity and gravity terms C(q, qdot) + G(q) of the inverse dynamics, shape (n, 7)."""
    q, single = as_2d(q, N_Q, "q")
    qdot, _ = as_2d(qdot, N_Q, "qdot")
    _check_same(len(q), qdot=qdot)
    _, f_bias, _ = _numeric()
    out = _stack(f_bias(*q.T, *qdot.T, *parameter_values(body, g)), len(q))
    return out[0] if single else out


def inverse_dynamics(q, qdot, qddot, body: BodyModel, *, g: float = G) -> np.ndarray:
    """Generalized forces Q = M(q) qddot + C(q, qdot) + G(q) (eq 14 corrected).

    Parameters
    ----------
    q, qdot, qddot : array_like, shape (n, 7) or (7,)
        Coordinates (m, rad), rates (m/s, rad/s), accelerations (m/s^2, rad/s^2).
    body : BodyModel
    g : float, keyword-only
        Gravitational acceleration (m/s^2).

    Returns
    -------
    ndarray, shape (n, 7)
        Q1, Q2 (N): external force on the body besides gravity; Q3 (N m): its clockwise moment
        about the wrist (the couple on the hand); Q4..Q7 (N m): joint torques. See the module
        docstring for the signs.

    Notes
    -----
    .. math:: Q_i = \\frac{d}{dt}\\frac{\\partial L}{\\partial \\dot x_i}
              - \\frac{\\partial L}{\\partial x_i}, \\quad L = T - V
    """
    q, single = as_2d(q, N_Q, "q")
    qdot, _ = as_2d(qdot, N_Q, "qdot")
    qddot, _ = as_2d(qddot, N_Q, "qddot")
    _check_same(len(q), qdot=qdot, qddot=qddot)
    out = np.einsum("nij,nj->ni", mass_matrix(q, body), qddot) + bias_forces(q, qdot, body, g=g)
    return out[0] if single else out


def forward_dynamics(q, qdot, forces, body: BodyModel, *, g: float = G) -> np.ndarray:
    """Accelerations qddot solving M(q) qddot = Q - C(q, qdot) - G(q), shape (n, 7).

    ``forces`` is Q with the shape and signs of :func:`inverse_dynamics`' result.
    """
    q, single = as_2d(q, N_Q, "q")
    forces, _ = as_2d(forces, N_Q, "forces")
    _check_same(len(q), forces=forces)
    rhs = forces - bias_forces(q, qdot, body, g=g).reshape(len(q), N_Q)
    out = np.linalg.solve(mass_matrix(q, body).reshape(len(q), N_Q, N_Q), rhs[..., None])[..., 0]
    return out[0] if single else out


def energy(q, qdot, body: BodyModel, *, g: float = G) -> tuple[np.ndarray, np.ndarray]:
    """Kinetic and potential energy (J), each shape (n,); V = 0 at y = 0 (eqs 10-12)."""
    q, single = as_2d(q, N_Q, "q")
    qdot, _ = as_2d(qdot, N_Q, "qdot")
    _check_same(len(q), qdot=qdot)
    _, _, f_energy = _numeric()
    kin, pot = _stack(f_energy(*q.T, *qdot.T, *parameter_values(body, g)), len(q)).T
    return (kin[0], pot[0]) if single else (kin, pot)
