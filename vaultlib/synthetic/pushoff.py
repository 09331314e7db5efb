"""Which trial holds each end of Table IV.5's ranges, and a start that does (issue 25).

The thesis fitted a quintic to each trial's push-off and took, for each of the 42 polynomial
coefficients, the minimum and maximum over its three trials as Table IV.5. For the
reconstruction to give that table back, one trial must hold the lower end of each range and
another the upper end. Which trial holds which is not printed. It is chosen here, coordinate by
coordinate, by a mixed-integer linear program over the three trials' B-spline coefficients:

* each trial's fitted quintic (least squares at its contact frames, :func:`fit_map`) lies in
  every Table IV.5 range, within ``tol`` of its width;
* for each coefficient one trial lies within ``tol`` of the lower end and another within
  ``tol`` of the upper end (binary choices);
* Table IV.4's positions and velocities hold at every grid instant of each trial's contact, and
  its accelerations with the smallest common excess (in units of the range width) that makes
  the rest possible; each trial's take-off lies inside Table IV.8's ranges;
* a small L1 cost on the accelerations picks a smooth motion among the feasible ones.

The programme is linear because the fit is (the fitted coefficients are a fixed matrix times the
spline's). Table IV.1's targets and the push-off's dynamics are not linear and are left to
:func:`vaultlib.synthetic.contact.solve_contact`, which starts from these splines. HiGHS solves
each coordinate in seconds; the result does not depend on the processor's last bits unless two
assignments tie exactly.
"""

from __future__ import annotations

import contextlib
import os
import sys
from dataclasses import dataclass

import numpy as np
from scipy.optimize import Bounds, LinearConstraint, milp

from vaultlib import thesis
from vaultlib.synthetic.contact import TAKEOFF_MARGIN, _basis, clamped_knots, fit_map

TOLERANCE = 0.05  # of each Table IV.5 range's width: how near an end counts as at it
N_GRID = 61  # instants of each contact at which Table IV.4 holds
SMOOTHING = 1e-4  # weight of the L1 acceleration cost against the excess


@dataclass(frozen=True)
class PushoffPlan:
    """The assignment of Table IV.5's range ends to trials, and splines that realise it.

    Attributes
    ----------
    lower_trial, upper_trial : ndarray of int, shape (7, 6)
        Index (0, 1, 2 = the ``tcs`` order) of the trial at the lower / upper end of each
        coefficient's range (coordinate x1..x7, power 0..5).
    start : ndarray, shape (3, n_coef, 7)
        Each trial's B-spline coefficients (clamped quintic on [0, t_c]).
    acceleration_excess : ndarray, shape (7,)
        The smallest excess over Table IV.4's acceleration range (in units of its width) that
        the assignment needs, per coordinate; 0 where none.
    tol : float
    """

    lower_trial: np.ndarray
    upper_trial: np.ndarray
    start: np.ndarray
    acceleration_excess: np.ndarray
    tol: float

    def targets(self, trial: int) -> tuple[np.ndarray, np.ndarray]:
        """The interval (lower, upper), each (7, 6), of trial ``trial``'s fitted coefficients."""
        lo, hi = thesis.coefficient_bounds()
        width = hi - lo
        lower = np.where(self.upper_trial == trial, hi - self.tol * width, lo - self.tol * width)
        upper = np.where(self.lower_trial == trial, lo + self.tol * width, hi + self.tol * width)
        return lower, upper


@contextlib.contextmanager
def _quiet_stdout():
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


def plan(tcs, *, n_coef: int = 14, tol: float = TOLERANCE, dt: float = 0.01) -> PushoffPlan:
    """Solve the assignment for three trials with contact times ``tcs`` (s); see the module."""
    tcs = [float(t) for t in tcs]
    if len(tcs) != 3:
        raise ValueError(f"Table IV.5 was taken over three trials; got {len(tcs)} contact times")
    lo, hi = thesis.coefficient_bounds()
    width = hi - lo
    imp_lo, imp_hi = thesis.implicit_bounds()
    post = thesis.table("IV.8").xs("position", level="kind")
    post_lo, post_hi = post["min"].to_numpy(), post["max"].to_numpy()
    nb, ng = n_coef, N_GRID
    bases = []
    for tc in tcs:
        knots = clamped_knots(tc, nb)
        bases.append((fit_map(knots, tc, dt), _basis(knots, np.linspace(0.0, tc, ng))))
    start = np.zeros((3, nb, 7))
    lower_trial = np.zeros((7, 6), dtype=int)
    upper_trial = np.zeros((7, 6), dtype=int)
    excess = np.zeros(7)
    # variables: splines (3 nb), lower flags (18), upper flags (18), excess (1), |acc| (3 ng)
    n_var = 3 * nb + 36 + 1 + 3 * ng
    i_ex = 3 * nb + 36
    for c in range(7):
        rows, lb, ub = [], [], []

        def add(entries, low, high, rows=rows, lb=lb, ub=ub):
            r = np.zeros(n_var)
            for idx, val in entries:
                r[idx] += val
            rows.append(r)
            lb.append(low)
            ub.append(high)

        for i, (fmap, basis) in enumerate(bases):
            spline = range(i * nb, (i + 1) * nb)
            for j in range(6):
                z = list(zip(spline, fmap[j] / width[c, j], strict=True))
                off = lo[c, j] / width[c, j]
                add(z, off - tol, off + 1 + tol)
                add(z + [(3 * nb + 6 * i + j, 1.0)], -np.inf, off + 1 + tol)  # at the lower end
                add(z + [(3 * nb + 18 + 6 * i + j, -1.0)], off - tol, np.inf)  # at the upper end
            for d in range(3):
                w = imp_hi[d, c] - imp_lo[d, c]
                for m in range(ng):
                    v = list(zip(spline, basis[d][m] / w, strict=True))
                    slack = [(i_ex, 1.0)] if d == 2 else []
                    add(v + slack, imp_lo[d, c] / w, np.inf)
                    add(v + [(k, -s) for k, s in slack], -np.inf, imp_hi[d, c] / w)
                    if d == 2:
                        a = 3 * nb + 37 + i * ng + m
                        add(v + [(a, -1.0)], -np.inf, 0.0)
                        add(v + [(a, 1.0)], 0.0, np.inf)
            pad = TAKEOFF_MARGIN if c >= 2 else 0.0
            add([(spline[-1], 1.0)], max(post_lo[c] + pad, imp_lo[0, c]),
                min(post_hi[c] - pad, imp_hi[0, c]))  # fmt: skip
        for j in range(6):
            add([(3 * nb + 6 * i + j, 1.0) for i in range(3)], 1, 1)
            add([(3 * nb + 18 + 6 * i + j, 1.0) for i in range(3)], 1, 1)
        integrality = np.r_[np.zeros(3 * nb), np.ones(36), 0, np.zeros(3 * ng)]
        low = np.r_[np.full(3 * nb, -np.inf), np.zeros(37 + 3 * ng)]
        high = np.r_[np.full(3 * nb, np.inf), np.ones(36), np.full(1 + 3 * ng, np.inf)]
        cost = np.zeros(n_var)
        cost[i_ex] = 1.0
        cost[i_ex + 1 :] = SMOOTHING
        with _quiet_stdout():  # HiGHS prints solver notes to the process's stdout
            res = milp(cost, constraints=LinearConstraint(np.array(rows), lb, ub),
                       integrality=integrality, bounds=Bounds(low, high))  # fmt: skip
        if res.x is None:
            raise RuntimeError(f"push-off assignment of x{c + 1}: {res.message}")
        x = res.x
        start[:, :, c] = x[: 3 * nb].reshape(3, nb)
        lower_trial[c] = np.round(x[3 * nb : 3 * nb + 18]).reshape(3, 6).argmax(axis=0)
        upper_trial[c] = np.round(x[3 * nb + 18 : 3 * nb + 36]).reshape(3, 6).argmax(axis=0)
        excess[c] = x[i_ex]
    return PushoffPlan(lower_trial, upper_trial, start, excess, float(tol))
