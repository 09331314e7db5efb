"""The published optimum evaluated in the model: polynomials that reproduce Table IV.7.

:func:`match_table_iv7` finds polynomials, inside every bound, whose take-off state (HCMTO,
HVTO, VVTO, AMPSF, AHD at the printed THC) is Table IV.7's, so that the thesis's own optimum
can be given a value of eq 34 in this model (REPRODUCTION-NOTES §9).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import minimize
from threadpoolctl import threadpool_limits

from vaultlib import thesis
from vaultlib.optimize import implicit
from vaultlib.optimize import objective as obj
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.performance import table_iv7
from vaultlib.optimize.problem import fd_gradient
from vaultlib.optimize.starts import Scaling, feasible_start, lp_rows

MATCHED = ("HCMTO", "HVTO", "VVTO", "AMPSF", "AHD")  # take-off targets of match_table_iv7
_MATCH_SCALE = np.array([1e-3, 1e-3, 1e-3, 1e-2, 1e-3])  # m, m/s, m/s, kg m^2/s, rad

__all__ = ["MATCHED", "MatchResult", "match_table_iv7"]


@dataclass(frozen=True)
class MatchResult:
    """Polynomials reproducing a take-off state: x (43,), the table there, residuals, success."""

    x: np.ndarray
    table: pd.Series
    residuals: pd.Series
    success: bool
    message: str


# One BLAS thread, as every search of vaultlib.optimize: the match's last digits moved by 2e-12
# between one and two OpenBLAS threads (its products are small; more threads only wait).
@threadpool_limits.wrap(limits=1, user_api="blas")
def match_table_iv7(
    formulation: str = "physical",
    *,
    targets: pd.Series | None = None,
    bounds: ProblemBounds | None = None,
    inputs=None,
    body=None,
    maxiter: int = 300,
) -> MatchResult:
    """Find feasible polynomials whose take-off state is Table IV.7's (at its THC).

    Least squares on HCMTO, HVTO, VVTO, AMPSF and AHD (scaled by 1 mm, 1 mm/s, 1 mm/s,
    0.01 kg m^2/s, 1 mrad; divided by its start value) over the 42 scaled coefficients at
    fixed t_c = THC, subject to the box and the (then linear) implicit constraints; SLSQP from
    :func:`feasible_start`.
    """
    b = ProblemBounds.thesis() if bounds is None else bounds
    tgt = targets if targets is not None else _published()
    t_c = float(tgt["THC"])
    start = feasible_start(t_c, b)
    sc = Scaling.from_bounds(b)
    want = np.array([tgt[k] for k in MATCHED], dtype=float)

    def state(zc):
        zc = np.atleast_2d(zc)
        z = np.column_stack([zc, np.full(len(zc), sc.to_z(start.x)[-1])])
        x = sc.to_x(z)
        x[:, -1] = t_c
        t = obj.evaluate(x, inputs, body, formulation=formulation)
        return np.column_stack([t.ycm, t.vh, t.vv, t.am, t.ahd]), x

    def fun(zc):
        s, _ = state(zc)
        return np.sum(((s - want) / _MATCH_SCALE) ** 2, axis=1)

    aw, up_lo, up_hi = lp_rows(t_c, b)
    lin = {
        "type": "ineq",
        "fun": lambda zc: np.concatenate([aw @ zc + up_lo, up_hi - aw @ zc]),
        "jac": lambda zc: np.vstack([aw, -aw]),
    }
    z0 = sc.to_z(start.x)[:-1]
    f0 = max(float(fun(z0)[0]), 1.0)  # normalised objective: SLSQP's subproblems stay sane
    res = minimize(
        lambda zc: float(fun(zc)[0]) / f0, z0, jac=lambda zc: fd_gradient(fun, zc) / f0,
        bounds=[(0, 1)] * len(z0), constraints=[lin], method="SLSQP",
        options={"maxiter": maxiter, "ftol": 1e-16},
    )  # fmt: skip
    s, x = state(res.x)
    x = x[0]
    bad = implicit.violations(x, b, tol=1e-9)
    resid = pd.Series(s[0] - want, index=list(MATCHED), name="model - Table IV.7")
    return MatchResult(x, table_iv7(x, inputs, body, formulation=formulation), resid,
                       bool(res.success) and not bad, str(res.message))  # fmt: skip


def _published() -> pd.Series:
    return thesis.table("IV.7")["value"]
