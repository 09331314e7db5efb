"""The coach's words for the book's joint angles (vaultlib.views.words), checked against the
stick figure's own geometry: "close", "bend" and "pike" must shrink the angle between the two
segments, "open" and "straighten" widen it."""

import numpy as np
import pytest

from vaultlib.kinematics import q_to_joints
from vaultlib.segments import thesis_body
from vaultlib.views import decide, words

BODY = thesis_body()
POSE = {"x4": -0.5, "x5": 1.0, "x6": 0.8, "x7": -0.6}  # inside each joint's working range
JOINT_ROW = {"x4": 1, "x5": 2, "x6": 3, "x7": 4}  # elbow, shoulder, hip, knee in q_to_joints
CLOSING = ("close", "bend", "pike")
OPENING = ("open", "straighten")


def geometric_angle_deg(pose, joint):
    """The angle at the joint between its two segments, from the joint positions (deg)."""
    q = np.r_[0.0, 0.0, 1.2, [pose[k] for k in ("x4", "x5", "x6", "x7")]][None]
    j = q_to_joints(q, BODY)[0]
    r = JOINT_ROW[joint]
    a, b = j[r - 1] - j[r], j[r + 1] - j[r]
    return np.degrees(np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b)))


@pytest.mark.parametrize("joint", sorted(POSE))
def test_the_included_angle_is_the_stick_figures(joint):
    for x in np.linspace(0.05, 3.0, 7) * words.JOINTS[joint].sign:
        pose = POSE | {joint: x}
        assert words.included_angle_deg(x, joint) == pytest.approx(
            geometric_angle_deg(pose, joint), abs=1e-9)  # fmt: skip


@pytest.mark.parametrize("joint", sorted(POSE))
@pytest.mark.parametrize("change", [+0.2, -0.2])
def test_each_word_moves_the_segments_the_way_it_says(joint, change):
    said = words.action_words(joint, change)
    before = geometric_angle_deg(POSE, joint)
    after = geometric_angle_deg(POSE | {joint: POSE[joint] + change}, joint)
    assert said.startswith(CLOSING if after < before else OPENING)
    assert words.JOINTS[joint].name in said or "pike" in said


def test_a_movement_is_an_action_over_time_never_a_held_value():
    u = np.linspace(0.0, 1.0, 101)
    x = 0.9 * (1 - u) ** 2  # the shoulder opens from 0.9 rad to straight, fastest at the start
    xd = -1.8 * (1 - u) / 0.2  # over a 0.2 s push-off
    m = words.movement(u, x, xd, joint="x5")
    assert m.words.startswith("open the shoulders") and m.fastest_u == 0.0
    assert m.start_deg == pytest.approx(180 - np.degrees(0.9)) and m.end_deg == 180.0
    assert m.fastest_rate == pytest.approx(np.degrees(9.0))
    assert "opens from 128° to 180°, fastest at 0 %" in m.sentence()
    held = np.full_like(u, 0.9)  # a value held all along (say at a bound): no action
    assert words.movement(u, held, np.zeros_like(u), joint="x5") is None
    small = 0.9 + np.radians(words.MIN_CHANGE_DEG - 1) * u
    assert words.movement(u, small, np.gradient(small, u), joint="x5") is None
    with pytest.raises(ValueError, match="joint"):
        words.movement(u, x, xd, joint="x3")
    with pytest.raises(ValueError, match="change"):
        words.action_words("x6", 0.0)


def test_a_change_at_the_line_is_refused_rather_than_decided_by_round_off():
    u = np.linspace(0.0, 1.0, 11)
    at_line = 0.9 + np.radians(words.MIN_CHANGE_DEG) * u
    with pytest.raises(decide.TooClose):
        words.movement(u, at_line, np.gradient(at_line, u), joint="x5")
