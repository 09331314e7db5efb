"""The Complex's checked problem: inputs, the first vertex, Box's initial complex, progress."""

from __future__ import annotations

import math

import numpy as np

_MAX_HALVINGS = 40  # bound on consecutive moves halfway to the centroid (distance x 2**-40)
_X0_DRAWS = 10_000  # random draws tried for a feasible first vertex when x0 is None
_X0_BLOCK = 100  # draws are taken in blocks of this size (same stream in both modes)
_PROGRESS_EVERY = 100  # iterations between progress lines when progress=True


class _Problem:
    """Objective and implicit constraints behind one interface, with evaluation counts."""

    def __init__(self, fun, constraints, vectorized: bool):
        self.fun, self.cons, self.vectorized = fun, constraints, vectorized
        self.nfev = self.ncev = 0

    def values(self, X: np.ndarray) -> np.ndarray:
        """Objective at the rows of X, shape (m, n) -> (m,); raises on non-finite values."""
        self.nfev += len(X)
        if self.vectorized:
            f = np.asarray(self.fun(X.copy()), dtype=float)
            if f.shape != (len(X),):
                raise ValueError(
                    f"fun: vectorized fun must return shape ({len(X)},), got {f.shape}"
                )
        else:
            f = np.array([np.asarray(self.fun(x.copy()), dtype=float) for x in X])
            if f.shape != (len(X),):
                raise ValueError(f"fun: must return a scalar, got shape {f.shape[1:]}")
        if not np.all(np.isfinite(f)):
            bad = int(np.flatnonzero(~np.isfinite(f))[0])
            raise ValueError(f"fun: non-finite value {f[bad]} at x = {X[bad].tolist()}")
        return f

    def value(self, x: np.ndarray) -> float:
        """Objective at one point x (n,), as :meth:`values` of ``x[None, :]`` (same call)."""
        if self.vectorized:
            self.nfev += 1
            f = np.asarray(self.fun(x[None, :].copy()), dtype=float)
            if f.shape != (1,):
                raise ValueError(f"fun: vectorized fun must return shape (1,), got {f.shape}")
            f = float(f[0])
            if not math.isfinite(f):
                raise ValueError(f"fun: non-finite value {f} at x = {x.tolist()}")
            return f
        return float(self.values(x[None, :])[0])

    def slack(self, x: np.ndarray) -> np.ndarray:
        """Implicit-constraint values at one point, shape (p,) (empty if no constraints)."""
        if self.cons is None:
            return np.zeros(0)
        self.ncev += 1
        if self.vectorized:
            return np.atleast_2d(np.asarray(self.cons(x[None, :].copy()), dtype=float))[0]
        return np.atleast_1d(np.asarray(self.cons(x.copy()), dtype=float))

    def feasible(self, X: np.ndarray, *, first_only: bool = False) -> np.ndarray:
        """Whether each row of X meets every implicit constraint (NaN counts as violated).

        With ``first_only`` the scalar mode stops at the first feasible row (the later rows
        are then reported infeasible); the vectorized mode always evaluates the whole batch.
        """
        if self.cons is None:
            return np.ones(len(X), dtype=bool)
        if self.vectorized:
            self.ncev += len(X)
            g = np.asarray(self.cons(X.copy()), dtype=float).reshape(len(X), -1)
            return np.all(g >= 0.0, axis=1)
        ok = np.zeros(len(X), dtype=bool)
        for i, x in enumerate(X):
            ok[i] = bool(np.all(self.slack(x) >= 0.0))
            if first_only and ok[i]:
                break
        return ok

    def feasible_one(self, x: np.ndarray) -> bool:
        """Whether one point x (n,) meets every implicit constraint: :meth:`feasible` of
        ``x[None, :]``, without its batch bookkeeping (the Complex checks one point a step)."""
        return self.cons is None or bool((self.slack(x) >= 0.0).all())


def _check_inputs(bounds, x0, k, alpha, beta, gamma, delta, maxiter):
    """Validate the options; return bounds as (low, high), x0 as an array or None, k, maxiter."""
    b = np.array(bounds, dtype=float)
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] < 1:
        raise ValueError(f"bounds: expected shape (n, 2) of (low, high) pairs, got {b.shape}")
    low, high = b[:, 0], b[:, 1]
    bad = np.flatnonzero(~np.isfinite(b).all(axis=1))
    if bad.size:
        raise ValueError(f"bounds: non-finite bound for coordinate(s) {bad.tolist()}")
    bad = np.flatnonzero(high - low <= 2.0 * delta)
    if bad.size:
        raise ValueError(
            "bounds: need high - low > 2 * delta; violated at "
            + "; ".join(f"[{i}] low {low[i]:g}, high {high[i]:g}" for i in bad)
        )
    n = len(b)
    k = 2 * n if k is None else int(k)
    if k < n + 1:
        raise ValueError(f"k: need at least n + 1 = {n + 1} vertices, got {k}")
    for name, value in (("alpha", alpha), ("beta", beta), ("delta", delta)):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{name}: must be a positive finite number, got {value}")
    if int(gamma) != gamma or gamma < 1:
        raise ValueError(f"gamma: must be a positive integer, got {gamma}")
    maxiter = 1000 * n if maxiter is None else maxiter
    if int(maxiter) != maxiter or maxiter < 0:
        raise ValueError(f"maxiter: must be a non-negative integer, got {maxiter}")
    if x0 is not None:
        x0 = np.array(x0, dtype=float)
        if x0.shape != (n,) or not np.all(np.isfinite(x0)):
            raise ValueError(f"x0: expected {n} finite values, got {x0.tolist()}")
        out = [
            f"x0[{i}] = {v:g} "
            + (f"< low {lo:g} by {lo - v:g}" if v < lo else f"> high {hi:g} by {v - hi:g}")
            for i, (v, lo, hi) in enumerate(zip(x0, low, high, strict=True))
            if not lo <= v <= hi
        ]
        if out:
            raise ValueError("x0: outside the explicit bounds: " + "; ".join(out))
    return low, high, x0, k, int(maxiter)


def _describe(x, low, high, g) -> list[str]:
    """Every explicit bound and implicit constraint (values g, or None) that x violates."""
    out = [
        f"x[{i}] = {v:g} " + (f"< low {lo:g}" if v < lo else f"> high {hi:g}")
        for i, (v, lo, hi) in enumerate(zip(x, low, high, strict=True))
        if not lo <= v <= hi
    ]
    if g is not None:
        out += [f"constraints[{i}] = {g[i]:g}" for i in np.flatnonzero(~(g >= 0.0))]
    return out


def _check_initial(initial, x0, low, high, k, prob) -> np.ndarray:
    """The given initial complex as a (k, n) array; ValueError naming every bad vertex."""
    n = len(low)
    V = np.array(initial, dtype=float)
    if V.ndim != 2 or V.shape[1] != n or V.shape[0] < n + 1:
        raise ValueError(
            f"initial: expected shape (k, {n}) with k >= n + 1 = {n + 1}, got {V.shape}"
        )
    if k is not None and int(k) != len(V):
        raise ValueError(f"k: {k} disagrees with the {len(V)} rows of initial")
    if x0 is not None and not np.array_equal(np.asarray(x0, dtype=float), V[0]):
        raise ValueError("x0: must be None or equal to initial[0] when initial is given")
    bad = np.flatnonzero(~np.isfinite(V).all(axis=1))
    if bad.size:
        raise ValueError(f"initial: non-finite values in vertex(es) {(bad + 1).tolist()}")
    if prob.cons is None:
        G = [None] * len(V)
    elif prob.vectorized:
        prob.ncev += len(V)
        G = np.asarray(prob.cons(V.copy()), dtype=float).reshape(len(V), -1)
    else:
        G = [prob.slack(v) for v in V]
    out = []
    for j, (v, g) in enumerate(zip(V, G, strict=True)):
        what = _describe(v, low, high, g)
        if what:
            out.append(f"vertex {j + 1} of {len(V)}: " + ", ".join(what))
    if out:
        raise ValueError("initial: infeasible vertices: " + "; ".join(out))
    return V


def _toward(x, c, prob):
    """Move x halfway to c until it meets the implicit constraints; None if it never does."""
    for _ in range(_MAX_HALVINGS + 1):
        if prob.feasible_one(x):
            return x
        x = 0.5 * (x + c)
    return None


def _progress_sink(progress):
    """Return (every, write) for the progress option, or (0, None) when it is off."""
    if progress is False or progress is None:
        return 0, None
    if callable(progress):
        return _PROGRESS_EVERY, progress
    every = _PROGRESS_EVERY if progress is True else int(progress)
    if every < 1:
        raise ValueError(f"progress: an iteration interval must be >= 1, got {progress}")
    return every, print


def _box_vertices(x0, low, high, k, prob, rng) -> np.ndarray:
    """Box's initial complex (step 1 of the Notes): x0 or a feasible draw, then k - 1 draws."""
    n = len(low)
    if x0 is None:
        for _ in range(_X0_DRAWS // _X0_BLOCK):
            draws = rng.uniform(low, high, size=(_X0_BLOCK, n))
            ok = np.flatnonzero(prob.feasible(draws, first_only=True))
            if ok.size:
                x0 = draws[ok[0]]
                break
        else:
            raise ValueError(
                f"x0: none of {_X0_DRAWS} uniform draws inside bounds met the constraints; "
                "pass a feasible x0"
            )
    elif prob.cons is not None:
        g = prob.slack(x0)
        bad = np.flatnonzero(~(g >= 0.0))
        if bad.size:
            raise ValueError(
                "x0: violates implicit constraint(s) "
                + "; ".join(f"constraints(x0)[{i}] = {g[i]:g} (short by {-g[i]:g})" for i in bad)
            )

    V = np.empty((k, n))
    V[0] = x0
    V[1:] = rng.uniform(low, high, size=(k - 1, n))
    ok = prob.feasible(V[1:])
    for j in range(1, k):
        if not ok[j - 1]:
            v = _toward(0.5 * (V[j] + V[:j].mean(axis=0)), V[:j].mean(axis=0), prob)
            if v is None:
                raise ValueError(
                    f"constraints: initial vertex {j + 1} of {k} stays infeasible after "
                    f"{_MAX_HALVINGS} moves towards the centroid of the accepted vertices "
                    "(non-convex region?)"
                )
            V[j] = v
    return V
