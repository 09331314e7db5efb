"""Ritz representation of the horse-contact phase (Gervais 1986, eqs 36-37 and 41-43).

Each of the seven generalized coordinates is a polynomial of time t (s) from hand contact,
x_k(t) = a_k0 + a_k1 t + ... + a_k5 t^5, so the push-off is described by a (7, 6) array of
coefficients (row = coordinate x1..x7, column = power 0..5, the layout of Table IV.5) and the
contact time t_c. The optimizer's 43 variables are these 42 coefficients, coordinate-major,
followed by t_c: x = (a_10..a_15, a_20..a_25, ..., a_70..a_75, t_c). That is the order of the
thesis's implicit-variable formulas (eqs 41-43: coefficient j of coordinate k is variable
6 (k - 1) + j). Integrals over the contact use 4-point Gauss-Legendre quadrature.

Thin wrappers over :mod:`numpy.polynomial.polynomial` and
:func:`numpy.polynomial.legendre.leggauss`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.polynomial import legendre as npleg
from numpy.polynomial import polynomial as nppoly

N_COORDS = 7  # generalized coordinates
DEGREE = 5  # degree of the thesis's polynomials (eq 37)
N_VARS = N_COORDS * (DEGREE + 1) + 1  # 43 optimization variables
IMPLICIT_FRACTIONS = (0.25, 0.5, 0.75, 1.0)  # of t_c, the implicit-constraint times (eqs 41-43)


def _check_coefs(coefs) -> np.ndarray:
    c = np.asarray(coefs, dtype=float)
    if c.ndim != 2 or c.shape[0] != N_COORDS or c.shape[1] < 1:
        raise ValueError(f"coefs must have shape ({N_COORDS}, degree + 1), got {c.shape}")
    if not np.isfinite(c).all():
        raise ValueError("coefs must be finite")
    return c


def _check_tc(t_c) -> float:
    tc = float(t_c) if np.ndim(t_c) == 0 else np.nan
    if not np.isfinite(tc) or tc <= 0:
        raise ValueError(f"t_c must be a positive contact time (s), got {t_c!r}")
    return tc


def evaluate(coefs, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Coordinates, rates and accelerations of the polynomial trajectories.

    Parameters
    ----------
    coefs : array_like, shape (7, degree + 1)
        Polynomial coefficients, row k = coordinate x_(k+1), column j = power t^j
        (units of the coordinate per s^j).
    t : array_like, shape (n,) or scalar
        Time from hand contact (s).

    Returns
    -------
    q, qdot, qddot : ndarray, each shape (n, 7) (or (7,) for scalar ``t``)
        x (m, rad), xdot (m/s, rad/s), xddot (m/s^2, rad/s^2).

    Examples
    --------
    >>> c = np.zeros((7, 6)); c[2, 1] = 2.0  # x3 = 2 t
    >>> q, qd, qdd = evaluate(c, [0.0, 0.5])
    >>> q[:, 2].tolist(), qd[:, 2].tolist(), qdd[:, 2].tolist()
    ([0.0, 1.0], [2.0, 2.0], [0.0, 0.0])
    """
    c = _check_coefs(coefs).T  # (degree + 1, 7): numpy's coefficient axis first
    t = np.asarray(t, dtype=float)
    if t.ndim > 1:
        raise ValueError(f"t must be a scalar or 1-D array of times (s), got shape {t.shape}")
    out = tuple(nppoly.polyval(t, nppoly.polyder(c, k, axis=0)).T for k in range(3))
    return out  # polyval gives (7,) for scalar t and (7, n) -> transposed (n, 7) otherwise


def fit(t, q, *, degree: int = DEGREE) -> np.ndarray:
    """Least-squares polynomial fit of each coordinate (the thesis's initial guess).

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing times from hand contact (s).
    q : array_like, shape (n, 7)
        Generalized coordinates at those times (m, rad).
    degree : int, keyword-only
        Polynomial degree (5 in the thesis); needs n > degree.

    Returns
    -------
    ndarray, shape (7, degree + 1)
        Coefficients, row = coordinate, column = power (see :func:`evaluate`).
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if not isinstance(degree, int | np.integer) or degree < 0:
        raise ValueError(f"degree must be a non-negative integer, got {degree!r}")
    if t.ndim != 1:
        raise ValueError(f"t must be 1-D, got shape {t.shape}")
    if q.shape != (len(t), N_COORDS):
        raise ValueError(f"q must have shape ({len(t)}, {N_COORDS}) to match t, got {q.shape}")
    if len(t) <= degree:
        raise ValueError(f"fit needs more than degree = {degree} points, got {len(t)}")
    if not np.isfinite(t).all():
        raise ValueError("t contains NaN or infinite values")
    bad = ~np.isfinite(q)
    if bad.any():
        rows, cols = np.nonzero(bad)
        raise ValueError(
            f"q contains NaN or infinite values (first at row {rows[0]}, x{cols[0] + 1})"
        )
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must be strictly increasing")
    return nppoly.polyfit(t, q, degree).T


def gauss_legendre(t_c: float, n: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes (s) and weights (s) on [0, t_c].

    Exact for polynomials of degree up to 2n - 1 (7 for the thesis's four points).
    """
    tc = _check_tc(t_c)
    if not isinstance(n, int | np.integer) or n < 1:
        raise ValueError(f"n must be a positive integer number of nodes, got {n!r}")
    x, w = npleg.leggauss(n)
    return 0.5 * tc * (x + 1.0), 0.5 * tc * w


def impulse(f: Callable[[np.ndarray], np.ndarray], t_c: float, n: int = 4) -> np.ndarray:
    """Integral of f over [0, t_c] by n-point Gauss-Legendre quadrature.

    Parameters
    ----------
    f : callable
        Vectorized function of time: ``f(nodes)`` with nodes of shape (n,) returns an array
        with time along axis 0, shape (n, ...) (e.g. generalized forces (n, 7)).
    t_c : float
        Contact time (s).
    n : int
        Number of quadrature nodes (4 in the thesis).

    Returns
    -------
    ndarray, shape (...)
        The integral (units of f times s; N s for forces).
    """
    nodes, weights = gauss_legendre(t_c, n)
    values = np.asarray(f(nodes), dtype=float)
    if values.ndim == 0 or values.shape[0] != len(nodes):
        raise ValueError(f"f must return time along axis 0 ({len(nodes)} rows), got {values.shape}")
    return np.tensordot(weights, values, axes=(0, 0))


def implicit_points(t_c: float) -> np.ndarray:
    """Times (s) of the implicit constraints: 0.25, 0.5, 0.75 and 1.0 x t_c (eqs 41-43)."""
    return np.asarray(IMPLICIT_FRACTIONS) * _check_tc(t_c)


def pack(coefs, t_c: float) -> np.ndarray:
    """The 43-vector of optimization variables: coefficients coordinate-major, then t_c."""
    c = _check_coefs(coefs)
    if c.shape != (N_COORDS, DEGREE + 1):
        raise ValueError(f"coefs must have shape ({N_COORDS}, {DEGREE + 1}), got {c.shape}")
    return np.append(c.ravel(), _check_tc(t_c))


def unpack(x) -> tuple[np.ndarray, float | np.ndarray]:
    """Inverse of :func:`pack`: (coefficients (7, 6), t_c) from the 43-vector (copies).

    A population of shape (k, 43) gives coefficients (k, 7, 6) and t_c (k,). No bounds are
    checked here (the optimizer may probe any point).
    """
    x = np.asarray(x, dtype=float)
    if x.ndim not in (1, 2) or x.shape[-1] != N_VARS:
        raise ValueError(f"x must have shape ({N_VARS},) or (k, {N_VARS}), got {x.shape}")
    coefs = x[..., :-1].reshape(*x.shape[:-1], N_COORDS, DEGREE + 1).copy()
    t_c = x[..., -1].copy() if x.ndim == 2 else float(x[-1])
    return coefs, t_c
