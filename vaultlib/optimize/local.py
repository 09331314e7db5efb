"""Gradient solvers on the push-off problem: one local search from one feasible start.

The problem of :mod:`vaultlib.optimize.problem` in scaled variables z in [0, 1]^43, set up for
:func:`scipy.optimize.minimize` as REPRODUCTION-NOTES §9 asks (:class:`SmoothProblem`):

* the variables scaled to their explicit box (the coefficients span five orders of magnitude);
* each implicit constraint divided by the range of its bound (Table IV.4's max - min), so that
  one unit of every constraint is a whole range, with its **exact** Jacobian
  (:func:`vaultlib.optimize.implicit.implicit_jacobian`);
* derivatives of the objective by central differences, the 86 points of the stencil
  evaluated in one vectorized call;
* the objective first divided by its magnitude at the start (the penalties are 1e2-1e6 at a
  random feasible start), then, from that stage's result, unscaled, so that the tolerance is
  in units of J; a third stage starts again from there with a fresh quasi-Newton matrix.

**The penalties as constraints.** Each penalty of eq 34 is (value - band edge)^2 outside its
band and 0 inside: its second derivative jumps at the edge, and the optimum puts the angular
momentum exactly there (its lower edge). A quasi-Newton method stalls at such a kink, far from
the optimum (SLSQP stopped 0.3-0.6 % short of the best value with gradients of 20-50 in the
free directions). The searches therefore minimise the same function written smoothly, with
eight auxiliary variables s >= 0 (the epigraph of the penalties):

.. math:: \\min_{z, s} \\; -(J_1 + J_2)(z) + \\sum_i s_i^2 \\quad \\text{s.t.} \\quad
          s_i \\ge e_i(z), \\; s_i \\ge 0, \\; g(z) \\ge 0

where e(z) are the band excesses of :func:`vaultlib.optimize.objective.band_excess`. At any
optimum s_i = max(0, e_i) and the value is eq 34's (or, for ``objective="penalties"``, the
penalties'); every value reported is eq 34 evaluated directly at the point found.

:func:`solve_local` runs SLSQP or trust-constr so and reports a :class:`LocalRun`: the best
feasible iterate, its value, a termination status, evaluations counted in points (every
stencil point included) and the wall time. Each search runs with one BLAS thread
(:mod:`threadpoolctl`): SLSQP's subproblems are small, several threads only wait on each other
(seven times slower on two shared cores), and a threaded reduction could change the last
digits, and so the path, with the number of threads.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import BFGS, Bounds, NonlinearConstraint, minimize
from threadpoolctl import threadpool_limits

from vaultlib.optimize import implicit
from vaultlib.optimize import objective as obj
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.problem import FD_STEP, OBJECTIVES
from vaultlib.optimize.starts import Scaling, project

__all__ = ["LOCAL_METHODS", "SmoothProblem", "LocalRun", "smooth_problem", "solve_local"]

LOCAL_METHODS = ("slsqp", "trust-constr")
N_BANDS = 2 * len(obj.BANDS)  # auxiliary variables: both sides of four bands
PROJECTION_MARGIN = 1e-9  # relative margin the projection of an infeasible iterate keeps
SLSQP_FTOL = 1e-9  # SLSQP's tolerance on the objective of each stage
STAGES = 3  # the scaled stage, then two unscaled ones (the last restarts the quasi-Newton matrix)
SLSQP_STATUS = {
    0: "converged",
    4: "inequality constraints incompatible",
    8: "line search stalled",  # scipy: "Positive directional derivative for linesearch"
    9: "iteration limit",
}  # others: scipy's message


@dataclass(frozen=True, eq=False)
class SmoothProblem:
    """The push-off problem for gradient solvers, in scaled variables z in [0, 1]^43.

    Attributes
    ----------
    bounds : ProblemBounds
    scaling : Scaling
        x = scaling.to_x(z).
    formulation, objective : str
        Reading of the impulse equations; ``"full"`` (eq 34) or ``"penalties"``.
    inputs, body : optional
        As for :func:`vaultlib.optimize.objective.evaluate` (None: the thesis's).
    row_scale : ndarray, shape (168,)
        1 / (max - min) of each implicit bound.
    """

    bounds: ProblemBounds
    scaling: Scaling
    formulation: str
    objective: str
    inputs: object
    body: object
    row_scale: np.ndarray

    def point(self, z) -> np.ndarray:
        """The variables x (.., 43) of z: ``scaling.to_x``, kept inside the box it maps.

        z outside [0, 1] (SLSQP may step 1e-16 past its bounds) and the round-off of the
        affine map (an ulp past a box edge) are brought back to the box's edge.
        """
        box = self.bounds.box()
        x = self.scaling.to_x(np.clip(np.asarray(z, dtype=float), 0.0, 1.0))
        return np.clip(x, box[:, 0], box[:, 1])

    def terms(self, z) -> obj.Terms:
        """Every term of eq 34 at z (43,) or (m, 43)."""
        return obj.evaluate(self.point(z), self.inputs, self.body,
                            formulation=self.formulation)  # fmt: skip

    def value(self, z) -> float | np.ndarray:
        """The objective (eq 34 or its penalties) at z (43,) or (m, 43)."""
        t = self.terms(z)
        return t.j if self.objective == "full" else t.penalties

    def reward_and_excess(self, z) -> tuple[np.ndarray, np.ndarray]:
        """-(J1 + J2) (0 for ``"penalties"``), (m,), and the band excesses (m, 8) at z (m, 43).

        For one point z (43,): a float and (8,), computed in plain floats
        (:func:`vaultlib.optimize.objective.evaluate`'s single-point path, the same numbers as
        row 0 of ``z[None]``'s, in about half the time).
        """
        t = self.terms(z)
        if self.objective == "full":
            reward = -(t.j1 + t.j2)
        else:
            reward = 0.0 if np.ndim(t.j) == 0 else np.zeros_like(t.j)
        return reward, obj.band_excess(t, self.inputs)

    def constraints(self, z) -> np.ndarray:
        """Implicit constraints in units of their bound's range (168,) at z (43,); >= 0 ok."""
        return implicit.implicit_constraints(self.point(z), self.bounds) * self.row_scale

    def jacobian(self, z) -> np.ndarray:
        """Exact Jacobian (168, 43) of :meth:`constraints` at z."""
        jac = implicit.implicit_jacobian(self.point(z))
        return jac * self.row_scale[:, None] * self.scaling.width


def smooth_problem(
    bounds: ProblemBounds, *, formulation: str, objective: str, inputs=None, body=None
) -> SmoothProblem:
    """The :class:`SmoothProblem` of given bounds, reading and objective (checked)."""
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    obj._check_formulation(formulation)
    rng = np.broadcast_to((bounds.upper - bounds.lower)[..., None], (3, 7, 4)).ravel()
    if np.any(rng <= 0):
        raise ValueError("bounds: an implicit bound has max <= min (no range to scale by)")
    scale = 1.0 / np.concatenate([rng, rng])
    scale.flags.writeable = False
    return SmoothProblem(bounds, Scaling.from_bounds(bounds), formulation, objective, inputs,
                         body, scale)  # fmt: skip


@dataclass(frozen=True)
class LocalRun:
    """One local search: where it ended and how.

    Attributes
    ----------
    z : ndarray, shape (43,)
        Scaled end point: the best feasible iterate (projected if the solver's was not).
    fun : float
        Objective there (eq 34 or its penalties, evaluated directly).
    status : str
        The last stage's termination: "converged", "iteration limit", "line search stalled",
        "time limit", "evaluation limit", "inequality constraints incompatible" or the
        solver's own message.
    nit : int
        Iterations over all stages.
    nfev : int
        Objective evaluations in points, every stencil point included.
    wall : float
        Seconds (wall clock).
    cpu : float
        CPU seconds of this process spent in the search (on a shared machine the wall time
        grows with the load, this does not).
    """

    z: np.ndarray
    fun: float
    status: str
    nit: int
    nfev: int
    wall: float
    cpu: float


class _Epigraph:
    """The smooth reformulation (module docstring) of a SmoothProblem, with a stencil cache."""

    def __init__(self, p: SmoothProblem, h: float = FD_STEP):
        self.p, self.h, self.key, self.point_key, self.nfev = p, h, None, None, 0
        self.best_z, self.best_f = None, np.inf

    def _stencil(self, z):
        key = z.tobytes()
        if key != self.key:
            n, e = len(z), self.h * np.eye(len(z))
            r, ex = self.p.reward_and_excess(np.vstack([z[None], z + e, z - e]))
            self.nfev += 2 * n + 1
            self.key = key
            self.r, self.ex = r[0], ex[0]
            self.dr = (r[1 : n + 1] - r[n + 1 :]) / (2 * self.h)
            self.dex = ((ex[1 : n + 1] - ex[n + 1 :]) / (2 * self.h)).T  # (8, n)
        return self

    def _point(self, z):
        """Reward and excess at z alone (one evaluation; the stencil's centre if cached)."""
        key = z.tobytes()
        if key == self.key:
            return self.r, self.ex
        if key != self.point_key:
            self.nfev += 1
            self.point_key, self.point = key, self.p.reward_and_excess(z)
        return self.point

    def fun(self, w, scale):
        z, s = w[:-N_BANDS], w[-N_BANDS:]
        return (self._point(z)[0] + s @ s) / scale

    def grad(self, w, scale):
        z, s = w[:-N_BANDS], w[-N_BANDS:]
        return np.concatenate([self._stencil(z).dr, 2 * s]) / scale

    def cons(self, w):
        z, s = w[:-N_BANDS], w[-N_BANDS:]
        return np.concatenate([self.p.constraints(z), s - self._point(z)[1]])

    def jac(self, w):
        z = w[:-N_BANDS]
        top = np.hstack([self.p.jacobian(z), np.zeros((len(self.p.row_scale), N_BANDS))])
        return np.vstack([top, np.hstack([-self._stencil(z).dex, np.eye(N_BANDS)])])

    def start(self, z) -> np.ndarray:
        """(z, s) with the tight auxiliaries s = max(0, excess(z))."""
        return np.concatenate([z, np.maximum(self._point(z)[1], 0.0)])

    def offer(self, z) -> None:
        """Keep z if it meets every bound and beats the best so far (true objective)."""
        z = np.clip(z, 0.0, 1.0)
        if self.p.constraints(z).min() >= 0.0:
            r, ex = self._point(z)
            f = r + float(np.sum(np.maximum(ex, 0.0) ** 2))
            if f < self.best_f:
                self.best_z, self.best_f = z.copy(), f


def _slsqp(ep: _Epigraph, w, scale, maxiter, n):
    res = minimize(
        ep.fun, w, args=(scale,), jac=ep.grad, method="SLSQP",
        bounds=[(0.0, 1.0)] * n + [(0.0, None)] * N_BANDS,
        constraints=[{"type": "ineq", "fun": ep.cons, "jac": ep.jac}],
        callback=lambda wk: ep.offer(wk[:n]), options={"maxiter": maxiter, "ftol": SLSQP_FTOL},
    )  # fmt: skip
    return res, SLSQP_STATUS.get(int(res.status), str(res.message)), int(res.nit)


def _trust_constr(ep: _Epigraph, w, scale, maxiter, time_limit, maxfev, n):
    t_end = time.perf_counter() + time_limit
    hit = []

    def stop(wk, *_):
        ep.offer(wk[:n])
        if time.perf_counter() > t_end:
            hit.append("time limit")
        elif ep.nfev >= maxfev:
            hit.append("evaluation limit")
        return bool(hit)

    res = minimize(
        ep.fun, w, args=(scale,), jac=ep.grad, hess=BFGS(), method="trust-constr",
        callback=stop, bounds=Bounds(np.r_[np.zeros(n), np.zeros(N_BANDS)],
                                     np.r_[np.ones(n), np.full(N_BANDS, np.inf)]),
        constraints=[NonlinearConstraint(ep.cons, 0.0, np.inf, jac=ep.jac, hess=BFGS())],
        options={"maxiter": maxiter, "gtol": 1e-8, "xtol": 1e-10},
    )  # fmt: skip
    if hit:
        status = hit[0]
    elif res.status in (1, 2):
        status = "converged"
    elif res.status == 0:
        status = "iteration limit"
    else:
        status = str(res.message)
    return res, status, int(res.nit)


def solve_local(
    problem: SmoothProblem,
    z0,
    *,
    method: str = "slsqp",
    maxiter: int = 200,
    time_limit: float = np.inf,
    maxfev: int | None = None,
) -> LocalRun:
    """SLSQP or trust-constr from a feasible z0, in :data:`STAGES` stages (module docstring).

    Parameters
    ----------
    problem : SmoothProblem
    z0 : array_like, shape (43,)
        Feasible scaled start (ValueError if it violates an implicit bound).
    method : {"slsqp", "trust-constr"}, keyword-only
    maxiter : int, keyword-only
        Iterations per stage.
    time_limit : float, keyword-only
        Seconds per stage after which trust-constr is stopped (status "time limit"): a
        safety net only, since a search it stops depends on the machine's speed.
    maxfev : int, optional, keyword-only
        Evaluations (points) after which trust-constr is stopped (status "evaluation
        limit"); SLSQP is bounded by ``maxiter`` only.

    Returns
    -------
    LocalRun
        The best iterate of any stage that meets every bound (the start included). A stage
        that ends outside an implicit bound (SLSQP meets them to its tolerance, ~1e-10) is
        projected to the nearest point meeting every bound with a margin of 1e-9 of the
        range (:func:`vaultlib.optimize.starts.project`, same t_c): that point is a candidate
        and the next stage starts there.
    """
    if method not in LOCAL_METHODS:
        raise ValueError(f"method must be one of {LOCAL_METHODS}, got {method!r}")
    z = np.clip(np.asarray(z0, dtype=float), 0.0, 1.0)
    if problem.constraints(z).min() < 0.0:
        raise ValueError("z0: the start violates an implicit constraint")
    with threadpool_limits(limits=1, user_api="blas"):
        return _solve(problem, z, method, int(maxiter), float(time_limit),
                      np.inf if maxfev is None else int(maxfev))  # fmt: skip


def _feasible(p: SmoothProblem, z) -> np.ndarray:
    """z itself if it meets every bound, else the nearest point that does (same t_c)."""
    z = np.clip(z, 0.0, 1.0)
    if p.constraints(z).min() >= 0.0:
        return z
    return p.scaling.to_z(project(p.point(z), p.bounds, margin=PROJECTION_MARGIN))


def _solve(p: SmoothProblem, z, method, maxiter, time_limit, maxfev) -> LocalRun:
    t0, c0 = time.perf_counter(), time.process_time()
    ep = _Epigraph(p)
    ep.offer(z)
    n, nit, status = len(z), 0, "converged"
    w = ep.start(z)
    scales = (max(1.0, abs(float(ep.fun(w, 1.0)))),) + (1.0,) * (STAGES - 1)
    for scale in scales:
        if method == "slsqp":
            res, status, k = _slsqp(ep, w, scale, maxiter, n)
        else:
            res, status, k = _trust_constr(ep, w, scale, maxiter, time_limit, maxfev, n)
        nit += k
        z, zf = np.clip(res.x[:n], 0.0, 1.0), _feasible(p, res.x[:n])
        ep.offer(zf)
        # go on from where the stage ended (a fresh quasi-Newton matrix), or from the nearest
        # feasible point if it ended outside a bound
        w = np.r_[z, np.maximum(res.x[n:], 0.0)] if np.array_equal(z, zf) else ep.start(zf)
    return LocalRun(ep.best_z, float(p.value(ep.best_z)), status, nit, ep.nfev,
                    time.perf_counter() - t0, time.process_time() - c0)  # fmt: skip
