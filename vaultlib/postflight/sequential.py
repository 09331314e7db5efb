"""The thesis's postflight simulation: 9 sequential Complex optimizations (eqs 44-47).

The predicted flight time is divided into ``n_intervals`` equal steps. Step j (j = 1 .. N-1)
takes three consecutive states: point 1, fixed (the take-off state, then the previous step's
optimum); point 3, taken from a reference trial's postflight (the last step: the terminal,
stretched landing state); point 2, the unknown, found by Box's Complex so that its CM lies on
the projectile path of the take-off (eqs 45-46) and its angular momentum, with velocities by
central differences, matches the take-off's (eq 44). Every choice the thesis left to its
operator is a keyword with its default stated. The exact free flight is in
:mod:`vaultlib.postflight.exact`; :mod:`vaultlib.postflight.report` replays this solution
exactly and puts the two side by side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vaultlib import thesis
from vaultlib.complex import minimize_complex
from vaultlib.constants import G
from vaultlib.kinematics import (
    angular_momentum,
    center_of_mass,
    center_of_mass_and_angular_momentum,
    center_of_mass_velocity,
)
from vaultlib.postflight.somersault import forearm_turns, trunk_turns
from vaultlib.segments import BodyModel, thesis_body

__all__ = ["SequentialResult", "sequential_postflight"]

POINT3 = ("normalized_time", "interpolated", "nearest_cm", "best_fit")
INIT = ("reference", "random")
_DELTA = 1e-6  # the Complex's reset distance inside a bound (its default); boxes must exceed 2x


@dataclass(frozen=True, eq=False)
class SequentialResult:
    """Outcome of :func:`sequential_postflight` (N = n_intervals).

    Attributes
    ----------
    t : ndarray, shape (N+1,)
        Times from take-off (s), k T / N.
    q, qdot : ndarray, shape (N+1, 7)
        States; qdot by central differences inside, the take-off rates at k = 0 and a
        backward difference at k = N.
    J : ndarray, shape (N-1,)
        Eq 44 at each step's optimum.
    H, cm, cm_path : ndarray, shapes (N+1,), (N+1, 2), (N+1, 2)
        Achieved angular momentum (kg m^2/s), CM (m) and the projectile path (m).
    results : tuple of OptimizeResult
        The Complex's result of each step.
    checks : dict
        ``inside_positions`` (N+1,) and ``inside_velocities`` (N+1,) bool against the bounds,
        ``inside_half_steps`` (N,) bool for (q_k+1 - q_k)/dt, ``cm_error`` (N+1,) m,
        ``max_cm_error`` m, ``h_target``, ``relaxed`` (list of (step, coordinate) where the
        velocity box was empty and only position bounds held), ``turns`` (trunk
        somersaults, :func:`vaultlib.postflight.trunk_turns`), ``forearm_turns`` (x3's).
    options : dict
        The operator choices used.
    """

    t: np.ndarray
    q: np.ndarray
    qdot: np.ndarray
    J: np.ndarray
    H: np.ndarray
    cm: np.ndarray
    cm_path: np.ndarray
    results: tuple
    checks: dict
    options: dict


def _bounds(bounds) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = thesis.postflight_bounds() if bounds is None else bounds
    lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
    if lo.shape != (2, 7) or hi.shape != (2, 7):
        raise ValueError(f"bounds: expected (lower, upper) of shape (2, 7), got {lo.shape}")
    bad = np.argwhere(~(hi - lo > 2 * _DELTA))
    if bad.size:
        raise ValueError(f"bounds: need lower < upper; violated at (row, x) {bad.tolist()}")
    return lo, hi


def _check(takeoff_q, takeoff_qdot, reference_q, reference_t, t_flight, n_intervals):
    q0, qd0 = (np.array(a, dtype=float) for a in (takeoff_q, takeoff_qdot))
    for name, a in (("takeoff_q", q0), ("takeoff_qdot", qd0)):
        if a.shape != (7,) or not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: expected 7 finite values, got shape {a.shape}")
    if not (np.isfinite(t_flight) and t_flight > 0):
        raise ValueError(f"t_flight: must be a positive time (s), got {t_flight}")
    if int(n_intervals) != n_intervals or n_intervals < 2:
        raise ValueError(f"n_intervals: must be an integer >= 2, got {n_intervals}")
    ref_q, ref_t = np.array(reference_q, dtype=float), np.array(reference_t, dtype=float)
    if ref_q.ndim != 2 or ref_q.shape[1] != 7 or not np.all(np.isfinite(ref_q)):
        raise ValueError(f"reference_q: expected finite (m, 7), got shape {ref_q.shape}")
    if len(ref_q) < n_intervals + 1:
        raise ValueError(
            f"reference_q: too short, {len(ref_q)} frames for {n_intervals + 1} states"
        )
    if ref_t.shape != (len(ref_q),) or not np.all(np.diff(ref_t) > 0):
        raise ValueError(f"reference_t: need {len(ref_q)} strictly increasing times")
    return q0, qd0, ref_q, ref_t


def _picker(ref_q, ref_t, body, path, mode):
    """Point-3 selection: pick(k, u, last, score) -> (state (7,), frame index)."""
    u_ref = (ref_t - ref_t[0]) / (ref_t[-1] - ref_t[0])
    ref_cm = center_of_mass(ref_q, body)
    shifted = ref_cm - ref_cm[0] + path(0.0)

    def pick(k, u, last, score=None):
        if mode == "interpolated":
            return np.array([np.interp(u, u_ref, c) for c in ref_q.T]), -1
        if mode == "normalized_time" or (mode == "best_fit" and score is None):
            i = int(np.argmin(np.abs(u_ref - u)))
        elif mode == "nearest_cm":  # searched after the frame last chosen (time runs forward)
            first = min(last + 1, len(ref_q) - 1)
            i = first + int(np.argmin(np.linalg.norm(shifted[first:] - path(k), axis=1)))
        else:  # best_fit: the frame (from the one last chosen on) that best fits eq 44
            first = min(last, len(ref_q) - 1)
            i = first + int(np.argmin(score(ref_q[first:])))
        return ref_q[i].copy(), i

    return pick


def _box(q1, q3, lo, hi, dt, step, relaxed):
    """Box of the middle state: positions, and half-step velocities from q1 and to q3."""
    low = np.maximum.reduce([lo[0], q1 + lo[1] * dt, q3 - hi[1] * dt])
    high = np.minimum.reduce([hi[0], q1 + hi[1] * dt, q3 - lo[1] * dt])
    for i in np.flatnonzero(~(high - low > 4 * _DELTA)):
        relaxed.append((step, int(i)))
        low[i], high[i] = lo[0, i], hi[0, i]
    return low, high


def sequential_postflight(
    takeoff_q,
    takeoff_qdot,
    reference_q,
    reference_t,
    *,
    t_flight: float,
    h_target: float | None = None,
    cm0=None,
    v0=None,
    body: BodyModel | None = None,
    bounds=None,
    n_intervals: int = 10,
    point3: str = "normalized_time",
    point3_on_path: bool = True,
    init: str = "reference",
    variables=tuple(range(7)),
    terminal=None,
    final_halfwidth: float | None = None,
    weights=(1.0, 1.0, 1.0),
    restarts: int = 2,
    seed: int | np.random.Generator = 0,
    complex_options: dict | None = None,
    g: float = G,
) -> SequentialResult:
    """Reconstruct the postflight by the thesis's sequential Complex optimizations.

    Parameters
    ----------
    takeoff_q, takeoff_qdot : array_like, shape (7,)
        The take-off state (the push-off's final state), point 1 of the first step.
    reference_q : array_like, shape (m, 7)
        The reference trial's postflight, take-off to landing (the thesis used trial 2),
        m >= n_intervals + 1.
    reference_t : array_like, shape (m,)
        Its times (s); only normalized time (t - t0) / (t_end - t0) is used.
    t_flight : float, keyword-only
        Predicted postflight time T_psf (s), e.g. :func:`vaultlib.postflight.landing_time`.
    h_target : float, optional
        AMOPT (kg m^2/s); default the take-off state's angular momentum about the CM.
    cm0, v0 : array_like, shape (2,), optional
        Initial CM position (m) and velocity (m/s) of eqs 45-46; default the take-off state's.
    body : BodyModel, optional
        Default :func:`vaultlib.segments.thesis_body`.
    bounds : (lower, upper), each (2, 7), optional
        Rows positions and velocities; default Table IV.8 (:func:`thesis.postflight_bounds`);
        for one's own data see :func:`vaultlib.postflight.report.derived_bounds`.
    n_intervals : int
        Number of equal time steps N (thesis: 10, giving 9 optimizations).
    point3 : {"normalized_time", "interpolated", "nearest_cm", "best_fit"}
        How point 3 is taken from the reference: the frame nearest in normalized time
        (default), linear interpolation at that time, the frame (after the one last chosen)
        whose CM, the reference path moved to start at cm0, is nearest the predicted CM, or
        the frame (from the one last chosen on) for which eq 44 at point 2's first value is
        smallest. The thesis says only "based on the point's approximation to the predicted
        value".
    point3_on_path : bool
        Translate each point 3 (and the terminal state) so its CM lies on the predicted path
        (default True; the somersault and joint angles are kept as in the reference).
    init : {"reference", "random"}
        Point 2's first vertex: the state chosen as point 3 in the previous step (the first
        step: chosen like point 3), clipped into the box, as in the thesis (default); or a
        random vertex drawn by the Complex from the seed.
    variables : sequence of int
        Indices of the middle state's coordinates optimized (default all 7); the others keep
        their initial value.
    terminal : array_like, shape (7,), optional
        The final (stretched landing) state; default the reference's last frame, its
        landing position (moved onto the path if ``point3_on_path``).
    final_halfwidth : float, optional
        If given, the last step's box is narrowed to +/- this (m or rad) around its initial
        value (the thesis's "narrow bounds" of the last interval); default None, the terminal
        state being fixed already.
    weights : (float, float, float)
        Weights of |XCMOPT - XCMCAL|, |YCMOPT - YCMCAL|, |AMOPT - AMCAL|; (1, 1, 1) as printed.
    restarts : int
        Restarts of the Complex from the best point of the last run, with new random
        vertices, at most this many, stopping at the first that does not improve (the
        thesis's operator restarted it interactively); default 2.
    seed : int or numpy.random.Generator
        One generator for all steps and restarts, advanced in turn.
    complex_options : dict, optional
        Extra keywords of :func:`vaultlib.complex.minimize_complex` (default
        ``{"maxiter": 1500, "beta": 1e-5}``).
    g : float
        Gravitational acceleration (m/s^2).

    Returns
    -------
    SequentialResult

    Notes
    -----
    The middle state's box is the position bounds intersected with the velocity bounds on the
    half steps (q2 - q1)/dt and (q3 - q2)/dt: the velocity bounds are explicit bounds on q2.
    Where that box is empty for a coordinate only its position bounds are kept (recorded in
    ``checks["relaxed"]``). The angular momentum of point 2 uses the central difference
    (q3 - q1) / (2 dt), which does not depend on q2: q2 changes AMCAL through the
    configuration only, and x3 of q2 enters neither term of eq 44.
    """
    q0, qd0, ref_q, ref_t = _check(
        takeoff_q, takeoff_qdot, reference_q, reference_t, t_flight, n_intervals
    )
    for name, value, choices in (("point3", point3, POINT3), ("init", init, INIT)):
        if value not in choices:
            raise ValueError(f"{name}: must be one of {choices}, got {value!r}")
    var = np.array(variables, dtype=int).reshape(-1)
    if var.size == 0 or len(set(var.tolist())) != var.size or var.min() < 0 or var.max() > 6:
        raise ValueError(f"variables: distinct indices in 0..6 expected, got {variables!r}")
    w = np.array(weights, dtype=float)
    if w.shape != (3,) or not np.all(w >= 0):
        raise ValueError(f"weights: three non-negative numbers expected, got {weights!r}")
    body = thesis_body() if body is None else body
    lo, hi = _bounds(bounds)
    n = int(n_intervals)
    dt = float(t_flight) / n
    h = float(angular_momentum(q0, qd0, body)) if h_target is None else float(h_target)
    c0 = center_of_mass(q0, body) if cm0 is None else np.asarray(cm0, dtype=float)
    u0 = center_of_mass_velocity(q0, qd0, body) if v0 is None else np.asarray(v0, dtype=float)

    def path(k):
        s = k * dt
        return c0 + u0 * s - np.array([0.0, 0.5 * g * s**2])

    base_pick = _picker(ref_q, ref_t, body, path, point3)
    last = [0]

    def pick(k, score=None):
        if k == n:  # the stretched landing state: given, or the reference's landing frame
            q = ref_q[-1].copy() if terminal is None else np.array(terminal, float).reshape(7)
        else:
            q, last[0] = base_pick(k, k / n, last[0], score)
        if point3_on_path:
            q[:2] += path(k) - center_of_mass(q, body)
        return q

    def eq44(Q, qd, target):
        cm, am = center_of_mass_and_angular_momentum(Q, qd, body)
        d = np.abs(cm - target)
        am = np.abs(am - h)
        return w[0] * d[:, 0] + w[1] * d[:, 1] + w[2] * am

    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    opts = {"maxiter": 1500, "beta": 1e-5} | dict(complex_options or {})
    states = np.zeros((n + 1, 7))
    states[0] = q0
    guess = pick(1)
    relaxed, J, results = [], np.zeros(n - 1), []
    for j in range(1, n):
        q1, target = states[j - 1], path(j)

        def score(cands, q1=q1, guess=guess, target=target):  # point 3 = "best_fit"
            qd = (cands - q1) / (2 * dt)
            return eq44(np.tile(guess, (len(cands), 1)), qd, target)

        q3 = pick(j + 1, score if point3 == "best_fit" else None)
        qd_mid = (q3 - q1) / (2 * dt)
        low, high = _box(q1, q3, lo, hi, dt, j, relaxed)
        if j == n - 1 and final_halfwidth is not None:
            low = np.maximum(low, guess - final_halfwidth)
            high = np.minimum(high, guess + final_halfwidth)
        x_init = np.clip(guess, low, high)

        def fun(X, x_init=x_init, qd_mid=qd_mid, target=target):
            Q = np.tile(x_init, (len(X), 1))
            Q[:, var] = X
            return eq44(Q, np.tile(qd_mid, (len(X), 1)), target)

        box = np.column_stack([low[var], high[var]])
        x_start = x_init[var] if init == "reference" else None
        best = None
        for _ in range(int(restarts) + 1):  # the thesis's restarts from the best point
            res = minimize_complex(fun, box, x0=x_start, seed=rng, vectorized=True, **opts)
            if best is not None and res.fun >= best.fun:
                break
            best, x_start = res, res.x
        results.append(best)
        res = best
        states[j] = x_init
        states[j, var] = res.x
        J[j - 1], guess = res.fun, q3
    states[n] = guess
    return _finish(states, dt, qd0, h, path, lo, hi, J, results, relaxed, body, {
        "n_intervals": n, "point3": point3, "point3_on_path": point3_on_path, "init": init,
        "variables": var.tolist(), "terminal": "reference" if terminal is None else "given",
        "final_halfwidth": final_halfwidth, "weights": w.tolist(), "complex_options": opts,
        "restarts": restarts,
        "bounds": "Table IV.8" if bounds is None else "given",
    })  # fmt: skip


def _finish(q, dt, qd0, h, path, lo, hi, J, results, relaxed, body, options):
    n = len(q) - 1
    qdot = np.zeros_like(q)
    qdot[0] = qd0
    qdot[1:-1] = (q[2:] - q[:-2]) / (2 * dt)
    qdot[-1] = (q[-1] - q[-2]) / dt
    half = np.diff(q, axis=0) / dt
    cm = center_of_mass(q, body)
    cm_path = np.array([path(k) for k in range(n + 1)])
    err = np.linalg.norm(cm - cm_path, axis=1)
    checks = {
        "inside_positions": np.all((q >= lo[0]) & (q <= hi[0]), axis=1),
        "inside_velocities": np.all((qdot >= lo[1]) & (qdot <= hi[1]), axis=1),
        "inside_half_steps": np.all((half >= lo[1]) & (half <= hi[1]), axis=1),
        "cm_error": err,
        "max_cm_error": float(err.max()),
        "h_target": h,
        "relaxed": relaxed,
        "turns": trunk_turns(q),
        "forearm_turns": forearm_turns(q),
    }
    return SequentialResult(
        t=np.arange(n + 1) * dt, q=q, qdot=qdot, J=J, H=angular_momentum(q, qdot, body),
        cm=cm, cm_path=cm_path, results=tuple(results), checks=checks, options=options,
    )  # fmt: skip
