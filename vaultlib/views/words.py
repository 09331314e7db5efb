"""The book's joint angles in a coach's words: open or close, flex or extend, bend or straighten.

The generalized coordinates (:mod:`vaultlib.kinematics`) measure each joint as the relative
rotation of the next segment: x5 = 0 with the arms overhead, in line with the trunk; x6 > 0 hip
flexion; x4, x7 < 0 a bent elbow or knee. A coach speaks of the angle between the two segments
(the arm-trunk angle at the shoulder, the trunk-thigh angle at the hip), which is pi - |x| for
every joint in its working range: a larger |x| *closes* the joint. :data:`JOINTS` holds the words
for each direction of each angle (``tests/views/test_words.py`` checks every one against the
stick figure's own geometry), :func:`included_angle_deg` the angle a coach sees, and
:func:`movement` turns a joint's history over a phase into an action (what the joint does, from
which angle to which, when fastest), never into a value held at a bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vaultlib.views import decide

__all__ = ["JointWords", "JOINTS", "included_angle_deg", "action_words", "Movement", "movement",
           "MIN_CHANGE_DEG"]  # fmt: skip

MIN_CHANGE_DEG = 10.0  # a joint that moves less over a phase takes no action worth a cue


@dataclass(frozen=True)
class JointWords:
    """The words for one joint angle x (rad).

    ``rising`` is what an increase of x does, ``falling`` a decrease, for x in the joint's
    working range (``sign`` * x >= 0: the side its flexion or extension lies on).
    """

    column: int  # index in q (n, 7)
    name: str
    rising: str
    falling: str
    sign: int  # +1: the joint works at x >= 0 (shoulder, hip); -1: at x <= 0 (elbow, knee)


JOINTS = {
    "x4": JointWords(3, "elbows", "straighten the elbows", "bend the elbows", -1),
    "x5": JointWords(4, "shoulders", "close the shoulders (the arms towards the hips)",
                     "open the shoulders (the arms towards overhead)", +1),
    "x6": JointWords(5, "hips", "pike (flex the hips)", "open the hips (extend them)", +1),
    "x7": JointWords(6, "knees", "straighten the knees", "bend the knees", -1),
}  # fmt: skip


def included_angle_deg(x, joint: str) -> np.ndarray:
    """The angle between the joint's two segments (deg): 180 straight, smaller when closed.

    Parameters
    ----------
    x : array_like
        The joint's generalized coordinate (rad), in its working range.
    joint : {"x4", "x5", "x6", "x7"}
    """
    words = _joint(joint)
    return 180.0 - words.sign * np.degrees(np.asarray(x, dtype=float))


def action_words(joint: str, change: float) -> str:
    """What a change of the joint's coordinate (rad; its sign only) does, in a coach's words."""
    words = _joint(joint)
    if not np.isfinite(change) or change == 0:
        raise ValueError(f"change: need a finite non-zero change of {joint}, got {change!r}")
    return words.rising if change > 0 else words.falling


def _joint(joint: str) -> JointWords:
    if joint not in JOINTS:
        raise ValueError(f"joint: must be one of {sorted(JOINTS)}, got {joint!r}")
    return JOINTS[joint]


@dataclass(frozen=True)
class Movement:
    """One joint's action over a phase (angles as a coach sees them, deg).

    Attributes
    ----------
    joint, words : str
        The coordinate ("x5") and what it does ("open the shoulders ...").
    start_deg, end_deg : float
        The included angle at the phase's start and end (deg, 180 straight).
    fastest_u : float
        Normalized time of the fastest change in the action's direction.
    fastest_rate : float
        That rate of the included angle (deg/s, positive opening, negative closing).
    """

    joint: str
    words: str
    start_deg: float
    end_deg: float
    fastest_u: float
    fastest_rate: float

    def sentence(self, *, phase: str = "the push-off") -> str:
        """The action as a cue: what to do, from which angle to which, when fastest."""
        return (
            f"{self.words[0].upper()}{self.words[1:]} through {phase}: the angle opens"
            if self.end_deg > self.start_deg
            else f"{self.words[0].upper()}{self.words[1:]} through {phase}: the angle closes"
        ) + (
            f" from {self.start_deg:.0f}° to {self.end_deg:.0f}°, fastest at "
            f"{100 * self.fastest_u:.0f} % of it ({abs(self.fastest_rate):.0f}°/s)"
        )


def movement(u, x, xdot, *, joint: str) -> Movement | None:
    """A joint's action over a phase, or None if it moves less than :data:`MIN_CHANGE_DEG`.

    Parameters
    ----------
    u : array_like, shape (n,)
        Normalized time of the phase, 0 to 1.
    x, xdot : array_like, shape (n,)
        The joint's coordinate (rad) and rate (rad/s).
    joint : {"x4", "x5", "x6", "x7"}, keyword-only

    Returns
    -------
    Movement or None
        The net change from start to end named in words (:func:`action_words`); a joint whose
        net change is smaller than :data:`MIN_CHANGE_DEG` takes no action (None), whatever
        value it holds: a value held, or pinned at a bound, is no cue.

    Raises
    ------
    vaultlib.views.decide.TooClose
        When the net change lies within round-off of :data:`MIN_CHANGE_DEG`.
    """
    u, x, xd = (np.asarray(a, dtype=float) for a in (u, x, xdot))
    if u.ndim != 1 or len(u) < 2 or x.shape != u.shape or xd.shape != u.shape:
        raise ValueError(f"u, x, xdot: need equal shapes (n >= 2,), got {u.shape}, {x.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(xd))):
        raise ValueError("x, xdot: need finite values")
    words = _joint(joint)
    angle = included_angle_deg(x, joint)
    change = float(x[-1] - x[0])
    moved = float(abs(angle[-1] - angle[0]))
    if not decide.above(moved, MIN_CHANGE_DEG, what=f"{joint}'s change (deg)", atol=1e-6):
        return None
    rate = -words.sign * np.degrees(xd)  # of the included angle (deg/s)
    i = int(np.argmax(rate)) if angle[-1] > angle[0] else int(np.argmin(rate))
    return Movement(
        joint=joint,
        words=action_words(joint, change),
        start_deg=float(angle[0]),
        end_deg=float(angle[-1]),
        fastest_u=float(u[i]),
        fastest_rate=float(rate[i]),
    )
