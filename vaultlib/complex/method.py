"""Box's Complex search itself (Richardson and Kuester's Algorithm 454)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.optimize import OptimizeResult

from vaultlib.complex.setup import (
    _MAX_HALVINGS,
    _box_vertices,
    _check_initial,
    _check_inputs,
    _Problem,
    _progress_sink,
    _toward,
)

_MESSAGES = {
    0: "converged: spread of the vertex values <= beta for gamma consecutive iterations",
    1: "maximum number of iterations reached",
    2: "stalled: a point near the centroid of the other vertices is still the worst",
    3: "no feasible point found on the segment towards the centroid (non-convex region?)",
    4: "stopped by callback",
}


def minimize_complex(
    fun: Callable,
    bounds,
    constraints: Callable | None = None,
    x0=None,
    *,
    seed: int | np.random.Generator = 0,
    k: int | None = None,
    alpha: float = 1.3,
    beta: float = 1e-6,
    gamma: int = 5,
    delta: float = 1e-6,
    maxiter: int | None = None,
    vectorized: bool = False,
    callback: Callable | None = None,
    progress: bool | int | Callable[[str], object] = False,
    initial=None,
) -> OptimizeResult:
    """Minimize ``fun`` subject to explicit bounds and implicit constraints by Box's Complex.

    Parameters
    ----------
    fun : callable
        Objective. ``fun(x)`` with x of shape (n,) returns a float; with ``vectorized=True``,
        ``fun(X)`` with X of shape (m, n) returns shape (m,). It is evaluated only at points
        that satisfy every explicit and implicit constraint, and must return finite values.
    bounds : array_like, shape (n, 2)
        Explicit constraints ``low <= x <= high``, finite, with ``high - low > 2 delta``.
    constraints : callable, optional
        Implicit constraints, feasible where every component is >= 0: ``constraints(x)``,
        (n,) -> (p,); vectorized, (m, n) -> (m, p). NaN counts as violated.
    x0 : array_like, shape (n,), optional
        Feasible first vertex. It is never clipped: a point outside ``bounds`` or violating
        ``constraints`` raises ValueError. If None, points are drawn uniformly in the bounds
        (in blocks of 100 from the seeded generator) until one is feasible, at most 10 000.
    seed : int or numpy.random.Generator, keyword-only
        Seed of ``numpy.random.default_rng`` for the random vertices; a Generator is used as
        is (and advanced).
    k : int, optional
        Number of vertices, >= n + 1; default 2n (Box 1965, Alg. 454).
    alpha : float
        Over-reflection factor (1.3 as recommended by Box).
    beta : float
        Convergence threshold on the spread max(f) - min(f) of the vertex values, in the units
        of ``fun`` (absolute: scale the objective).
    gamma : int
        Number of consecutive iterations the spread must stay <= beta.
    delta : float
        Distance inside a violated explicit bound at which a coordinate is reset (in x units).
    maxiter : int, optional
        Maximum number of iterations (reflections); default 1000 n.
    vectorized : bool
        Whether ``fun`` and ``constraints`` take a batch of points (see above). The initial
        complex is then checked and evaluated in one call each; each iteration evaluates one
        point, as shape (1, n). Both modes give the same result for row-wise functions.
    callback : callable, optional
        ``callback(xk, fk)`` after every iteration, with the best vertex (copy) and its value.
        Returning True stops the search (status 4).
    progress : bool, int or callable
        True prints a line every 100 iterations, an int every that many iterations; a callable
        receives the line (a str) every 100 iterations instead of ``print``.
    initial : array_like, shape (k, n), optional
        The initial complex, used as is instead of Box's random generation (step 1 below):
        every row must meet the explicit bounds and implicit constraints (never clipped or
        retracted; ValueError naming each violating vertex, counted from 1, and what it
        violates). ``k`` defaults to its number of rows (and must equal it if given); ``x0``
        must be None or equal ``initial[0]``. No random number is drawn.

    Returns
    -------
    OptimizeResult
        ``x`` (n,) best vertex and ``fun`` its value; ``nit`` iterations; ``nfev`` objective
        and ``ncev`` constraint evaluations, in points (with x0=None the scalar mode stops at
        the first feasible draw, so ncev may differ between the modes); ``success``, ``status``
        (0 converged, 1 maxiter, 2 stalled, 3 no feasible point towards the centroid,
        4 callback) and ``message``; ``history``, a dict of arrays of shape (nit,): ``fun``
        (best value after each iteration), ``spread`` (max - min of the vertex values) and
        ``nfev`` (cumulative); ``vertices`` (k, n) and ``vertex_values`` (k,), the final
        complex (not ``values``, which would hide the dict method of OptimizeResult).

    Notes
    -----
    The variant implemented, step by step:

    1. Unless ``initial`` is given: vertex 1 is x0; vertices 2..k are drawn together as
       ``rng.uniform(low, high, (k-1, n))``.
       Vertex j, if it violates an implicit constraint, is moved halfway towards the centroid
       of vertices 1..j-1 (already accepted, all feasible), repeatedly, at most 40 times.
    2. Each iteration takes the worst vertex x_h (largest f; lowest index among ties) and the
       centroid c of the other k - 1, and reflects:

       .. math:: x_r = (1 + \\alpha) c - \\alpha x_h

    3. A coordinate of x_r below its low bound is set to low + delta; above its high bound, to
       high - delta.
    4. While x_r violates an implicit constraint it moves halfway to c, at most 40 times
       (status 3 if still infeasible: c itself is infeasible, possible only in a non-convex
       region). Only then is f evaluated, so f is never evaluated at an infeasible point.
    5. While f(x_r) > max f of the other vertices (x_r would still be the worst; a tie is
       accepted), x_r moves halfway to c, step 4 is repeated, and f is re-evaluated, at most
       40 times; if it is still the worst the search stops (status 2): at the centroid a
       reflection would reproduce the same point. Then x_r replaces x_h.
    6. Convergence (Alg. 454's test, "all values within beta of each other"): after each
       iteration the spread max(f) - min(f) over the k vertices is compared with beta; when
       it is <= beta on gamma consecutive iterations the search ends (status 0). The counter
       restarts after any iteration with a larger spread.

    The result is deterministic: the same inputs and seed give bit-identical output.

    Examples
    --------
    >>> res = minimize_complex(lambda x: (x[0] - 1) ** 2 + (x[1] + 0.5) ** 2,
    ...                        [(-2, 2), (-2, 2)], lambda x: [1 - x[0] - x[1]], x0=[0, 0])
    >>> bool(res.success), bool(abs(res.x[0] - 1) < 1e-2 and abs(res.x[1] + 0.5) < 1e-2)
    (True, True)
    """
    given = initial is not None
    low, high, x0_box, k_box, maxiter = _check_inputs(
        bounds, None if given else x0, None if given else k, alpha, beta, gamma, delta, maxiter
    )
    every, write = _progress_sink(progress)
    prob = _Problem(fun, constraints, vectorized)
    if given:
        V = _check_initial(initial, x0, low, high, k, prob)
    else:
        V = _box_vertices(x0_box, low, high, k_box, prob, np.random.default_rng(seed))
    k = len(V)
    f = prob.values(V)

    hist_f, hist_s, hist_n = [], [], []
    status, count, nit = 1, 0, 0
    index = np.arange(k)
    low_in, high_in = low + delta, high - delta
    while nit < maxiter:
        h = int(f.argmax())
        others = index != h
        c = np.add.reduce(V[others], axis=0)  # the mean, as ndarray.mean computes it
        c /= k - 1
        fmax_others = float(f[others].max())
        xr = (1.0 + alpha) * c - alpha * V[h]
        xr = np.where(xr < low, low_in, np.where(xr > high, high_in, xr))
        xr = _toward(xr, c, prob)
        fr = prob.value(xr) if xr is not None else math.inf
        contractions = 0
        while xr is not None and fr > fmax_others and contractions < _MAX_HALVINGS:
            xr = _toward(0.5 * (xr + c), c, prob)
            fr = prob.value(xr) if xr is not None else math.inf
            contractions += 1
        if xr is None:
            status = 3
            break
        if fr > fmax_others:
            status = 2
            break
        V[h], f[h] = xr, fr
        nit += 1
        best = int(f.argmin())
        spread = f.max() - f.min()
        hist_f.append(f[best])
        hist_s.append(spread)
        hist_n.append(prob.nfev)
        count = count + 1 if spread <= beta else 0
        if write is not None and nit % every == 0:
            write(
                f"complex: iteration {nit:7d}  nfev {prob.nfev:8d}  best {f[best]:.10g}  "
                f"spread {spread:.3g}"
            )
        if callback is not None and callback(V[best].copy(), float(f[best])) is True:
            status = 4
            break
        if count >= gamma:
            status = 0
            break

    best = int(np.argmin(f))
    return OptimizeResult(
        x=V[best].copy(),
        fun=float(f[best]),
        nit=nit,
        nfev=prob.nfev,
        ncev=prob.ncev,
        success=status == 0,
        status=status,
        message=_MESSAGES[status],
        history={"fun": np.array(hist_f), "spread": np.array(hist_s), "nfev": np.array(hist_n)},
        vertices=V.copy(),
        vertex_values=f.copy(),
    )
