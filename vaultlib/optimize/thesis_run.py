"""The thesis's push-off optimization reproduced: three successive Box Complex searches.

As in the thesis (ch. IV.B), the Complex is run three times on the problem of
:mod:`vaultlib.optimize.problem`, each run starting from the best vertex of the previous.
By default (``initial="spread"``) the other 85 vertices of each run's initial complex are drawn
inside the feasible set (:func:`vaultlib.optimize.starts.spread_complex`); Box's own generation
(``initial="box"``) collapses around the start on this problem and stalls. The Complex is
invariant to the per-coordinate scaling except for its delta (1e-6 inside a violated bound, now
relative to each box).
"""

from __future__ import annotations

import time

import numpy as np
from threadpoolctl import threadpool_limits

from vaultlib.complex import minimize_complex
from vaultlib.optimize import objective as obj
from vaultlib.optimize import ritz
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.problem import PushoffResult, make_result, prepare
from vaultlib.optimize.pushoff import as_problem
from vaultlib.optimize.starts import StartPoint, spread_complex

INITIAL = ("box", "spread")
MAXITER = 5000  # cap on iterations per Complex run (three runs take ~25-40 s on one core)

__all__ = ["INITIAL", "MAXITER", "reproduce_thesis"]


def reproduce_thesis(
    problem="as_printed",
    *,
    seed: int = 0,
    progress: bool = False,
    objective: str | None = None,
    start: StartPoint | None = None,
    bounds: ProblemBounds | None = None,
    inputs: obj.PushoffInputs | None = None,
    body=None,
    runs: int = 3,
    maxiter: int = MAXITER,
    beta: float = 1e-6,
    initial: str = "spread",
) -> PushoffResult:
    """Three successive Complex optimizations of the push-off, as the thesis ran them.

    Parameters
    ----------
    problem : PushoffProblem or {"as_printed", "physical"}
        The problem (:class:`vaultlib.optimize.pushoff.PushoffProblem`), or a reading of the
        impulse equations, which means the thesis's problem in that reading
        (:func:`vaultlib.optimize.pushoff.as_problem`).
    seed : int, keyword-only
        Seed; run i uses the i-th child of ``numpy.random.SeedSequence(seed)``.
    progress : bool, keyword-only
        Print a line every 100 iterations and one per run.
    objective : {"full", "penalties"}, keyword-only
        Eq 34 as printed, or its penalties only (the quantity the thesis reported); default
        the problem's (``"full"`` for a reading).
    start : StartPoint, optional
        Default: :func:`vaultlib.optimize.starts.feasible_start` at the largest t_c (the thesis
        started from the trial with the longest contact). A start violating a bound raises
        ValueError.
    bounds, inputs, body : optional
        With a reading only: in place of Tables IV.4-IV.6 and the thesis's body model.
    runs : int, keyword-only
        Number of successive runs (3 in the thesis).
    maxiter : int, keyword-only
        Iteration cap per run.
    beta : float, keyword-only
        Convergence threshold on the spread of the vertex values (units of J), 5 iterations.
    initial : {"spread", "box"}, keyword-only
        How each run's initial complex of k = 86 vertices is made. ``"box"``: Box's generation
        (uniform draws in the box, each infeasible one retracted halfway towards the centroid of
        those accepted), as the thesis's COMPLEX did. On this problem nearly every draw violates
        some of the 168 implicit bounds, the complex collapses around its first vertex and the
        search stalls far from the optimum. ``"spread"`` (default): vertex 1 is the start (run 1) or
        the previous run's best vertex, the other 85 come from
        :func:`vaultlib.optimize.starts.spread_complex` (feasible points spread over the feasible
        set, drawn afresh for every run); the search itself is Box's method unchanged.

    Returns
    -------
    PushoffResult
    """
    if initial not in INITIAL:
        raise ValueError(f"initial must be one of {INITIAL}, got {initial!r}")
    pp = as_problem(problem, objective=objective, bounds=bounds, inputs=inputs, body=body)
    b, start, x0, (fun, cons, sc) = prepare(
        pp.bounds, start, formulation=pp.formulation, objective=pp.objective, inputs=pp.inputs,
        body=pp.body,
    )  # fmt: skip
    children = np.random.SeedSequence(seed).spawn(int(runs))
    z = sc.to_z(x0)
    t0 = time.perf_counter()
    with threadpool_limits(limits=1, user_api="blas"):  # tiny products: threads only wait
        results, nfev, z = _runs(fun, cons, sc, b, z, children, initial, beta, maxiter, progress)
    wall = time.perf_counter() - t0
    return make_result(sc.to_x(z), runs=results, nfev=nfev, wall=wall, start=start,
                       method="complex", problem=pp)  # fmt: skip


def _runs(fun, cons, sc, b, z, children, initial, beta, maxiter, progress):
    """The successive Complex runs, each from the best vertex of the previous."""
    box = np.column_stack([np.zeros(ritz.N_VARS), np.ones(ritz.N_VARS)])
    results, nfev = [], 0
    for i, child in enumerate(children):
        rng = np.random.default_rng(child)
        z0 = np.clip(z, 0.0, 1.0)
        verts = None
        if initial == "spread":
            verts = sc.to_z(spread_complex(2 * ritz.N_VARS - 1, b, seed=rng))
            verts = np.vstack([z0, np.clip(verts, 0.0, 1.0)])
        res = minimize_complex(
            fun,
            box,
            cons,
            x0=z0,
            seed=rng,
            initial=verts,
            beta=beta,
            maxiter=maxiter,
            vectorized=True,
            progress=progress,
        )  # fmt: skip  (clip only removes round-off of to_z; check_start guards the start)
        results.append(res)
        nfev += res.nfev
        z = res.x
        if progress:
            print(f"run {i + 1}: J = {res.fun:.6g} after {res.nit} iterations ({res.message})")
    return results, nfev, z
