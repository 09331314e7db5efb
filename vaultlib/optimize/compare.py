"""Solvers of the push-off problem ranked on equal terms: same starts, same evaluation budget.

:func:`compare_solvers` gives every solver the same information and the same allowance:

* the feasible starts of one multistart search (:func:`vaultlib.optimize.multistart`);
* a budget of evaluations equal to what the SLSQP multistart from those starts used: points
  at which the problem is evaluated, every gradient-stencil point included for SLSQP, every
  proposed point (checked against the constraints, then, if feasible, evaluated) for
  differential evolution and the Complex.

SLSQP and trust-constr run from every start (trust-constr is stopped when its share of the
budget is spent; a chapter may give it fewer starts, and says so); differential evolution
gets the starts as its initial population (``init=``) and as many generations as the budget
allows (stopped earlier if its best member has not improved in 2000 generations); Box's
Complex gets the starts as the first vertices of its initial complex (the other
vertices drawn inside the feasible set, :func:`vaultlib.optimize.starts.spread_complex`, to
Box's k = 2n) and stops when the budget is spent. The table ranks them by the objective
reached and says whether each point meets every bound. Evaluations are counted here, in
points, by wrapping the functions (scipy's own ``nfev`` of a vectorized DE counts calls, and
skips infeasible members).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import Bounds, NonlinearConstraint, differential_evolution
from threadpoolctl import threadpool_limits

from vaultlib.complex import minimize_complex
from vaultlib.optimize import implicit
from vaultlib.optimize.multistart import MAXITER, MultistartResult, reach_tolerance, search_from
from vaultlib.optimize.problem import make_result, scaled_problem
from vaultlib.optimize.starts import Scaling, StartPoint, spread_complex

__all__ = ["SolverComparison", "compare_solvers"]

DE_STALL = 2000  # generations without a better best member after which DE is stopped


@dataclass(frozen=True, eq=False)
class SolverComparison:
    """The solvers' results side by side.

    Attributes
    ----------
    table : pandas.DataFrame
        One row per solver, best first: ``J`` (the objective minimised), ``J_full`` (eq 34),
        ``evaluations`` (points), ``budget`` (points allowed), ``wall_s``, ``feasible``
        (every bound met), ``reached`` (within 0.1 % of the best row, as in
        :func:`vaultlib.optimize.multistart.reach_tolerance`), ``status``.
    results : dict of str to PushoffResult
        The point each solver found.
    budget : int
        The evaluation budget (points).
    starts : ndarray, shape (n, 43)
        The common starts.
    de_feasible : int
        Points of differential evolution that met every implicit constraint (the objective
        is evaluated there only), its initial population included.
    """

    table: pd.DataFrame
    results: dict
    budget: int
    starts: np.ndarray
    de_feasible: int


class _Counted:
    """A vectorized function that counts the points it is asked for."""

    def __init__(self, fun):
        self.fun, self.n = fun, 0

    def __call__(self, z):
        z = np.atleast_2d(z)
        self.n += len(z)
        return self.fun(z) if len(z) else np.zeros((0,))


def _de(fun, cons, z0, budget, seed):
    """DE from the population z0; every proposed point is checked against the constraints.

    Stopped when the budget is spent or after :data:`DE_STALL` generations without a better
    best member.
    """
    g, f = _Counted(cons), _Counted(fun)
    n = z0.shape[1]
    stall = {"best": np.inf, "since": 0}

    def watch(intermediate_result):
        f = float(intermediate_result.fun)
        stall["since"] = 0 if f < stall["best"] else stall["since"] + 1
        stall["best"] = min(f, stall["best"])
        return stall["since"] >= DE_STALL

    with threadpool_limits(limits=1, user_api="blas"):
        res = differential_evolution(
            lambda zt: f(zt.T),
            Bounds(np.zeros(n), np.ones(n)),
            constraints=NonlinearConstraint(lambda zt: g(zt.T).T, 0.0, np.inf),
            vectorized=True, updating="deferred", rng=np.random.default_rng(seed),
            maxiter=max(1, budget // len(z0) - 1), tol=0.0, atol=0.0, polish=False,
            init=z0, callback=watch,
        )  # fmt: skip
    if stall["since"] >= DE_STALL:
        status = f"no better member in {DE_STALL} generations"
    else:
        status = "budget spent" if g.n >= budget - len(z0) else str(res.message)
    return res.x, g.n, status, f.n


def _complex(fun, cons, z0, bounds, budget, seed):
    """The Complex from the vertices z0 (+ spread points to k = 2n), stopped at the budget."""
    g = _Counted(cons)
    n = z0.shape[1]
    rng = np.random.default_rng(seed)
    sc = Scaling.from_bounds(bounds)
    extra = sc.to_z(spread_complex(2 * n - len(z0), bounds, seed=rng)) if len(z0) < 2 * n else []
    verts = np.clip(np.vstack([z0, extra]), 0.0, 1.0)
    box = np.column_stack([np.zeros(n), np.ones(n)])
    with threadpool_limits(limits=1, user_api="blas"):
        res = minimize_complex(
            fun, box, g, seed=rng, initial=verts, vectorized=True, maxiter=budget,
            callback=lambda *_: g.n >= budget,
        )  # fmt: skip
    status = "budget spent" if res.status == 4 else str(res.message)
    return res.x, g.n, status


def compare_solvers(
    reference: MultistartResult,
    *,
    seed: int = 0,
    jobs: int = 1,
    trust_starts: int | None = None,
    trust_maxiter: int = MAXITER,
) -> SolverComparison:
    """SLSQP, trust-constr, differential evolution and the Complex on equal terms.

    Parameters
    ----------
    reference : MultistartResult
        An SLSQP multistart (:func:`vaultlib.optimize.multistart`): its starts are the
        common starts (at least 5, the smallest population differential evolution takes), its
        evaluations the budget, its problem (bounds, reading, objective) the problem.
    seed : int, keyword-only
        Seed of DE and of the Complex's extra vertices.
    jobs : int, keyword-only
        Worker processes for trust-constr's searches.
    trust_starts : int, optional, keyword-only
        trust-constr runs from the first ``trust_starts`` starts only (default all), each
        allowed the budget's share of one start and ``trust_maxiter`` iterations per stage:
        its iterations cost several times SLSQP's, so a chapter may give it fewer.
    trust_maxiter : int, keyword-only

    Returns
    -------
    SolverComparison
    """
    ms = reference
    if ms.method != "slsqp" or len(ms.starts) < 5:
        raise ValueError("reference: must be an SLSQP multistart from at least 5 starts")
    p = ms.problem
    n_starts = len(ms.starts)
    budget = int(ms.runs["nfev"].sum())
    b = p.bounds
    fun, cons, sc = scaled_problem(b, formulation=p.formulation, objective=p.objective,
                                   inputs=p.inputs, body=p.body)  # fmt: skip
    z0 = sc.to_z(ms.starts)
    rows, results = {}, {}

    def add(name, x, nfev, wall, status, method, share=budget):
        r = make_result(
            x, runs=(), nfev=nfev, wall=wall, method=method, problem=p,
            start=StartPoint(ms.starts[0], float("nan"), "spread"),
        )  # fmt: skip
        results[name] = r
        rows[name] = {
            "J": r.j_full if p.objective == "full" else r.j_penalties, "J_full": r.j_full,
            "evaluations": int(nfev), "budget": int(share), "wall_s": float(wall),
            "feasible": not implicit.violations(x, b), "status": status,
        }  # fmt: skip

    add(f"SLSQP from {n_starts} starts", ms.best.x, budget, ms.wall_time,
        f"{ms.n_reached} of {n_starts} runs reach the best", "multistart-slsqp")  # fmt: skip
    k = n_starts if trust_starts is None else int(trust_starts)
    if k > 0:
        tc = search_from(ms.starts[:k], p, method="trust-constr", jobs=jobs,
                         maxiter=trust_maxiter, maxfev=budget // n_starts)  # fmt: skip
        counts = tc.runs["status"].value_counts()
        add(f"trust-constr from {k} starts", tc.best.x, int(tc.runs["nfev"].sum()),
            tc.wall_time, "; ".join(f"{v} {s}" for s, v in counts.items()),
            "multistart-trust-constr", share=budget // n_starts * k)  # fmt: skip
    t0 = time.perf_counter()
    z, n, status, n_feasible = _de(fun, cons, z0, budget, seed)
    add("differential evolution", _point(sc, z, b), n, time.perf_counter() - t0, status,
        "differential_evolution")  # fmt: skip
    t0 = time.perf_counter()
    z, n, status = _complex(fun, cons, z0, b, budget, seed)
    add("Complex", _point(sc, z, b), n, time.perf_counter() - t0, status, "complex")
    table = pd.DataFrame(rows).T.sort_values("J", kind="stable")
    best = float(table["J"].min())
    table["reached"] = table["J"] <= best + reach_tolerance(best)
    table.index.name = "solver"
    return SolverComparison(table, results, budget, ms.starts, n_feasible)


def _point(sc, z, b) -> np.ndarray:
    box = b.box()
    return np.clip(sc.to_x(np.clip(z, 0.0, 1.0)), box[:, 0], box[:, 1])
