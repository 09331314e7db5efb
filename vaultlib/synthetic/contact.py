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
from scipy.optimize import linprog, minimize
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
# phase-one stages, used before STAGES when a start is far from feasible: the squared
# violations of the targets ("targets", with the linear bounds held) or of the
# centre-of-pressure and friction bounds ("reaction", with the targets held) as the objective;
# sequential linear programmes on the L1 violations of everything ("slp"); least squares of
# the fitted quintics' excess over their ``pushoff`` intervals, everything else held ("pushoff")
PHASE_ONE = ("targets", "reaction", "slp", "pushoff")
# the largest violation (SI units of the targets, N of the reaction rows) a smoothness stage may
# leave: its result is kept when it holds every constraint to this, or better than its start
FEASIBILITY = 1e-7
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


def _dynamics_fun(const, cop: tuple[float, float], friction: float | None, floor=0.0):
    weight = const.mass * G
    behind, ahead = cop

    def fun(q, qd, qdd):
        o = centroidal(q, qd, qdd, const)
        fx, fy, m = o["F"][:, 0], o["F"][:, 1], o["cop_moment"]
        rows = [ahead * fy - m, m - behind * fy]  # behind <= s <= ahead, s F_y = m
        if friction is not None:
            rows += [friction * fy - fx, friction * fy + fx]
        # the push, at least floor body weights (complex_step_jacobian stacks copies of the
        # points: the floor repeats with them)
        rows.append(fy - np.resize(floor, fy.shape) * weight)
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


def _linear_bounds(
    knots,
    tc,
    postflight_lower,
    postflight_upper,
    mode: str,
    n_grid: int,
    implicit: tuple[np.ndarray, np.ndarray],
):
    """Table IV.4's bounds as linear rows on the coefficients, scaled to the bound widths.

    ``mode="hull"``: a B-spline lies inside the convex hull of its coefficients, so bounding
    the coefficients of the spline and of its first two derivative splines keeps position,
    velocity and acceleration inside the bounds at every instant (sufficient, conservative).
    ``mode="grid"``: the bounds at ``n_grid`` instants on [0, tc].
    """
    lower, upper = implicit  # (3, 7)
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


def _key(info: dict, stage: str) -> str:
    """``stage``, or ``stage_2``, ``stage_3``... when a stage runs again."""
    k, key = 1, stage
    while key in info:
        k += 1
        key = f"{stage}_{k}"
    return key


def fit_map(knots: np.ndarray, tc: float, dt: float) -> np.ndarray:
    """Matrix (6, n_coef) taking a coordinate's B-spline coefficients to the coefficients of
    the quintic fitted to it by least squares at the frames 0, dt, ... < tc: the thesis's fit
    of the contact rows (:func:`vaultlib.optimize.starts.fit_trial`), which is linear."""
    t = dt * np.arange(round(tc / dt))
    return np.linalg.pinv(np.vander(t, 6, increasing=True)) @ _basis(knots, t)[0]


def _pushoff_rows(knots, tc, dt, lower, upper):
    """Linear rows: the fitted quintics' coefficients (7, 6) inside [lower, upper], each row
    scaled by its Table IV.5 range width."""
    fmap = fit_map(knots, tc, dt)  # (6, nb)
    box_lo, box_hi = thesis.coefficient_bounds()
    width = (box_hi - box_lo).ravel()
    nb = fmap.shape[1]
    a = np.zeros((7, 6, nb, 7))
    for c in range(7):
        a[c, :, :, c] = fmap
    a = a.reshape(42, -1)
    return a / width[:, None], np.ravel(lower) / width, np.ravel(upper) / width


def _slp(
    x, eq, dyn, misplaced, hard, soft, *, maxiter: int, weight: float = 1e3, radius: float = 0.05
):
    """Phase one by sequential linear programming.

    Each step minimises, to first order, ``weight`` x the L1 violation of the targets, the
    placement and the reaction bounds, plus the L1 violation of the ``soft`` linear rows,
    inside the ``hard`` linear rows and a trust region (m, rad on the coefficients); a step is
    taken when the true merit falls. ``hard`` and ``soft`` are ``(a, lo, hi)``.

    Returns the point and a report: ``merit``, ``hard`` (the L1 violation of the targets and
    reaction), ``soft``, ``nit``.
    """
    n = x.size
    a_h, lo_h, hi_h = hard
    a_s, lo_s, hi_s = soft

    def parts(x):
        h = (float(np.abs(eq(x)[0]).sum()) + abs(misplaced(x))
             + float(-np.minimum(dyn(x)[0], 0).sum()))  # fmt: skip
        v = a_s @ x
        return h, float((np.maximum(lo_s - v, 0) + np.maximum(v - hi_s, 0)).sum())

    def merit(x):
        h, s = parts(x)
        return weight * h + s

    hx = a_h @ x
    if (hx < lo_h).any() or (hx > hi_h).any():  # start inside the hard rows: nearest in L1
        m = len(a_h)
        a_ub = np.block([[a_h, np.zeros((m, n))], [-a_h, np.zeros((m, n))],
                         [np.eye(n), -np.eye(n)], [-np.eye(n), -np.eye(n)]])  # fmt: skip
        b_ub = np.concatenate([hi_h, -lo_h, x, -x])
        res = linprog(np.r_[np.zeros(n), np.ones(n)], A_ub=a_ub, b_ub=b_ub,
                      bounds=[(None, None)] * n + [(0, None)] * n, method="highs")  # fmt: skip
        if res.status != 0:
            raise ValueError(f"the linear bounds of the push-off admit no motion: {res.message}")
        x = res.x[:n]
    current = merit(x)
    nit = 0
    first = np.zeros((1, n))
    first[0, 0] = 1.0
    for step in range(1, maxiter + 1):
        nit = step
        if radius < 1e-9 or parts(x)[0] < 1e-10 and parts(x)[1] < 1e-10:
            break
        r, jr = eq(x)
        r, jr = np.append(r, misplaced(x)), np.vstack([jr, first])
        d, jd = dyn(x)
        ne, nd, ns = len(r), len(d), len(a_s)
        z = np.zeros
        # variables: dz (n), te >= |r + jr dz| (ne), td >= -(d + jd dz) (nd), ts (ns) >= the
        # soft rows' excess; te, td, ts >= 0
        a_ub = np.block([
            [jr, -np.eye(ne), z((ne, nd)), z((ne, ns))],
            [-jr, -np.eye(ne), z((ne, nd)), z((ne, ns))],
            [-jd, z((nd, ne)), -np.eye(nd), z((nd, ns))],
            [a_s, z((ns, ne + nd)), -np.eye(ns)],
            [-a_s, z((ns, ne + nd)), -np.eye(ns)],
            [a_h, z((len(a_h), ne + nd + ns))],
            [-a_h, z((len(a_h), ne + nd + ns))],
        ])  # fmt: skip
        sx, hx = a_s @ x, a_h @ x
        b_ub = np.concatenate([-r, r, d, hi_s - sx, sx - lo_s, hi_h - hx, hx - lo_h])
        cost = np.concatenate([z(n), np.full(ne + nd, weight), np.ones(ns)])
        bounds = [(-radius, radius)] * n + [(0, None)] * (ne + nd + ns)
        res = linprog(cost, A_ub=a_ub, b_ub=b_ub, bounds=bounds, method="highs")
        if res.status != 0:
            radius /= 4
            continue
        trial = x + res.x[:n]
        value = merit(trial)
        if value < current:
            ratio = (current - value) / max(current - res.fun, 1e-300)
            x, current = trial, value
            radius = min(radius * 2, 1.0) if ratio > 0.75 else radius
        else:
            radius /= 4
    h, s = parts(x)
    return x, {"merit": current, "hard": h, "soft": s, "nit": nit, "radius": radius}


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
    push_floor: float = 0.0,
    cop: tuple[float, float] = (-0.10, 0.10),
    friction: float = 0.6,
    margin: float = 1.0,
    bounds: str = "hull",
    n_grid: int = 61,
    maxiter: int = 400,
    stages: tuple | None = None,
    wrist_x: float | None = None,
    implicit: tuple[np.ndarray, np.ndarray] | None = None,
    pushoff: tuple[np.ndarray, np.ndarray] | None = None,
    start: ContactMotion | None = None,
    fit_dt: float = 0.01,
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
    push_floor : float, keyword-only
        Least vertical reaction (body weights) at the collocation points of the first half of
        the contact: the force is imposed only at those points, and where it nears zero
        just after hand contact a floor keeps it from pulling between them.
    cop : (behind, ahead), keyword-only
        Where the centre of pressure may lie (m from the wrist along x, forward positive):
        ``behind * F_y <= s F_y <= ahead * F_y``.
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
        last iterate, and "iteration limit" often still ends at a feasible point). Phase-one
        stages (``PHASE_ONE``) may come first; once a smoothness stage runs, the ``pushoff``
        intervals become hard rows at the values reached.
    implicit : (lower, upper), each shape (3, 7), optional, keyword-only
        Table IV.4's position, velocity and acceleration bounds (default: the thesis's).
    pushoff : (lower, upper), each shape (7, 6), optional, keyword-only
        Target intervals of the quintic fitted to the motion's frames (the thesis's fit,
        :func:`fit_map`), each coefficient x1..x7 by power 0..5: the "slp" and "pushoff"
        stages pull the fit into them (soft rows, scaled by Table IV.5's widths).
    start : ContactMotion, optional, keyword-only
        A motion to start from (least squares onto this solve's knot vector).
    fit_dt : float, keyword-only
        The frame interval (s) of the fit ``pushoff`` refers to.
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
    cop, friction = (margin * cop[0], margin * cop[1]), margin * friction
    knots = clamped_knots(tc, n_coef)
    scale_h = 100.0
    ends = _basis(knots, np.array([0.0, tc]))
    tcol = np.linspace(0.0, tc, n_colloc + 1)[:-1]  # t_c itself: F = 0 and dH/dt = 0 above
    floor = np.where(tcol < tc / 2, push_floor, 0.0)  # (n_colloc,)
    bcol = _basis(knots, tcol)
    post = thesis.table("IV.8").xs("position", level="kind")
    implicit = thesis.implicit_bounds() if implicit is None else implicit
    a_lin, lo_lin, hi_lin = _linear_bounds(
        knots, tc, post["min"].to_numpy(), post["max"].to_numpy(), bounds, n_grid, implicit
    )
    soft_rows = (np.zeros((0, 7 * n_coef)), np.zeros(0), np.zeros(0))
    if pushoff is not None:
        soft_rows = _pushoff_rows(knots, tc, fit_dt, *pushoff)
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
            fun = _dynamics_fun(const, cop, fr, floor)
            if len(cache) > 8:
                cache.clear()
            cache[key] = _chain(complex_step_jacobian(fun, *states(x, bcol)), bcol)
        return cache[key]

    guess = _GUESS_START[None] + np.linspace(0, 1, n_coef)[:, None] * (_GUESS_END - _GUESS_START)
    if start is not None:  # a motion to start from, by least squares on this knot vector
        grid_s = np.linspace(0.0, tc, 400)
        guess = np.linalg.lstsq(_basis(knots, grid_s)[0], start.state(grid_s)[0], rcond=None)[0]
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

    def targets_misfit(x):
        value, jac = eq(x)
        off = misplaced(x)
        grad = 2 * value @ jac
        grad[0] += 2 * off
        return float(value @ value + off**2), grad

    soft_held = {"done": False}

    def soft_misfit(x):
        a, lo, hi = soft_rows
        v = a @ x
        excess = np.maximum(v - hi, 0) - np.maximum(lo - v, 0)
        return float(excess @ excess), 2 * excess @ a

    def reaction_misfit(x):
        value, jac = dyn(x, friction)
        short = np.minimum(value, 0.0)
        return float(short @ short), 2 * short @ jac

    info = {}

    dynamics = {  # centre of pressure only ("cop") or with friction ("hard")
        stage: {
            "type": "ineq",
            "fun": lambda x, fr=fr: dyn(x, fr)[0],
            "jac": lambda x, fr=fr: dyn(x, fr)[1],
        }
        for stage, fr in (("cop", None), ("hard", friction))
    }

    def violation(x, held: str = "hard"):
        """The worst violation of what stage ``held`` holds as constraints."""
        parts = [-float(min((a_lin @ x - lo_lin).min(), (hi_lin - a_lin @ x).min()))]
        if held != "targets":
            parts += [float(np.abs(eq(x)[0]).max()), abs(misplaced(x))]
        if held not in PHASE_ONE or held == "pushoff":
            parts.append(-float(dyn(x, friction)[0].min()))
        return max(parts)

    for stage in stages:
        if stage not in STAGES + PHASE_ONE:
            raise ValueError(f"stages must be taken from {STAGES + PHASE_ONE}, got {stage!r}")
        if stage == "slp":
            x, info[_key(info, stage)] = _slp(x, eq, lambda x: dyn(x, friction), misplaced,
                                  (a_lin, lo_lin, hi_lin), soft_rows, maxiter=maxiter)  # fmt: skip
            continue
        if stage in STAGES and len(soft_rows[0]) and not soft_held["done"]:
            # the smoothness stages hold what the phase-one stages reached on the soft rows
            reached = soft_rows[0] @ x
            a_lin = np.vstack([a_lin, soft_rows[0]])
            lo_lin = np.concatenate([lo_lin, np.minimum(soft_rows[1], reached)])
            hi_lin = np.concatenate([hi_lin, np.maximum(soft_rows[2], reached)])
            lin = [
                {
                    "type": "ineq",
                    "fun": lambda x, a=a_lin, lo=lo_lin: a @ x - lo,
                    "jac": lambda x, a=a_lin: a,
                },
                {
                    "type": "ineq",
                    "fun": lambda x, a=a_lin, hi=hi_lin: hi - a @ x,
                    "jac": lambda x, a=a_lin: -a,
                },
            ]
            soft_held["done"] = True
        if stage == "pushoff":
            fun = soft_misfit
            cons = [eqc, *placed, *lin, dynamics["hard"]]
        elif stage == "targets":
            fun, cons = targets_misfit, lin
        elif stage == "reaction":
            fun, cons = reaction_misfit, [eqc, *placed, *lin]
        else:
            fun = objective
            cons = [eqc, *placed, *lin] + ([dynamics[stage]] if stage in dynamics else [])
        res = minimize(fun, x, jac=True, method="SLSQP", constraints=cons,
                       options={"maxiter": maxiter, "ftol": 1e-12})  # fmt: skip
        if stage in PHASE_ONE:  # kept when it fits better and holds what it held
            better = fun(res.x)[0] < fun(x)[0] and violation(res.x, stage) <= max(
                violation(x, stage), 1e-8
            )
        else:
            better = violation(res.x) <= max(violation(x), FEASIBILITY)
        x = res.x if better else x  # SLSQP returns its last iterate, which may have wandered
        info[_key(info, stage)] = {
            "success": bool(res.success),
            "message": str(res.message),
            "nit": int(res.nit),
            "kept": bool(better),
            "violation": violation(res.x, stage),
            "misfit": float(fun(res.x)[0]),
        }
    info["max_equality_residual"] = float(np.abs(eq(x)[0]).max())
    info["min_dynamics_margin"] = float(dyn(x, friction)[0].min())
    info["min_bound_margin"] = float(min((a_lin @ x - lo_lin).min(), (hi_lin - a_lin @ x).min()))
    return ContactMotion(tc=tc, knots=knots, coef=x.reshape(-1, 7).copy(), info=info)
