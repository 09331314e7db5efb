"""Feasible starting points of the push-off problem, and the scaling of its variables.

Two starts (REPRODUCTION-NOTES §6, §9):

* :func:`feasible_start` from the published tables alone: for a fixed t_c the 168 implicit
  constraints are linear in the coefficients, so :func:`scipy.optimize.linprog` finds the point
  of the coefficient box that maximises the smallest relative margin to every bound (an
  interior point: gradient solvers fail from an LP vertex).
* :func:`fit_start`, the thesis's initial guess: least-squares quintics of one trial's contact
  phase. Nothing is clipped: if the fit breaks a bound, the violations are listed and the
  nearest feasible point (L1 distance in scaled variables, by LP) is returned beside the fit.

Scaled variables z in [0, 1]^43 map each coefficient and t_c from its explicit box
(:class:`Scaling`); the coefficients span five orders of magnitude.
"""

from __future__ import annotations

import pickle
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from vaultlib import smoothing
from vaultlib.optimize import implicit, ritz
from vaultlib.optimize.implicit import ProblemBounds

INTERIOR_MARGIN = 1e-3  # relative margin kept by the projection of a fitted start
SPREAD_MEMO = 8  # calls of spread_complex remembered in a process (each k x 43 floats)
_spread_memo: dict = {}  # (k, max_weight, bounds, generator state) -> (points, state after)


@dataclass(frozen=True)
class Scaling:
    """Affine map between the 43 variables x and z in [0, 1]^43: x = low + z (high - low)."""

    low: np.ndarray
    width: np.ndarray

    @classmethod
    def from_bounds(cls, bounds: ProblemBounds) -> Scaling:
        box = bounds.box()
        return cls(box[:, 0].copy(), box[:, 1] - box[:, 0])

    def to_x(self, z) -> np.ndarray:
        """Variables x (.., 43) from scaled z (.., 43)."""
        return self.low + np.asarray(z, dtype=float) * self.width

    def to_z(self, x) -> np.ndarray:
        """Scaled z (.., 43) from variables x (.., 43)."""
        return (np.asarray(x, dtype=float) - self.low) / self.width


@dataclass(frozen=True)
class StartPoint:
    """A feasible start of the push-off problem.

    Attributes
    ----------
    x : ndarray, shape (43,)
        Feasible variables (coefficients, t_c).
    margin : float
        Smallest relative margin to any bound (fraction of that bound's range; > 0 interior).
    source : str
        ``"lp"`` (tables alone), ``"fit"`` (the fit was feasible) or ``"fit+projection"``.
    fitted : ndarray or None
        The least-squares fit (43,) for fitted starts, as fitted (possibly infeasible).
    violations : tuple of str
        Bounds the fit violates (empty for ``"lp"`` and feasible fits).
    note : str
        One sentence on how the point was obtained.
    """

    x: np.ndarray
    margin: float
    source: str
    fitted: np.ndarray | None = None
    violations: tuple[str, ...] = ()
    note: str = ""


def _check_tc(t_c: float, bounds: ProblemBounds) -> float:
    lo, hi = bounds.t_c
    if not (np.isscalar(t_c) and np.isfinite(t_c) and lo <= t_c <= hi):
        raise ValueError(f"t_c = {t_c!r} s is outside its bounds [{lo:g}, {hi:g}] s")
    return float(t_c)


def lp_rows(t_c: float, bounds: ProblemBounds):
    """Implicit constraints at fixed t_c as G z <= h in scaled coefficients, rows / range."""
    sc = Scaling.from_bounds(bounds)
    a = implicit.linear_rows(t_c)
    low, width = sc.low[:-1], sc.width[:-1]
    lo, hi = bounds.lower[..., None], bounds.upper[..., None]
    lo = np.broadcast_to(lo, (3, 7, len(implicit.FRACTIONS))).ravel()
    hi = np.broadcast_to(hi, (3, 7, len(implicit.FRACTIONS))).ravel()
    rng = hi - lo
    base = a @ low
    aw = a * width / rng[:, None]
    # value - lo >= s rng  and  hi - value >= s rng
    return aw, (base - lo) / rng, (hi - base) / rng


def _margin(x, bounds: ProblemBounds) -> float:
    sc = Scaling.from_bounds(bounds)
    z = sc.to_z(x)[:-1]
    g = implicit.implicit_constraints(x, bounds)
    lo = np.broadcast_to(bounds.lower[..., None], (3, 7, 4)).ravel()
    hi = np.broadcast_to(bounds.upper[..., None], (3, 7, 4)).ravel()
    rel = g / np.concatenate([hi - lo, hi - lo])
    return float(min(rel.min(), z.min(), (1 - z).min()))


def feasible_start(t_c: float, bounds: ProblemBounds | None = None) -> StartPoint:
    """The most interior point of the coefficient box meeting every implicit bound at t_c.

    Parameters
    ----------
    t_c : float
        Contact time (s), within ``bounds.t_c``.
    bounds : ProblemBounds, optional
        Default: Tables IV.4 and IV.5.

    Returns
    -------
    StartPoint
        ``margin`` is the common relative margin maximised by the LP.

    Raises
    ------
    ValueError
        If t_c is outside its range, a bound pair has min > max, or no point of the box meets
        the implicit bounds (the message lists the constraints short at the best compromise).
    """
    b = ProblemBounds.thesis() if bounds is None else bounds
    b.check()
    t_c = _check_tc(t_c, b)
    return _max_margin(t_c, b, lp_rows(t_c, b), Scaling.from_bounds(b))


def _max_margin(t_c: float, b: ProblemBounds, rows, sc: Scaling) -> StartPoint:
    """:func:`feasible_start` on checked inputs, given ``lp_rows(t_c, b)`` and b's scaling."""
    aw, up_lo, up_hi = rows
    n = aw.shape[1]
    eye = np.eye(n)
    ones = np.ones((len(aw), 1))
    a_ub = np.block([[-aw, ones], [aw, ones], [-eye, np.ones((n, 1))], [eye, np.ones((n, 1))]])
    b_ub = np.concatenate([up_lo, up_hi, np.zeros(n), np.ones(n)])
    cost = np.zeros(n + 1)
    cost[-1] = -1.0
    res = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=[(0, 1)] * n + [(None, 0.5)], method="highs")
    if res.status != 0:
        raise ValueError(f"feasible_start: linprog failed at t_c = {t_c:g} s: {res.message}")
    z = np.append(res.x[:n], (t_c - b.t_c[0]) / (b.t_c[1] - b.t_c[0]) if b.t_c[1] > b.t_c[0] else 0)
    x = np.append(sc.to_x(z)[:-1], t_c)
    if res.x[-1] < 0:
        bad = implicit.violations(x, b)
        raise ValueError(
            f"infeasible bounds at t_c = {t_c:g} s: no coefficients in the Table IV.5 box meet "
            f"the implicit bounds; at the best compromise: {'; '.join(bad)}"
        )
    return StartPoint(x, float(res.x[-1]), "lp", note=f"LP interior point at t_c = {t_c:g} s")


def fit_trial(trial, *, cutoff: float | None = 6.0) -> np.ndarray:
    """Least-squares quintics of a trial's contact phase: the 43 variables (coefs, t_c).

    Coordinates from :func:`vaultlib.smoothing.smooth_trial` (every angle unwrapped, smoothed
    over the whole trial by a dual-pass 2nd-order Butterworth low-pass at ``cutoff`` Hz;
    ``cutoff=None``: no smoothing), then fitted on the contact rows with time from hand
    contact; t_c = takeoff time - hand-contact time.
    """
    q = smoothing.smooth_trial(trial, cutoff=cutoff).q
    rows = trial.contact
    t = trial.time[rows] - trial.event_time("hand_contact")
    t_c = trial.event_time("takeoff") - trial.event_time("hand_contact")
    return ritz.pack(ritz.fit(t, q[rows]), t_c)


def project(x, bounds: ProblemBounds | None = None, *, margin: float = INTERIOR_MARGIN):
    """Nearest point (L1 in scaled coefficients, t_c fixed) meeting every bound with a margin.

    Returns the feasible 43-vector; ValueError if none exists at that t_c.
    """
    b = ProblemBounds.thesis() if bounds is None else bounds
    b.check()
    x = np.asarray(x, dtype=float)
    t_c = _check_tc(float(x[-1]), b)
    aw, up_lo, up_hi = lp_rows(t_c, b)
    n = aw.shape[1]
    z0 = Scaling.from_bounds(b).to_z(x)[:-1]
    eye = np.eye(n)
    zero = np.zeros((len(aw), n))
    # variables (z, u), u >= |z - z0|
    a_ub = np.block([[-aw, zero], [aw, zero], [eye, -eye], [-eye, -eye]])
    b_ub = np.concatenate([up_lo - margin, up_hi - margin, z0, -z0])
    cost = np.concatenate([np.zeros(n), np.ones(n)])
    res = linprog(
        cost, A_ub=a_ub, b_ub=b_ub, bounds=[(margin, 1 - margin)] * n + [(0, None)] * n,
        method="highs",
    )  # fmt: skip
    if res.status != 0:
        raise ValueError(f"project: no point meets every bound at t_c = {t_c:g} s ({res.message})")
    z = np.append(res.x[:n], 0.0)
    return np.append(Scaling.from_bounds(b).to_x(z)[:-1], t_c)


def fit_start(trial, bounds: ProblemBounds | None = None, *, cutoff: float = 6.0) -> StartPoint:
    """The thesis's initial guess: quintic fits of ``trial``'s contact phase, made feasible.

    If the fit violates a bound it is **not** clipped and no bound is widened: the violations
    are listed in ``violations`` and ``x`` is the nearest feasible point (:func:`project`).

    Raises
    ------
    ValueError
        If the trial's contact time is outside the t_c range (the message gives both).
    """
    b = ProblemBounds.thesis() if bounds is None else bounds
    fitted = fit_trial(trial, cutoff=cutoff)
    _check_tc(float(fitted[-1]), b)
    bad = tuple(implicit.violations(fitted, b))
    if not bad:
        return StartPoint(fitted, _margin(fitted, b), "fit", fitted.copy(), (), "fit is feasible")
    x = project(fitted, b)
    note = (
        f"the least-squares fit of {trial.name} violates {len(bad)} bound(s); x is the nearest "
        "feasible point (L1 in scaled coefficients, same t_c), no bound widened"
    )
    return StartPoint(x, _margin(x, b), "fit+projection", fitted.copy(), bad, note)


def spread_complex(
    k: int,
    bounds: ProblemBounds | None = None,
    *,
    seed: int | np.random.Generator,
    max_weight: float = 0.99,
) -> np.ndarray:
    """k feasible points spread over the feasible set: an initial complex for Box's method.

    Box's own generation (uniform draws in the box, each infeasible one retracted halfway to
    the centroid of those accepted) keeps almost nothing of its spread on this problem: nearly
    every draw violates some of the 168 implicit bounds, so the complex collapses around its
    first vertex. Here each point is drawn inside the feasible set instead.

    Parameters
    ----------
    k : int
        Number of points, >= 1.
    bounds : ProblemBounds, optional
        Default: Tables IV.4 and IV.5.
    seed : int or numpy.random.Generator, keyword-only
        Seed of ``numpy.random.default_rng`` (a Generator is used as is and advanced).
    max_weight : float, keyword-only
        Largest weight of the boundary point in the convex combination, in (0, 1): the points
        keep at least (1 - max_weight) of the interior point's margin.

    Returns
    -------
    ndarray, shape (k, 43)
        Variables (coefficients coordinate-major, t_c in s), each strictly inside every bound.

    Notes
    -----
    For point j: t_c is drawn uniformly in its range; at that t_c the feasible set of the
    scaled coefficients z (box [0, 1]^42 and the implicit rows, linear at fixed t_c) is a
    convex polytope P. A linear program with a random objective c ~ N(0, I) gives a boundary
    point z_b of P (a vertex), :func:`feasible_start` its max-margin interior point z_i, and

    .. math:: z = w z_b + (1 - w) z_i, \\qquad w \\sim U(0, w_{max}),

    lies in P by convexity with a strictly positive margin. 2k small LPs (~3 ms each).

    The same call (k, bounds, max_weight and the generator's state) within one process is
    answered from memory (the last :data:`SPREAD_MEMO` calls): the same points (a copy) and
    the generator left in the same state as a fresh computation (chapter 4 draws the same
    initial complexes for both readings). The memory is the process's: it never outlives
    the code that filled it.

    Examples
    --------
    >>> pts = spread_complex(3, seed=0)
    >>> pts.shape, all(implicit.violations(p) == [] for p in pts)
    ((3, 43), True)
    """
    if int(k) != k or k < 1:
        raise ValueError(f"k: must be a positive integer, got {k}")
    if not 0 < max_weight < 1:
        raise ValueError(f"max_weight: must be in (0, 1), got {max_weight}")
    b = ProblemBounds.thesis() if bounds is None else bounds
    b.check()
    rng = np.random.default_rng(seed)
    key = (int(k), float(max_weight), _bounds_key(b), pickle.dumps(rng.bit_generator.state))
    if key in _spread_memo:
        out, state = _spread_memo[key]
        rng.bit_generator.state = state
        return out.copy()
    lo_tc, hi_tc = b.t_c
    out = np.empty((int(k), ritz.N_VARS))
    for j in range(int(k)):
        t_c = float(lo_tc + rng.uniform() * (hi_tc - lo_tc))
        out[j] = _spread_point(t_c, b, rng, max_weight)
    while len(_spread_memo) >= SPREAD_MEMO:
        del _spread_memo[next(iter(_spread_memo))]  # the oldest
    _spread_memo[key] = (out.copy(), rng.bit_generator.state)
    return out


def _bounds_key(b: ProblemBounds) -> tuple:
    """Every number of b, exactly (shapes and bytes), as a hashable key."""
    arrays = (b.lower, b.upper, b.coef_lower, b.coef_upper, b.t_c)
    return tuple((np.shape(a), np.asarray(a, dtype=float).tobytes()) for a in arrays)


def _spread_point(t_c: float, b: ProblemBounds, rng: np.random.Generator, max_weight: float):
    """One feasible point at t_c: a random LP vertex mixed with the max-margin point."""
    sc = Scaling.from_bounds(b)
    rows = lp_rows(t_c, b)
    z_i = sc.to_z(_max_margin(_check_tc(t_c, b), b, rows, sc).x)[:-1]
    aw, up_lo, up_hi = rows
    cost = rng.standard_normal(aw.shape[1])
    res = linprog(
        cost, A_ub=np.vstack([-aw, aw]), b_ub=np.concatenate([up_lo, up_hi]),
        bounds=[(0, 1)] * aw.shape[1], method="highs",
    )  # fmt: skip
    if res.status != 0:
        raise ValueError(f"spread point: linprog failed at t_c = {t_c:g} s: {res.message}")
    w = rng.uniform(0.0, max_weight)
    z = w * res.x + (1.0 - w) * z_i
    return np.append(sc.to_x(np.append(z, 0.0))[:-1], t_c)


def spread_starts(
    n: int,
    bounds: ProblemBounds | None = None,
    *,
    seed: int = 0,
    max_weight: float = 0.9,
) -> np.ndarray:
    """n feasible starts spread over the contact-time range and the LP-feasible set.

    Parameters
    ----------
    n : int
        Number of starts, >= 1.
    bounds : ProblemBounds, optional
        Default: Tables IV.4 and IV.5.
    seed : int, keyword-only
        Start j draws from the j-th child of ``numpy.random.SeedSequence(seed)`` only, so each
        start is the same whoever computes it (in whatever order, on whichever process).
    max_weight : float, keyword-only
        Largest weight of the random LP vertex, in (0, 1) (as in :func:`spread_complex`).

    Returns
    -------
    ndarray, shape (n, 43)
        Variables (coefficients, t_c in s), each strictly inside every bound.

    Notes
    -----
    The contact times are stratified: start j draws t_c uniformly in the j-th of n equal
    slices of the t_c range, so the starts cover the range evenly; its coefficients are a
    random LP vertex of the feasible polytope at that t_c mixed with the polytope's most
    interior point (:func:`spread_complex`'s construction, weight ~ U(0, max_weight)).

    Examples
    --------
    >>> x = spread_starts(4, seed=0)
    >>> bool(np.all(np.diff(x[:, -1]) > 0)), all(implicit.violations(p) == [] for p in x)
    (True, True)
    """
    if int(n) != n or n < 1:
        raise ValueError(f"n: must be a positive integer, got {n}")
    if not 0 < max_weight < 1:
        raise ValueError(f"max_weight: must be in (0, 1), got {max_weight}")
    b = ProblemBounds.thesis() if bounds is None else bounds
    b.check()
    lo_tc, hi_tc = b.t_c
    out = np.empty((int(n), ritz.N_VARS))
    for j, child in enumerate(np.random.SeedSequence(seed).spawn(int(n))):
        rng = np.random.default_rng(child)
        t_c = float(lo_tc + (j + rng.uniform()) / n * (hi_tc - lo_tc))
        out[j] = _spread_point(t_c, b, rng, max_weight)
    return out
