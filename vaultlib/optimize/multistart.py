"""A search that shows its optimum: local gradient searches from many feasible starts.

One local search (:func:`vaultlib.optimize.local.solve_local`) proves nothing about the
global optimum of a non-convex problem; many, from starts spread over the feasible set, show
how often the best value is reached. :func:`multistart` runs SLSQP (or trust-constr) from
``starts`` points of :func:`vaultlib.optimize.starts.spread_starts` (stratified over t_c,
each a random LP vertex mixed with the most interior point at its t_c) and reports every run:
its value, termination status, evaluations and wall time, and how many runs end within
:data:`REACH_RTOL` of the best.

Start j owns the j-th child of ``numpy.random.SeedSequence(seed)`` and its search is
deterministic, so the result does not depend on ``jobs`` (the number of worker processes) or
on the order the runs finish in.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass

import joblib
import numpy as np
import pandas as pd

from vaultlib.optimize import implicit
from vaultlib.optimize import objective as obj
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.local import (
    LOCAL_METHODS,
    LocalRun,
    SmoothProblem,
    smooth_problem,
    solve_local,
)
from vaultlib.optimize.problem import PushoffResult, make_result
from vaultlib.optimize.pushoff import PushoffProblem, as_problem
from vaultlib.optimize.starts import StartPoint, _margin, spread_starts

__all__ = ["REACH_RTOL", "MultistartResult", "multistart", "search_from", "reach_tolerance"]

REACH_RTOL = 1e-3  # a run "reaches" the best if within 0.1 % of it (absolute 1e-3 near J = 0)
MAXITER = 200  # iterations per stage of each local search (three stages, vaultlib.optimize.local)
TIME_LIMIT = 60.0  # seconds per trust-constr stage: a safety net that should never bind


def reach_tolerance(best: float) -> float:
    """Tolerance (units of J) within which a run reaches ``best``: 0.1 % of max(|best|, 1).

    Relative for the full objective (|J| ~ 2), absolute (0.001) for the penalties-only
    objective, whose best value is 0.
    """
    return REACH_RTOL * max(abs(float(best)), 1.0)


@dataclass(frozen=True, eq=False)
class MultistartResult:
    """Every run of a multistart search, and the best.

    Attributes
    ----------
    best : PushoffResult
        The run with the lowest objective (method ``"multistart-slsqp"`` etc.); its ``nfev``
        and ``wall_time`` are those of the whole search.
    runs : pandas.DataFrame
        One row per start (index ``start``, 0-based): ``t_c0`` (s) and ``J0`` at the start,
        ``J`` at the end (the objective minimised), ``J_full`` (eq 34) and ``penalties``,
        ``t_c`` (s), ``status``, ``nit``, ``nfev`` (points, gradient stencils included),
        ``wall_s`` and ``cpu_s`` (seconds of wall clock and of CPU), ``reached`` (within
        :func:`reach_tolerance` of the best).
    starts : ndarray, shape (starts, 43)
        The starting points (variables), as given to the searches.
    points : ndarray, shape (starts, 43)
        The end point of every run (variables).
    problem : PushoffProblem
        The problem searched (body, bounds, inputs, reading, objective, where they came from).
    smooth : SmoothProblem
        The same problem as the gradient searches saw it (scaled variables).
    method : str
    jobs : int
        Worker processes used.
    wall_time : float
        Seconds for the whole search, starts included.
    """

    best: PushoffResult
    runs: pd.DataFrame
    starts: np.ndarray
    points: np.ndarray
    problem: PushoffProblem
    smooth: SmoothProblem
    method: str
    jobs: int
    wall_time: float

    @property
    def formulation(self) -> str:
        """Reading of the impulse equations."""
        return self.problem.formulation

    @property
    def objective(self) -> str:
        """``"full"`` or ``"penalties"``."""
        return self.problem.objective

    @property
    def n_reached(self) -> int:
        """Number of runs within :func:`reach_tolerance` of the best."""
        return int(self.runs["reached"].sum())


def _run_one(args) -> tuple[int, LocalRun]:
    j, z0, problem, options = args
    return j, solve_local(problem, z0, **options)


def multistart(
    problem,
    *,
    objective: str | None = None,
    starts: int = 32,
    seed: int = 0,
    jobs: int = 1,
    method: str = "slsqp",
    maxiter: int = MAXITER,
    time_limit: float = TIME_LIMIT,
    maxfev: int | None = None,
    bounds: ProblemBounds | None = None,
    inputs: obj.PushoffInputs | None = None,
    body=None,
    progress: bool = False,
) -> MultistartResult:
    """Local searches from ``starts`` feasible starts; the best, and every run.

    Parameters
    ----------
    problem : PushoffProblem or {"as_printed", "physical"}
        The problem (:class:`vaultlib.optimize.pushoff.PushoffProblem`), or a reading of the
        impulse equations, which means the thesis's problem in that reading
        (:func:`vaultlib.optimize.pushoff.as_problem`).
    objective : {"full", "penalties"}, keyword-only
        Eq 34, or its penalties only; default the problem's (``"full"`` for a reading).
    starts : int, keyword-only
        Number of starts (:func:`vaultlib.optimize.starts.spread_starts`), >= 1.
    seed : int, keyword-only
        Seed of the starts; start j uses the j-th child of ``SeedSequence(seed)``.
    jobs : int, keyword-only
        Worker processes (1: in this process; more: :mod:`joblib`'s loky workers). The
        result is the same for any ``jobs``.
    method : {"slsqp", "trust-constr"}, keyword-only
    maxiter : int, keyword-only
        Iterations per stage of each local search.
    time_limit : float, keyword-only
        Seconds per trust-constr stage (a safety net: a search it stops depends on the
        machine's speed).
    maxfev : int, optional, keyword-only
        Evaluations (points) per start after which trust-constr is stopped.
    bounds, inputs, body : optional
        With a reading only: in place of Tables IV.4-IV.6 and the thesis's body model.
    progress : bool, keyword-only
        One line on stderr per finished run.

    Returns
    -------
    MultistartResult

    Examples
    --------
    >>> r = multistart("physical", starts=2, maxiter=5)
    >>> list(r.runs.columns[:3]), len(r.runs), bool(r.best.j_full == r.runs["J"].min())
    (['t_c0', 'J0', 'J'], 2, True)
    """
    if int(starts) != starts or starts < 1:
        raise ValueError(f"starts: must be a positive integer, got {starts!r}")
    pp = as_problem(problem, objective=objective, bounds=bounds, inputs=inputs, body=body)
    t0 = time.perf_counter()
    x0 = spread_starts(int(starts), pp.bounds, seed=seed)
    note = f"spread_starts({int(starts)}, seed={seed})"
    return search_from(x0, pp, method=method, jobs=jobs, maxiter=maxiter,
                       time_limit=time_limit, maxfev=maxfev, progress=progress,
                       note=note, t0=t0)  # fmt: skip


def search_from(
    x0,
    problem: PushoffProblem,
    *,
    method: str = "slsqp",
    jobs: int = 1,
    maxiter: int = MAXITER,
    time_limit: float = TIME_LIMIT,
    maxfev: int | None = None,
    progress: bool = False,
    note: str = "given starts",
    t0: float | None = None,
) -> MultistartResult:
    """Local searches from given feasible starts x0 (n, 43) of ``problem`` (a
    :class:`~vaultlib.optimize.pushoff.PushoffProblem`): :func:`multistart`'s engine.

    ``note`` says where the starts came from (it names the best run's start); ``t0`` is the
    :func:`time.perf_counter` at which the search began (default: now). Other options as in
    :func:`multistart`.
    """
    t0 = time.perf_counter() if t0 is None else t0
    if method not in LOCAL_METHODS:
        raise ValueError(f"method must be one of {LOCAL_METHODS}, got {method!r}")
    if int(jobs) != jobs or jobs < 1:
        raise ValueError(f"jobs: must be a positive integer, got {jobs!r}")
    x0 = np.atleast_2d(np.asarray(x0, dtype=float))
    pp = problem
    b, formulation, objective = pp.bounds, pp.formulation, pp.objective
    problem = smooth_problem(b, formulation=formulation, objective=objective, inputs=pp.inputs,
                             body=pp.body)  # fmt: skip
    options = {"method": method, "maxiter": int(maxiter), "time_limit": float(time_limit),
               "maxfev": maxfev}  # fmt: skip
    tasks = [(j, problem.scaling.to_z(x), problem, options) for j, x in enumerate(x0)]
    done: dict[int, LocalRun] = {}

    def record(j, run):
        done[j] = run
        if progress:
            print(f"multistart {formulation}/{objective}: start {j + 1}/{len(tasks)} "
                  f"J = {run.fun:.6g} ({run.status}, {run.nfev} evaluations, "
                  f"{run.wall:.1f} s)", file=sys.stderr)  # fmt: skip

    if jobs == 1:
        for task in tasks:
            record(*_run_one(task))
    else:  # loky workers: fresh processes, reused between calls; results come back in order
        parallel = joblib.Parallel(n_jobs=int(jobs), backend="loky", return_as="generator")
        for j, run in parallel(joblib.delayed(_run_one)(task) for task in tasks):
            record(j, run)
    runs = [done[j] for j in range(len(tasks))]
    points = problem.point(np.array([r.z for r in runs]))
    terms = obj.evaluate(points, problem.inputs, problem.body, formulation=formulation)
    fun = np.array([r.fun for r in runs])
    k = int(np.argmin(fun))
    table = pd.DataFrame(
        {
            "t_c0": x0[:, -1], "J0": problem.value(problem.scaling.to_z(x0)), "J": fun,
            "J_full": terms.j, "penalties": terms.penalties, "t_c": points[:, -1],
            "status": [r.status for r in runs], "nit": [r.nit for r in runs],
            "nfev": [r.nfev for r in runs], "wall_s": [r.wall for r in runs],
            "cpu_s": [r.cpu for r in runs],
            "reached": fun <= fun[k] + reach_tolerance(fun[k]),
        },
        index=pd.RangeIndex(len(runs), name="start"),
    )  # fmt: skip
    bad = implicit.violations(points[k], b)
    if bad:  # solve_local returns points that meet every bound: a bug if this happens
        raise RuntimeError("multistart: best point violates " + "; ".join(bad))
    wall = time.perf_counter() - t0
    start = StartPoint(x0[k], _margin(x0[k], b), "spread", note=f"start {k} of {note}")
    best = make_result(
        points[k], runs=(runs[k],), nfev=int(table["nfev"].sum()), wall=wall, start=start,
        method=f"multistart-{method}", problem=pp,
    )  # fmt: skip
    return MultistartResult(best, table, x0, points, pp, problem, method, int(jobs), wall)
