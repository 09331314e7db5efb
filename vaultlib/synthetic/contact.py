"""The horse-contact phase of the synthetic reconstruction: a physically consistent push-off.

Each of the seven coordinates is a clamped quintic B-spline on [0, t_c] (time from hand
contact). The coefficients solve (SLSQP, analytic Jacobians)

    minimise   integral of sum_c qddot_c^2 dt                      (smoothness)
    subject to the state at t = 0 giving HVHC, VVHC, AMPF, AHC      (Table IV.1)
               the state at t_c giving HCMTO, HVTO, VVTO, AMPSF, AHD, F(t_c) = 0, dH/dt(t_c) = 0
               |dH/dt - (r_w - r_cm) x F| <= cop F_y               (centre of pressure)
               |F_x| <= friction F_y                                (friction cone)
               Table IV.4 position, velocity and acceleration bounds at every instant
               (on the B-spline coefficients: convex hull), Table IV.8's at t_c,

with F = M (a_cm + g y) the horse's reaction on the hands (REPRODUCTION-NOTES §8). The start
is staged: kinematic targets first, then the centre-of-pressure equation, then friction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from vaultlib import thesis
from vaultlib.constants import G
from vaultlib.segments import BodyModel
from vaultlib.synthetic.model import centroidal, chain_constants, complex_step_jacobian

DEGREE = 5
START_TARGETS = ("HVHC", "VVHC", "AMPF", "AHC")
END_TARGETS = ("HCMTO", "HVTO", "VVTO", "AMPSF", "AHD")
# a neutral configuration (x1..x7) at hand contact and at take-off, only to start the solver
TAKEOFF_MARGIN = 0.03  # rad inside Table IV.8's angle ranges at take-off
STAGES = ("kinematic", "cop", "hard")  # the staged start, see solve_contact
_GUESS_START = np.array([2.70, 1.40, 0.85, -0.10, 0.90, 0.30, -0.20])
_GUESS_END = np.array([2.75, 1.42, 1.60, -0.25, 0.60, 0.00, -0.10])


@dataclass(frozen=True)
class ContactMotion:
    """A contact-phase motion: seven clamped quintic B-splines on [0, tc].

    Attributes
    ----------
    tc : float
        Contact time (s).
    knots : ndarray, shape (n_coef + 6,)
    coef : ndarray, shape (n_coef, 7)
        B-spline coefficients of x1..x7 (m, rad).
    info : dict
        Solver report: ``success``, ``message``, ``nit``, residuals.
    """

    tc: float
    knots: np.ndarray
    coef: np.ndarray
    info: dict

    def state(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, qdot, qddot (n, 7) at times ``t`` (s from hand contact, within [0, tc])."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        spl = BSpline(self.knots, self.coef, DEGREE, extrapolate=False)
        return spl(t), spl.derivative(1)(t), spl.derivative(2)(t)


def clamped_knots(tc: float, n_coef: int) -> np.ndarray:
    """Clamped, uniform knot vector of a quintic spline with ``n_coef`` coefficients on [0, tc]."""
    inner = np.linspace(0.0, tc, n_coef - DEGREE + 1)
    return np.concatenate([np.zeros(DEGREE), inner, np.full(DEGREE, tc)])


def _basis(knots: np.ndarray, t: np.ndarray) -> list[np.ndarray]:
    n = len(knots) - DEGREE - 1
    spl = BSpline(knots, np.eye(n), DEGREE, extrapolate=False)
    return [spl(t), spl.derivative(1)(t), spl.derivative(2)(t)]


def _endpoint_fun(targets: dict, const, scale_h: float):
    """Residuals of the Table IV.1 targets, pointwise (n, 11): the first four are used at
    t = 0, the other seven at t = tc. Complex-safe (the angles enter through sin and cos)."""
    a_hc, a_hd = targets["AHC"], targets["AHD"]

    def fun(q, qd, qdd):
        o = centroidal(q, qd, qdd, const)
        rho, v, h, acc = o["rho"], o["v_cm"], o["H"], o["a_cm"]
        rows = [
            v[:, 0] - targets["HVHC"],
            v[:, 1] - targets["VVHC"],
            (h - targets["AMPF"]) / scale_h,
            np.sin(a_hc) * (-rho[:, 0]) - np.cos(a_hc) * rho[:, 1],  # wrist-CM line at AHC
            o["cm"][:, 1] - targets["HCMTO"],
            v[:, 0] - targets["HVTO"],
            v[:, 1] - targets["VVTO"],
            (h - targets["AMPSF"]) / scale_h,
            np.sin(a_hd) * (-rho[:, 0]) - np.cos(a_hd) * rho[:, 1],
            acc[:, 0] / G,  # F(t_c) = 0: the hands leave the horse without a force step
            acc[:, 1] / G + 1.0,
            o["Hdot"] / (const.mass * G),  # and without a moment (the CoP bound at F = 0)
        ]
        return np.stack(rows, -1)

    return fun


def _dynamics_fun(const, cop: float, friction: float | None):
    weight = const.mass * G

    def fun(q, qd, qdd):
        o = centroidal(q, qd, qdd, const)
        fx, fy, m = o["F"][:, 0], o["F"][:, 1], o["cop_moment"]
        rows = [cop * fy - m, cop * fy + m]
        if friction is not None:
            rows += [friction * fy - fx, friction * fy + fx]
        return np.stack(rows, -1) / weight

    return fun


def _chain(parts, bases):
    """Jacobian (n*m, n_coef*7) from pointwise derivatives and the basis matrices."""
    value, *derivs = parts
    jac = sum(np.einsum("pmc,pb->pmbc", d, b) for d, b in zip(derivs, bases, strict=True))
    return value.ravel(), jac.reshape(value.size, -1)


def _derivative_map(knots: np.ndarray, degree: int) -> np.ndarray:
    """Matrix taking B-spline coefficients to those of the derivative spline (degree - 1)."""
    n = len(knots) - degree - 1
    d = np.zeros((n - 1, n))
    for i in range(n - 1):
        f = degree / (knots[i + degree + 1] - knots[i + 1])
        d[i, i], d[i, i + 1] = -f, f
    return d


def _linear_bounds(knots, tc, postflight_lower, postflight_upper, mode: str, n_grid: int):
    """Table IV.4's bounds as linear rows on the coefficients, scaled to the bound widths.

    ``mode="hull"``: a B-spline lies inside the convex hull of its coefficients, so bounding
    the coefficients of the spline and of its first two derivative splines keeps position,
    velocity and acceleration inside the bounds at every instant (sufficient, conservative).
    ``mode="grid"``: the bounds at ``n_grid`` instants on [0, tc].
    """
    lower, upper = thesis.implicit_bounds()  # (3, 7)
    nb = len(knots) - DEGREE - 1
    if mode == "hull":
        d1 = _derivative_map(knots, DEGREE)
        maps = (np.eye(nb), d1, _derivative_map(knots[1:-1], DEGREE - 1) @ d1)
    elif mode == "grid":
        maps = _basis(knots, np.linspace(0.0, tc, n_grid))
    else:
        raise ValueError(f"bounds must be 'hull' or 'grid', got {mode!r}")
    rows, lo, hi = [], [], []
    for k, m in enumerate(maps):
        for c in range(7):
            block = np.zeros((len(m), nb, 7))
            block[:, :, c] = m
            rows.append(block.reshape(len(m), -1))
            lo.append(np.full(len(m), lower[k, c]))
            hi.append(np.full(len(m), upper[k, c]))
    for c in range(7):  # take-off: also inside Table IV.8's postflight range (clamped end),
        row = np.zeros((nb, 7))  # with a margin for the joint rates carried into the flight
        row[-1, c] = 1.0
        rows.append(row.reshape(1, -1))
        pad = TAKEOFF_MARGIN if c >= 2 else 0.0
        lo.append([max(postflight_lower[c] + pad, lower[0, c])])
        hi.append([min(postflight_upper[c] - pad, upper[0, c])])
    a = np.vstack(rows)
    lo, hi = np.concatenate(lo), np.concatenate(hi)
    width = np.maximum(hi - lo, 1e-6)
    return a / width[:, None], lo / width, hi / width


# One BLAS thread: the solve's products are small (threads only wait on each other: 19 s of CPU
# with two OpenBLAS threads on two cores, 1.7 s with one) and a threaded product rounds
# differently, so data/trials would depend on the machine's number of cores.
@threadpool_limits.wrap(limits=1, user_api="blas")
def solve_contact(
    targets: dict,
    body: BodyModel,
    *,
    n_coef: int = 10,
    n_colloc: int = 80,
    cop: float = 0.10,
    friction: float = 0.6,
    margin: float = 1.0,
    bounds: str = "hull",
    n_grid: int = 61,
    maxiter: int = 400,
    stages: tuple | None = None,
    wrist_x: float | None = None,
) -> ContactMotion:
    """Solve the contact phase for one trial's Table IV.1 values.

    Parameters
    ----------
    targets : dict
        THC (s) and the values named in ``START_TARGETS`` and ``END_TARGETS`` (SI, rad).
    body : BodyModel
    n_coef : int, keyword-only
        B-spline coefficients per coordinate.
    n_colloc : int, keyword-only
        Collocation points of the dynamics on [0, tc) (at tc: F = 0 and dH/dt = 0).
    cop : float, keyword-only
        Largest distance (m) of the centre of pressure from the wrist.
    friction : float, keyword-only
        Friction coefficient bounding |F_x| / F_y.
    margin : float, keyword-only
        The solver imposes ``margin * cop`` and ``margin * friction`` at the collocation points
        so that the nominal bounds also hold between them.
    bounds : {"hull", "grid"}, keyword-only
        How Table IV.4 is imposed: on the B-spline coefficients (every instant) or on
        ``n_grid`` instants.
    n_grid : int, keyword-only
        Grid size for ``bounds="grid"``.
    maxiter : int, keyword-only
        SLSQP iterations per stage.
    stages : sequence of str, keyword-only
        The staged start, default ``STAGES``: "kinematic" (Table IV.1 targets and bounds
        only), "cop" (+ centre of pressure, F(tc) = 0), "hard" (+ friction). A stage's result
        is kept only if it violates the constraints no more than its start (SLSQP returns its
        last iterate, and "iteration limit" often still ends at a feasible point).
    wrist_x : float, optional, keyword-only
        The wrist's x (m) at hand contact. Little else fixes where the vault stands along the
        film's x axis: the targets are velocities, heights and angles, the objective (the
        squared accelerations) does not change when the whole motion moves sideways, and only
        Table IV.8's position ranges bound that shift. Left free (None), the solver stops
        anywhere in that interval, at a place the processor's last bits decide (1.6e-5 m
        apart between two machines); given, the solution is unique.

    Returns
    -------
    ContactMotion
        ``info`` holds the largest residual of the equalities and the worst inequality.
    """
    missing = [k for k in ("THC", *START_TARGETS, *END_TARGETS) if k not in targets]
    if missing:
        raise ValueError(f"targets lacks {missing}")
    tc = float(targets["THC"])
    lo_c, hi_c = thesis.contact_time_bounds()
    if not lo_c <= tc <= hi_c:
        raise ValueError(f"targets['THC'] = {tc} s is outside Table IV.4's [{lo_c}, {hi_c}]")
    const = chain_constants(body)
    cop, friction = margin * cop, margin * friction
    knots = clamped_knots(tc, n_coef)
    scale_h = 100.0
    ends = _basis(knots, np.array([0.0, tc]))
    tcol = np.linspace(0.0, tc, n_colloc + 1)[:-1]  # t_c itself: F = 0 and dH/dt = 0 above
    bcol = _basis(knots, tcol)
    post = thesis.table("IV.8").xs("position", level="kind")
    a_lin, lo_lin, hi_lin = _linear_bounds(
        knots, tc, post["min"].to_numpy(), post["max"].to_numpy(), bounds, n_grid
    )
    grid = np.linspace(0.0, tc, 200)
    b2 = _basis(knots, grid)[2]
    wq = np.full(len(grid), grid[1] - grid[0])
    wq[[0, -1]] /= 2
    hess = np.kron(b2.T @ (wq[:, None] * b2), np.eye(7))  # c flattened as (n_coef, 7)
    ends_fun = _endpoint_fun(targets, const, scale_h)

    def states(x, bases):
        c = x.reshape(-1, 7)
        return [b @ c for b in bases]

    n_start = len(START_TARGETS)
    cache: dict = {}

    def eq(x):
        key = ("eq", x.tobytes())
        if key not in cache:
            value, jac = _chain(complex_step_jacobian(ends_fun, *states(x, ends)), ends)
            m = value.size // 2
            pick = np.r_[:n_start, m + n_start : 2 * m]
            if len(cache) > 8:
                cache.clear()
            cache[key] = value[pick], jac[pick]
        return cache[key]

    def dyn(x, fr):
        key = ("dyn", fr, x.tobytes())
        if key not in cache:
            fun = _dynamics_fun(const, cop, fr)
            if len(cache) > 8:
                cache.clear()
            cache[key] = _chain(complex_step_jacobian(fun, *states(x, bcol)), bcol)
        return cache[key]

    guess = _GUESS_START[None] + np.linspace(0, 1, n_coef)[:, None] * (_GUESS_END - _GUESS_START)
    if wrist_x is not None:  # the start already meets the placement
        guess[:, 0] += float(wrist_x) - guess[0, 0]
    x = guess.ravel()
    scale = {"objective": 1.0 / max(float(x @ hess @ x), 1e3)}

    def objective(x):
        k = scale["objective"]
        return k * float(x @ hess @ x), 2 * k * (hess @ x)

    lin = [
        {"type": "ineq", "fun": lambda x: a_lin @ x - lo_lin, "jac": lambda x: a_lin},
        {"type": "ineq", "fun": lambda x: hi_lin - a_lin @ x, "jac": lambda x: -a_lin},
    ]
    eqc = {"type": "eq", "fun": lambda x: eq(x)[0], "jac": lambda x: eq(x)[1]}

    def misplaced(x):  # x1 at t = 0 is its first B-spline coefficient (clamped knots)
        return 0.0 if wrist_x is None else float(x[0] - wrist_x)

    first = np.eye(1, x.size)  # the placement's Jacobian
    placed = (
        []
        if wrist_x is None
        else [{"type": "eq", "fun": lambda x: np.array([misplaced(x)]), "jac": lambda x: first}]
    )
    stages = list(STAGES if stages is None else stages)
    info = {}

    dynamics = {  # centre of pressure only ("cop") or with friction ("hard")
        stage: {
            "type": "ineq",
            "fun": lambda x, fr=fr: dyn(x, fr)[0],
            "jac": lambda x, fr=fr: dyn(x, fr)[1],
        }
        for stage, fr in (("cop", None), ("hard", friction))
    }

    def violation(x):
        lin_margin = min((a_lin @ x - lo_lin).min(), (hi_lin - a_lin @ x).min())
        return max(float(np.abs(eq(x)[0]).max()), abs(misplaced(x)),
                   -float(dyn(x, friction)[0].min()), -float(lin_margin))  # fmt: skip

    for stage in stages:
        if stage not in STAGES:
            raise ValueError(f"stages must be taken from {STAGES}, got {stage!r}")
        cons = [eqc, *placed, *lin] + ([dynamics[stage]] if stage in dynamics else [])
        res = minimize(objective, x, jac=True, method="SLSQP", constraints=cons,
                       options={"maxiter": maxiter, "ftol": 1e-12})  # fmt: skip
        better = violation(res.x) <= max(violation(x), 1e-8)
        x = res.x if better else x  # SLSQP returns its last iterate, which may have wandered
        info[stage] = {"success": bool(res.success), "message": str(res.message),
                       "nit": int(res.nit), "kept": bool(better)}  # fmt: skip
    info["max_equality_residual"] = float(np.abs(eq(x)[0]).max())
    info["min_dynamics_margin"] = float(dyn(x, friction)[0].min())
    info["min_bound_margin"] = float(min((a_lin @ x - lo_lin).min(), (hi_lin - a_lin @ x).min()))
    return ContactMotion(tc=tc, knots=knots, coef=x.reshape(-1, 7).copy(), info=info)
