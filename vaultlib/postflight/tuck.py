"""The simulated postflight's tuck: taken from a trial, scaled until the trunk turns enough.

A tuck is taken from a trial's postflight (:func:`tuck_from_trial`) and scaled by a depth
between the take-off pose (0) and the trial's (1) until the optimum's exact free flight
(:func:`vaultlib.postflight.exact_flight`) turns the trunk a given number of somersaults
(:func:`tuck_depth_for_turns`), or lands it upright (:func:`tuck_for_somersaults`).
Somersaults are the trunk's (:mod:`vaultlib.postflight.somersault`), never the forearm's.

Conventions are those of :mod:`vaultlib.kinematics` and :mod:`vaultlib.postflight` (turns
positive forward).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from vaultlib.kinematics import moment_of_inertia
from vaultlib.postflight import exact as pf
from vaultlib.postflight.landing import Landing, opening_window
from vaultlib.postflight.somersault import (
    UPRIGHT_TOL_DEG,
    forearm_turns,
    trunk_turns,
    turns_to_upright,
    whole_body_turns,
)
from vaultlib.segments import BodyModel

__all__ = [
    "TrialTuck", "tuck_from_trial", "tuck_flight", "tuck_depth_for_turns", "TurnsOutOfReach",
    "TuckSolution", "tuck_for_somersaults", "AIMS",
]  # fmt: skip

AIMS = ("upright", "turns")
_SCAN = 11  # depths tried across the bracket before Brent's method (monotony is not assumed)


@dataclass(frozen=True, eq=False)
class TrialTuck:
    """A tuck taken from a trial's postflight (poses in rad, times normalized over the flight).

    Attributes
    ----------
    tuck_pose, landing_pose : ndarray, shape (4,)
        x4..x7 (rad) at the trial's smallest moment of inertia and at landing.
    u_tucked, u_opening : float
        Normalized flight times at which the tuck is reached and left: the first and last
        frames whose moment of inertia is within ``within`` of its smallest value.
    smallest_inertia, mean_inertia : float
        Smallest and harmonic-mean (over the frames) moment of inertia (kg m^2).
    turns : float
        The trial's trunk somersaults from take-off to landing
        (:func:`vaultlib.postflight.trunk_turns`; turns, positive forward).
    forearm_turns : float
        The trial's forearm (x3) turns over the same frames, for comparison only.
    """

    tuck_pose: np.ndarray
    landing_pose: np.ndarray
    u_tucked: float
    u_opening: float
    smallest_inertia: float
    mean_inertia: float
    turns: float
    forearm_turns: float


def tuck_from_trial(post_q, body: BodyModel, *, within: float = 0.1) -> TrialTuck:
    """The tuck of a trial's postflight, from take-off (first frame) to landing (last).

    Parameters
    ----------
    post_q : array_like, shape (n, 7)
        Generalized coordinates (m, rad) from take-off to landing, equally spaced in time.
    body : BodyModel
    within : float, keyword-only
        Fraction of the range I(take-off) - min I above min I counted as "tucked", in (0, 1).

    Returns
    -------
    TrialTuck
    """
    q = np.asarray(post_q, dtype=float)
    if q.ndim != 2 or q.shape[1] != 7 or len(q) < 3 or not np.all(np.isfinite(q)):
        raise ValueError(f"post_q: expected finite shape (n >= 3, 7), got {q.shape}")
    if not 0.0 < within < 1.0:
        raise ValueError(f"within: must lie in (0, 1), got {within!r}")
    inertia = moment_of_inertia(q, body)
    lo = inertia.min()
    if inertia[0] <= lo:
        raise ValueError("post_q: the moment of inertia never falls below its take-off value")
    near = np.flatnonzero(inertia <= lo + within * (inertia[0] - lo))
    u = np.linspace(0.0, 1.0, len(q))
    return TrialTuck(
        tuck_pose=q[np.argmin(inertia), 3:].copy(),
        landing_pose=q[-1, 3:].copy(),
        u_tucked=float(u[near[0]]),
        u_opening=float(u[near[-1]]),
        smallest_inertia=float(lo),
        mean_inertia=float(1.0 / np.mean(1.0 / inertia)),
        turns=trunk_turns(q),
        forearm_turns=forearm_turns(q),
    )


def tuck_flight(
    q0, qdot0, tuck: TrialTuck, t, body: BodyModel, *, depth: float = 1.0,
    landing: Landing | None = None,
):  # fmt: skip
    """Exact free flight from a take-off state with a trial's tuck scaled by ``depth``.

    Parameters
    ----------
    q0, qdot0 : array_like, shape (7,)
        Take-off state at ``t[0]`` (joint rates zero: the tuck starts from rest).
    tuck : TrialTuck
    t : array_like, shape (n,)
        Increasing times (s) from take-off ``t[0]`` to landing ``t[-1]``.
    body : BodyModel
    depth : float, keyword-only
        1 is the trial's tuck pose, 0 keeps the take-off pose; the tuck pose is
        ``q0[3:] + depth * (tuck.tuck_pose - q0[3:])``, held between the trial's normalized
        times ``tuck.u_tucked`` and ``tuck.u_opening``, then opened to ``tuck.landing_pose``.
    landing : Landing, optional, keyword-only
        If given, the tuck opens to ``landing.pose`` instead, as late as its joint-rate bounds
        allow for the pose to be reached ``landing.hold`` of the flight before landing
        (:func:`vaultlib.postflight.landing.opening_window`), and holds it to landing.

    Returns
    -------
    vaultlib.postflight.FlightResult
        Its ``turns`` are the trunk's.
    """
    if not np.isfinite(depth):
        raise ValueError(f"depth: must be finite, got {depth!r}")
    t = np.asarray(t, dtype=float)
    open_pose = np.asarray(q0, dtype=float)[3:]
    t0, span = t[0], t[-1] - t[0]
    tuck_pose = open_pose + depth * (tuck.tuck_pose - open_pose)
    t_tucked = t0 + tuck.u_tucked * span
    if landing is None:
        window, land_pose = (t0 + tuck.u_opening * span, t[-1]), tuck.landing_pose
    else:
        window = opening_window(tuck_pose, landing, t_tucked, t[-1], span)
        land_pose = landing.pose
    prof = pf.tuck_profile(t, (t0, t_tucked), window, tuck_pose, open_pose,
                           landing_pose=land_pose)  # fmt: skip
    return pf.exact_flight(q0, qdot0, prof, t, body)


class TurnsOutOfReach(ValueError):
    """No tuck depth in the bracket turns the trunk the somersaults wanted.

    Attributes
    ----------
    turns : float
        Trunk somersaults wanted.
    reach : (float, float)
        Fewest and most trunk turns found across the bracket (depths scanned).
    closest_depth, closest_turns : float
        The scanned depth whose flight comes nearest, and its trunk turns: how far the model
        gets.
    """

    def __init__(self, turns, reach, closest_depth, closest_turns, bracket):
        self.turns, self.reach = float(turns), (float(reach[0]), float(reach[1]))
        self.closest_depth, self.closest_turns = float(closest_depth), float(closest_turns)
        short = "short of" if closest_turns < turns else "beyond"
        super().__init__(
            f"turns: {turns:.3f} trunk somersaults are out of reach of tuck depths "
            f"{bracket[0]:g}..{bracket[1]:g} (bracket), which turn the trunk "
            f"{self.reach[0]:.3f}..{self.reach[1]:.3f} times; the closest, depth "
            f"{closest_depth:g}, turns {closest_turns:.3f} ({abs(closest_turns - turns):.3f} "
            f"{short} the target)"
        )


def tuck_depth_for_turns(
    q0, qdot0, tuck: TrialTuck, t, body: BodyModel, *, turns: float = 1.5,
    bracket: tuple[float, float] = (0.0, 1.0), xtol: float = 1e-6,
    landing: Landing | None = None,
) -> float:  # fmt: skip
    """Depth of :func:`tuck_flight` at which the exact flight turns the trunk ``turns`` times.

    Parameters
    ----------
    q0, qdot0, tuck, t, body
        As for :func:`tuck_flight`.
    turns : float, keyword-only
        Trunk somersaults wanted at ``t[-1]`` (turns, > 0;
        :func:`vaultlib.postflight.trunk_turns`).
    bracket : (float, float), keyword-only
        Depths between which the answer is sought.
    xtol : float, keyword-only
        Tolerance on the depth (brentq).
    landing : Landing, optional, keyword-only
        As for :func:`tuck_flight`.

    Returns
    -------
    float
        The smallest depth of the bracket that turns the trunk ``turns`` times: the depths
        are scanned at 11 points, then :func:`scipy.optimize.brentq` refines the first
        interval where the trunk's turns cross ``turns``.

    Raises
    ------
    TurnsOutOfReach
        (a ``ValueError``) when no scanned depth reaches ``turns``; it says how far the
        model gets (``reach``, ``closest_depth``, ``closest_turns``).
    """
    if not np.isfinite(turns) or turns <= 0:
        raise ValueError(f"turns: must be a positive number, got {turns!r}")
    lo, hi = (float(b) for b in bracket)
    if not lo < hi:
        raise ValueError(f"bracket: need lo < hi, got {bracket!r}")

    def excess(d: float) -> float:
        return tuck_flight(q0, qdot0, tuck, t, body, depth=d, landing=landing).turns - turns

    depths = np.linspace(lo, hi, _SCAN)
    f = np.array([excess(d) for d in depths])
    if np.any(f == 0.0):
        return float(depths[np.flatnonzero(f == 0.0)[0]])
    cross = np.flatnonzero(np.sign(f[:-1]) != np.sign(f[1:]))
    if cross.size == 0:
        best = int(np.argmin(np.abs(f)))
        raise TurnsOutOfReach(turns, (f.min() + turns, f.max() + turns), depths[best],
                              f[best] + turns, (lo, hi))  # fmt: skip
    i = int(cross[0])
    return float(brentq(excess, depths[i], depths[i + 1], xtol=xtol))


@dataclass(frozen=True, eq=False)
class TuckSolution:
    """The simulated postflight of :func:`tuck_for_somersaults`.

    Attributes
    ----------
    flight : vaultlib.postflight.FlightResult
        The exact free flight (``flight.turns`` the trunk's somersaults,
        ``flight.landing_trunk_deg`` the trunk's angle from the vertical at landing, deg).
    depth : float
        Tuck depth (1 the trial's tuck, 0 the take-off pose).
    aim : str
        "upright" or "turns", as asked.
    target_turns : float
        Trunk somersaults aimed at (turns).
    whole_body_turns : float
        -integral(H / I dt) / 2 pi of the flight (turns), the cross-check of ``flight.turns``.
    shape_turns : float
        ``flight.turns - whole_body_turns``: the trunk's rotation from the joint motion.
    inertia_needed : float
        Mean (harmonic) moment of inertia about the CM that turns the trunk
        ``target_turns`` with this joint motion (kg m^2,
        :func:`vaultlib.postflight.rotation_needed` with ``shape_turns``).
    upright : bool
        Whether ``|flight.landing_trunk_deg| <= UPRIGHT_TOL_DEG``.
    """

    flight: pf.FlightResult
    depth: float
    aim: str
    target_turns: float
    whole_body_turns: float
    shape_turns: float
    inertia_needed: float
    upright: bool


def tuck_for_somersaults(
    q0, qdot0, tuck: TrialTuck, t, body: BodyModel, *, turns: float = 1.5,
    aim: str = "upright", bracket: tuple[float, float] = (0.0, 1.0), xtol: float = 1e-6,
    landing: Landing | None = None,
) -> TuckSolution:  # fmt: skip
    """The tuck depth whose exact flight turns the trunk ``turns`` times or lands it upright.

    Parameters
    ----------
    q0, qdot0, tuck, t, body
        As for :func:`tuck_flight`.
    turns : float, keyword-only
        Nominal trunk somersaults (1.5 for the 1 1/2 salto).
    aim : {"upright", "turns"}, keyword-only
        "upright" (default): the trunk turns the amount nearest ``turns`` that lands it
        upright (:func:`vaultlib.postflight.turns_to_upright`), which is ``turns`` itself only
        if it leaves the horse exactly inverted; "turns": the trunk turns exactly ``turns``,
        wherever that lands it.
    bracket, xtol : keyword-only
        As for :func:`tuck_depth_for_turns`.
    landing : Landing, optional, keyword-only
        As for :func:`tuck_flight`: the stretched landing the flight opens to.

    Returns
    -------
    TuckSolution

    Raises
    ------
    TurnsOutOfReach
        When no depth of the bracket reaches the target (it says how far the model gets).
    """
    if aim not in AIMS:
        raise ValueError(f"aim: must be one of {AIMS}, got {aim!r}")
    target = turns_to_upright(q0, turns=turns) if aim == "upright" else float(turns)
    depth = tuck_depth_for_turns(q0, qdot0, tuck, t, body, turns=target, bracket=bracket,
                                 xtol=xtol, landing=landing)  # fmt: skip
    flight = tuck_flight(q0, qdot0, tuck, t, body, depth=depth, landing=landing)
    body_turns = whole_body_turns(flight.q, flight.qdot, flight.t, body)
    shape = flight.turns - body_turns
    return TuckSolution(
        flight=flight,
        depth=depth,
        aim=aim,
        target_turns=target,
        whole_body_turns=body_turns,
        shape_turns=shape,
        inertia_needed=pf.rotation_needed(
            target, flight.t[-1] - flight.t[0], flight.H, shape_turns=shape
        ),  # fmt: skip
        upright=bool(abs(flight.landing_trunk_deg) <= UPRIGHT_TOL_DEG),
    )
