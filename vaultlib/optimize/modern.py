"""Modern solvers on the push-off problem, beside the thesis's Complex method.

The same scaled problem as :func:`vaultlib.optimize.reproduce_thesis` (z in [0, 1]^43, eq 34
or its penalties, 168 implicit constraints) given to :func:`scipy.optimize.minimize` (SLSQP,
trust-constr) with finite-difference gradients computed in one vectorized call
(:func:`fd_gradient`), and to :func:`scipy.optimize.differential_evolution` with the implicit
constraints as a vectorized ``NonlinearConstraint``.

The gradient solvers run in two stages: first with the objective divided by its magnitude at
the start (penalties of 1e2-1e6 there), then unscaled from that result, so that the final
tolerance is in units of J.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.optimize import (
    BFGS,
    Bounds,
    NonlinearConstraint,
    OptimizeResult,
    differential_evolution,
    minimize,
)

from vaultlib.optimize import objective as obj
from vaultlib.optimize.implicit import ProblemBounds, violations
from vaultlib.optimize.problem import fd_gradient, fd_jacobian, make_result, prepare
from vaultlib.optimize.starts import StartPoint, project

METHODS = ("slsqp", "trust-constr", "differential_evolution")
TIME_LIMIT = 12.5  # seconds per gradient-solver stage before it is stopped (trust-constr)
DE_SPREAD = 0.03  # std of DE's initial population around the start (scaled units)
DE_POPSIZE = 10  # DE population = DE_POPSIZE * 43 members


def _gradient_solve(method, fun, cons, z0, maxiter):
    """Two-stage SLSQP or trust-constr on [0, 1]^n; returns the list of OptimizeResults."""
    out, z = [], z0
    for scale in (max(1.0, abs(float(fun(z0[None])[0]))), 1.0):

        def f(z, s=scale):
            return float(fun(z[None])[0]) / s

        def jac(z, s=scale):
            return fd_gradient(fun, z) / s

        if method == "slsqp":
            res = minimize(
                f, z, jac=jac, method="SLSQP", bounds=[(0.0, 1.0)] * len(z),
                constraints=[{"type": "ineq", "fun": lambda z: cons(z[None])[0],
                              "jac": lambda z: fd_jacobian(cons, z)}],
                options={"maxiter": maxiter, "ftol": 1e-10},
            )  # fmt: skip
        else:
            t_end = time.perf_counter() + TIME_LIMIT

            def stop(*_, t_end=t_end):
                if time.perf_counter() > t_end:
                    raise StopIteration

            res = minimize(
                f, z, jac=jac, hess=BFGS(), method="trust-constr", callback=stop,
                bounds=Bounds(np.zeros(len(z)), np.ones(len(z))),
                constraints=[NonlinearConstraint(lambda z: cons(z[None])[0], 0.0, np.inf,
                                                 jac=lambda z: fd_jacobian(cons, z),
                                                 hess=BFGS())],
                options={"maxiter": maxiter, "gtol": 1e-8, "xtol": 1e-10},
            )  # fmt: skip
        out.append(res)
        z = np.clip(res.x, 0.0, 1.0)  # SLSQP may step 1e-16 outside its bounds
    return out, z


def solve_modern(
    method: str = "slsqp",
    formulation: str = "as_printed",
    *,
    seed: int = 0,
    objective: str = "full",
    start: StartPoint | None = None,
    bounds: ProblemBounds | None = None,
    inputs: obj.PushoffInputs | None = None,
    body=None,
    maxiter: int | None = None,
    restore_feasibility: bool = True,
):
    """Solve the push-off problem with a scipy solver; same result type as the Complex.

    Parameters
    ----------
    method : {"slsqp", "trust-constr", "differential_evolution"}
    formulation : {"as_printed", "physical"}
    seed : int, keyword-only
        Seed of differential_evolution (the gradient solvers are deterministic).
    objective : {"full", "penalties"}, keyword-only
    start : StartPoint, optional
        Default :func:`vaultlib.optimize.starts.feasible_start` at the largest t_c; DE puts it
        in its initial population.
    bounds, inputs, body : optional
        Default: the thesis's tables and body.
    maxiter : int, optional
        Iterations (generations for DE); defaults 200 (SLSQP), 100 (trust-constr, also stopped
        after 12.5 s a stage), 150 (DE, population of 430 drawn around the start).
    restore_feasibility : bool, keyword-only
        Gradient solvers meet the implicit constraints only to their tolerance and may stop
        slightly outside them. When True (default) such a point is replaced by the nearest
        feasible point at the same t_c (:func:`vaultlib.optimize.starts.project`, L1 in scaled
        coefficients), and a last entry of ``runs`` says which bounds were violated by how
        much; when False the point is returned as the solver left it.

    Returns
    -------
    vaultlib.optimize.PushoffResult
        ``runs`` holds the scipy results; a point that ends infeasible is reported as such in
        ``runs[-1].message`` and by :func:`vaultlib.optimize.implicit.violations` (never clipped).
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    b, start, x0, (fun, cons, sc) = prepare(
        bounds, start, formulation=formulation, objective=objective, inputs=inputs, body=body
    )
    z0 = np.clip(sc.to_z(x0), 0.0, 1.0)  # round-off only: check_start passed
    t0 = time.perf_counter()
    if method == "differential_evolution":
        rng = np.random.default_rng(seed)
        # random members of the box almost never meet the implicit constraints, and DE keeps
        # the feasible start forever: seed the population around the start instead
        init = np.clip(z0 + DE_SPREAD * rng.normal(size=(DE_POPSIZE * len(z0), len(z0))), 0, 1)
        init[0] = z0
        res = differential_evolution(
            lambda zt: fun(zt.T), Bounds(np.zeros(len(z0)), np.ones(len(z0))),
            constraints=NonlinearConstraint(lambda zt: cons(zt.T).T, 0.0, np.inf),
            vectorized=True, updating="deferred", rng=rng,
            maxiter=150 if maxiter is None else maxiter, tol=1e-8, polish=False, init=init,
        )  # fmt: skip
        runs, z, nfev = [res], res.x, res.nfev * len(init)  # calls x population = points
    else:
        default = 200 if method == "slsqp" else 100
        runs, z = _gradient_solve(method, fun, cons, z0, default if maxiter is None else maxiter)
        nfev = sum(int(r.nfev) + 2 * len(z0) * int(getattr(r, "njev", 0)) for r in runs)
        bad = violations(sc.to_x(z), b)
        if bad and restore_feasibility:
            z = sc.to_z(project(sc.to_x(z), b))
            runs = [
                *runs,
                OptimizeResult(
                    x=z,
                    message="projected to the nearest feasible point; "
                    "the solver's point violated: " + "; ".join(bad),
                ),
            ]
    wall = time.perf_counter() - t0
    return make_result(
        sc.to_x(z), runs=runs, nfev=nfev, wall=wall, start=start, method=method,
        formulation=formulation, objective=objective, inputs=inputs, body=body,
    )  # fmt: skip
