"""The individualized optimization of the push-off (chapter 4).

The 43 variables (quintic polynomials of x1..x7 over the contact, and its duration t_c) of
:mod:`~vaultlib.optimize.ritz`; eq 34's objective (:mod:`~vaultlib.optimize.objective`,
:mod:`~vaultlib.optimize.penalties`) and the 168 implicit constraints
(:mod:`~vaultlib.optimize.implicit`) with the individual bounds of
:mod:`~vaultlib.optimize.constraints`; feasible starts (:mod:`~vaultlib.optimize.starts`); the
shared set-up and result type (:mod:`~vaultlib.optimize.problem`); the thesis's three Complex
runs (:func:`reproduce_thesis`); gradient searches with the penalties written smoothly
(:mod:`~vaultlib.optimize.local`), from many feasible starts (:func:`multistart`; run once per
book build for the chapters that share it, :func:`shared_multistart`; the point of the flat
optimal set the book shows, stored and checked, :func:`stored_optimum`), and every
solver on equal terms (:mod:`~vaultlib.optimize.compare`); Table IV.7
(:mod:`~vaultlib.optimize.performance`) and the published optimum evaluated in the model
(:mod:`~vaultlib.optimize.published`). The closed forms of the chain that make a whole
population cost a few microseconds a point are in :mod:`~vaultlib.optimize.chain`. What
limits an optimum, the multipliers of its binding bounds checked by re-optimization
(:func:`limiting_constraints`, beyond the thesis), is in :mod:`~vaultlib.optimize.limits`
on the generic :mod:`~vaultlib.optimize.kkt`.
"""

from vaultlib.optimize.limits import active_limits, limiting_constraints
from vaultlib.optimize.multistart import MultistartResult, multistart
from vaultlib.optimize.problem import (
    OBJECTIVES,
    PushoffResult,
    check_start,
    make_result,
    prepare,
    scaled_problem,
)
from vaultlib.optimize.pushoff import PushoffProblem
from vaultlib.optimize.shared import once_per_version, shared_multistart
from vaultlib.optimize.stored import stored_optimum
from vaultlib.optimize.thesis_run import INITIAL, MAXITER, reproduce_thesis

__all__ = [
    "OBJECTIVES", "INITIAL", "MAXITER", "PushoffProblem", "PushoffResult", "check_start",
    "make_result",
    "prepare", "scaled_problem", "reproduce_thesis", "MultistartResult", "multistart",
    "shared_multistart", "once_per_version", "stored_optimum",
    "limiting_constraints", "active_limits",
]  # fmt: skip
