"""The optimum a book build shows: that of the gymnast whose trials it is built on.

On the default data (the book's reconstruction of the thesis's trials: the gymnast the thesis's
Tables IV.4-IV.6 describe) the headline problem is the thesis's own, and its optimum the stored
point of its flat optimal set (:func:`vaultlib.optimize.stored_optimum`, the same on every
machine). On any other trials it is their gymnast's problem
(:meth:`vaultlib.optimize.PushoffProblem.from_trials`: bounds, inputs and body from the film),
and its optimum the one this build's search finds. Chapters 4 and 5 both ask this module, so
they show, analyse and simulate the same optimum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vaultlib import optimize
from vaultlib.optimize import stored
from vaultlib.optimize.multistart import MultistartResult
from vaultlib.optimize.pushoff import PushoffProblem

__all__ = ["STARTS", "SEED", "Takeoff", "headline_problem", "headline_search", "takeoff"]

STARTS = 32  # starts of every headline search (the default data's, and any gymnast's)
SEED = 0


def headline_problem(trials, *, default_data: bool, formulation: str = "physical",
                     objective: str = "full") -> PushoffProblem:  # fmt: skip
    """The problem a build on ``trials`` is about (see the module).

    Parameters
    ----------
    trials : sequence of Trial
        The build's trials.
    default_data : bool, keyword-only
        Whether they are the book's reconstruction (``"default_data"`` of
        :func:`vaultlib.synthetic.data_tags`).
    formulation, objective : str, keyword-only
        Reading and objective.
    """
    if default_data:
        return PushoffProblem.thesis(formulation=formulation, objective=objective)
    return PushoffProblem.from_trials(trials, formulation=formulation, objective=objective)


def headline_search(problem: PushoffProblem, *, jobs: int = 2) -> MultistartResult:
    """The build's multistart of ``problem`` (:data:`STARTS` starts, seed :data:`SEED`), run once
    per build (:func:`vaultlib.optimize.shared_multistart`); for the thesis's problem with eq 34
    its best point is the stored optimum, checked against the search."""
    search = optimize.shared_multistart(problem, starts=STARTS, seed=SEED, jobs=jobs)
    if stored.is_stored(problem):
        return optimize.stored_optimum(search)
    return search


@dataclass(frozen=True)
class Takeoff:
    """The state the simulated postflight of an optimum starts from (:func:`takeoff`).

    Attributes
    ----------
    q, qdot : ndarray, shape (7,)
        Generalized coordinates and velocities at take-off (joint rates zero).
    cm : ndarray, shape (2,)
        CM position (m).
    velocity : tuple of float
        CM velocity (HVTO, VVTO), m/s.
    flight_time : float
        Seconds from take-off to the landing CM height (eq 47).
    landing_cm_height : float
        The landing CM height of the optimum's problem (its Table IV.6), m.
    body : BodyModel
        The optimum's gymnast's body.
    """

    q: np.ndarray
    qdot: np.ndarray
    cm: np.ndarray
    velocity: tuple[float, float]
    flight_time: float
    landing_cm_height: float
    body: object


def takeoff(result) -> Takeoff:
    """The take-off of an optimum (a PushoffResult) in its own problem: the polynomials' final
    pose, Table IV.7's velocities and AMPSF, the body and the landing height of
    ``result.problem`` (never the thesis's unless the problem is the thesis's)."""
    from vaultlib import kinematics, postflight
    from vaultlib.optimize import ritz

    body, tab = result.problem.body, result.table
    q, _, _ = ritz.evaluate(result.coefs, np.array([result.t_c]))
    cm = kinematics.center_of_mass(q[-1], body)
    v = (float(tab["HVTO"]), float(tab["VVTO"]))
    q0, qd0 = postflight.takeoff_state(q[-1, 3:], q[-1, 2], cm, v, float(tab["AMPSF"]), body)
    y_land = float(result.problem.inputs.landing_cm_height)
    return Takeoff(q0, qd0, np.asarray(cm), v, postflight.landing_time(cm, v, y_land), y_land,
                   body)  # fmt: skip


def comparison_height(trial, smoothed, problem) -> float:
    """The CM height (m) at which :func:`like_for_like` compares a trial's flight with the
    optimum's of ``problem``: the higher of the film's CM at its landing frame and the
    problem's landing CM height (no search is needed to know it)."""
    end_ref = float(smoothed.cm[trial.events["landing"], 1])
    return max(end_ref, float(problem.inputs.landing_cm_height))


def like_for_like(trial, smoothed, result) -> dict[str, float]:
    """The flight time and distance of a trial and of an optimum to the same CM height.

    The optimum's simulated flight ends at its problem's landing CM height, the film's where the
    film's landing event is: their TPSF and DPSF are not the same quantity. Both are measured
    here from take-off down to the higher of the two end heights, which both flights reach
    (neither is extended beyond what was filmed or simulated): the film's from its smoothed CM
    (:func:`vaultlib.assessment.flight_to_height`), the optimum's from its ballistic take-off
    state (eq 47).

    Returns
    -------
    dict
        ``height`` (m), ``TPSF_ref``, ``TPSF_opt`` (s), ``DPSF_ref``, ``DPSF_opt`` (m), and
        ``end_ref``, ``end_opt``: the CM heights (m) at which each flight ends as recorded.
    """
    from vaultlib import assessment, deterministic

    tab = result.table
    end_ref = float(smoothed.cm[trial.events["landing"], 1])
    end_opt = float(result.problem.inputs.landing_cm_height)
    height = comparison_height(trial, smoothed, result.problem)
    t_ref, d_ref = assessment.flight_to_height(trial, smoothed, height)
    t_opt = float(deterministic.flight_time(tab["HCMTO"], tab["VVTO"], height))
    return {
        "height": height,
        "TPSF_ref": t_ref,
        "TPSF_opt": t_opt,
        "DPSF_ref": d_ref,
        "DPSF_opt": float(tab["HVTO"]) * t_opt,
        "end_ref": end_ref,
        "end_opt": end_opt,
    }
