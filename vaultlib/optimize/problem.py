"""The push-off problem shared by every solver: checked set-up, scaled problem, result type.

The problem (Gervais 1986, ch. III.D and IV.B): minimise eq 34 (:mod:`vaultlib.optimize.objective`)
over the 43 variables (42 quintic coefficients and t_c) within Table IV.5's box and t_c's range,
subject to the 168 implicit constraints of eqs 41-43 (:mod:`vaultlib.optimize.implicit`).
:func:`prepare` checks bounds and start and returns the problem in scaled variables z in
[0, 1]^43 (:class:`vaultlib.optimize.starts.Scaling`); :func:`make_result` assembles the
:class:`PushoffResult` every solver returns. The central-difference gradient of a vectorized
function (:func:`fd_gradient`, its stencil evaluated in one call) serves the Table IV.7 match
(:mod:`vaultlib.optimize.published`); the gradient searches (:mod:`vaultlib.optimize.local`)
evaluate their stencils the same way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from vaultlib.optimize import implicit, ritz
from vaultlib.optimize import objective as obj
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.performance import table_iv7
from vaultlib.optimize.starts import Scaling, StartPoint, feasible_start

OBJECTIVES = ("full", "penalties")
FD_STEP = 1e-6  # central-difference step in scaled variables (box fraction)


@dataclass(frozen=True)
class PushoffResult:
    """Result of one optimization of the push-off.

    Attributes
    ----------
    x : ndarray, shape (43,)
        Optimal variables (coefficients coordinate-major, then t_c in s).
    coefs : ndarray, shape (7, 6)
        The same coefficients as a table (row x1..x7, column a0..a5).
    t_c : float
        Contact time (s).
    table : pandas.Series
        Table IV.7's variables at the optimum (:func:`vaultlib.optimize.performance.table_iv7`).
    terms : vaultlib.optimize.objective.Terms
        Every term of eq 34 at the optimum.
    j_full, j_penalties : float
        Eq 34 and its penalty-only part at the optimum.
    formulation, objective, method : str
        Reading of the impulse equations; ``"full"`` or ``"penalties"``; solver.
    runs : tuple
        One ``scipy.optimize.OptimizeResult`` a run (``history`` dict for the Complex).
    nfev : int
        Objective evaluations (points) over all runs.
    wall_time : float
        Seconds for the optimization (start excluded).
    start : StartPoint
        The start used.
    problem : PushoffProblem
        The problem solved (:class:`vaultlib.optimize.pushoff.PushoffProblem`): the body, the
        bounds and the inputs the result belongs to.
    """

    x: np.ndarray
    coefs: np.ndarray
    t_c: float
    table: pd.Series
    terms: obj.Terms
    j_full: float
    j_penalties: float
    formulation: str
    objective: str
    method: str
    runs: tuple
    nfev: int
    wall_time: float
    start: StartPoint
    problem: object

    @property
    def history(self) -> pd.DataFrame:
        """Best value after each iteration over all runs: columns run, iteration, fun, nfev."""
        parts = []
        offset = 0
        for i, r in enumerate(self.runs):
            h = getattr(r, "history", None) or {}
            if "fun" not in h:
                continue
            n = len(h["fun"])
            parts.append(pd.DataFrame({
                "run": i + 1, "iteration": offset + np.arange(1, n + 1), "fun": h["fun"],
                "nfev": h["nfev"],
            }))  # fmt: skip
            offset += n
        return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def scaled_problem(
    bounds: ProblemBounds, *, formulation: str, objective: str, inputs=None, body=None
):
    """Objective f(Z) and implicit constraints g(Z) >= 0 on scaled variables, vectorized.

    Z (43,) or (m, 43) -> f () or (m,), g (168,) or (m, 168). A batch of one row (how the
    Complex evaluates its one point a step) goes to the objective's plain-float path of a
    single point (:func:`vaultlib.optimize.objective.evaluate`: the same numbers, ~30 % less
    CPU) and comes back as shape (1,).
    """
    if objective not in OBJECTIVES:
        raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    obj._check_formulation(formulation)
    sc = Scaling.from_bounds(bounds)

    def fun(z):
        z = np.asarray(z, dtype=float)
        if z.ndim == 2 and len(z) == 1:
            return np.array([fun(z[0])])
        return obj.objective(sc.to_x(z), inputs, body, formulation=formulation, which=objective)

    def cons(z):
        return implicit.implicit_constraints(sc.to_x(z), bounds)

    return fun, cons, sc


def prepare(bounds, start, *, formulation: str, objective: str, inputs=None, body=None):
    """Checked bounds, start and scaled problem shared by every solver of the push-off.

    Returns ``(bounds, start, x0, (fun, cons, scaling))``: Tables IV.4-IV.6 when ``bounds``
    is None, the max-margin LP start at the longest t_c when ``start`` is None; a start that
    violates a bound raises ValueError (never clipped).
    """
    b = ProblemBounds.thesis() if bounds is None else bounds
    b.check()
    start = feasible_start(b.t_c[1], b) if start is None else start
    x0 = check_start(start.x, b)
    problem = scaled_problem(
        b, formulation=formulation, objective=objective, inputs=inputs, body=body
    )
    return b, start, x0, problem


def check_start(x, bounds: ProblemBounds) -> np.ndarray:
    """x as a (43,) array; ValueError listing every violated bound (never clipped)."""
    x = np.asarray(x, dtype=float)
    if x.shape != (ritz.N_VARS,):
        raise ValueError(f"start must have {ritz.N_VARS} variables, got shape {x.shape}")
    bad = implicit.violations(x, bounds)
    if bad:
        raise ValueError("start violates the constraints: " + "; ".join(bad))
    return x


def make_result(x, *, runs, nfev, wall, start, method, problem) -> PushoffResult:
    """Assemble a :class:`PushoffResult` at x of ``problem`` (a
    :class:`~vaultlib.optimize.pushoff.PushoffProblem`; used by every solver)."""
    f, inputs, body = problem.formulation, problem.inputs, problem.body
    terms = obj.evaluate(x, inputs, body, formulation=f)
    coefs, t_c = ritz.unpack(x)
    return PushoffResult(
        x=np.array(x, dtype=float), coefs=coefs, t_c=float(t_c),
        table=table_iv7(x, inputs, body, formulation=f), terms=terms,
        j_full=float(terms.j), j_penalties=float(terms.penalties), formulation=f,
        objective=problem.objective, method=method, runs=tuple(runs), nfev=int(nfev),
        wall_time=float(wall), start=start, problem=problem,
    )  # fmt: skip


def fd_gradient(f, z, *, h: float = FD_STEP) -> np.ndarray:
    """Central-difference gradient of a vectorized f ((m, n) -> (m,)) at z (n,), one call."""
    z = np.asarray(z, dtype=float)
    e = h * np.eye(len(z))
    v = np.asarray(f(np.vstack([z + e, z - e])), dtype=float)
    return (v[: len(z)] - v[len(z) :]) / (2 * h)
