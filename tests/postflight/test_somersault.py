"""Somersaults counted on the body (vaultlib.postflight.somersault): the trunk's turns, the
whole-body rotation integral(H / I), the trunk's angle from the vertical, on a rigid spin and
on the synthetic truth."""

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import simpson
from signals import OPEN, TUCK

from vaultlib import postflight as pf
from vaultlib.kinematics import angular_momentum, joints_to_q, moment_of_inertia, q_to_joints
from vaultlib.segments import thesis_body
from vaultlib.synthetic import TRIALS, load_truth
from vaultlib.synthetic.build import SOMERSAULTS
from vaultlib.synthetic.check import postflight

BODY = thesis_body()
DATA = Path(__file__).resolve().parents[2] / "data" / "trials"


@pytest.fixture(scope="module", params=TRIALS)
def truth_post(request):
    """(name, tuck depth, t, q, qdot) of a committed synthetic truth's postflight."""
    truth = load_truth(request.param, DATA)
    return (request.param, truth.lam, *postflight(truth))


def _rigid_spin(pose, H=-90.0, n=81):
    """An exact flight holding ``pose``: every segment turns at -H / I."""
    q0, qd0 = pf.takeoff_state(pose, 1.6, (0.0, 2.3), (4.0, 3.0), H, BODY)
    t = np.linspace(0.0, 0.9, n)
    return pf.exact_flight(q0, qd0, (np.tile(pose, (n, 1)), np.zeros((n, 4))), t, BODY)


@pytest.mark.parametrize("pose", [OPEN, TUCK], ids=["open", "tucked"])
def test_rigid_spin_every_count_agrees(pose):
    r = _rigid_spin(pose)
    expected = 90.0 * 0.9 / moment_of_inertia(r.q[0], BODY) / (2 * np.pi)  # |H| T / (2 pi I)
    # Every segment angle advances by the same amount, so the counts agree to the quadrature's
    # tolerance (1e-12 rad) and Simpson's rule, exact on the constant H / I.
    assert pf.trunk_turns(r.q) == pytest.approx(expected, rel=1e-10)
    assert pf.forearm_turns(r.q) == pytest.approx(expected, rel=1e-10)
    assert pf.whole_body_turns(r.q, r.qdot, r.t, BODY) == pytest.approx(expected, rel=1e-10)
    assert r.turns == pf.trunk_turns(r.q) and r.forearm_turns == pf.forearm_turns(r.q)
    counts = pf.somersault_counts(r.t, r.q, r.qdot, BODY)
    assert counts["trunk"] == r.turns and counts["forearm (x3)"] == r.forearm_turns
    assert counts["whole body"] == pf.whole_body_turns(r.q, r.qdot, r.t, BODY)
    assert counts["landing trunk (deg)"] == r.landing_trunk_deg


def test_trunk_angle_is_the_shoulder_to_hip_segment(truth_post):
    *_, q, _ = truth_post
    joints = q_to_joints(q, BODY)
    d = joints[:, 3] - joints[:, 2]  # hip - shoulder
    from_joints = np.arctan2(d[:, 1], -d[:, 0])  # clockwise from -x, as kinematics measures
    diff = np.angle(np.exp(1j * (pf.trunk_angle(q) - from_joints)))
    np.testing.assert_allclose(diff, 0.0, atol=1e-9)
    np.testing.assert_allclose(pf.trunk_angle(q), q[:, 2] - q[:, 3] - q[:, 4], atol=1e-12)


def test_trunk_turns_survive_wrapped_angles(truth_post):
    """From film, x4..x7 are wrapped to (-pi, pi] and x3 may be: the count must not change."""
    *_, q, _ = truth_post
    wrapped = joints_to_q(q_to_joints(q, BODY), unwrap=False)
    assert np.ptp(wrapped[:, 2]) < 2 * np.pi  # x3 really passes +/- pi here
    assert pf.trunk_turns(wrapped) == pytest.approx(pf.trunk_turns(q), abs=1e-9)
    assert pf.forearm_turns(wrapped) == pytest.approx(pf.forearm_turns(q), abs=1e-9)


def test_synthetic_truth_trunk_against_forearm_and_whole_body(truth_post):
    name, lam, t, q, qd = truth_post
    trunk, arm = pf.trunk_turns(q), pf.forearm_turns(q)
    body = pf.whole_body_turns(q, qd, t, BODY)
    # The arms swing forward relative to the trunk in the postflight: x3 over-counts.
    assert trunk < arm
    # The builder counted the trunk: a tuck depth below 1 was solved to give SOMERSAULTS; the
    # full tuck (depth 1) falls short of it (REPRODUCTION-NOTES §10: trial 2, 1.49 turns).
    if lam < 1.0:
        assert trunk == pytest.approx(SOMERSAULTS, abs=1e-6)
    else:
        assert trunk < SOMERSAULTS
    # Whole-body rotation: the trunk turns more by the joint motion's own term,
    # integral(b / I - x4dot - x5dot) / 2 pi with b the angular momentum of the joint rates.
    # That identity holds to Simpson's error on the 100 Hz grid (about 1e-5 turns); the term
    # itself is a few hundredths of a turn for a tuck and opening.
    rel = qd.copy()
    rel[:, :3] = 0.0
    b = angular_momentum(q, rel, BODY)
    shape = simpson(b / moment_of_inertia(q, BODY) - qd[:, 3] - qd[:, 4], x=t) / (2 * np.pi)
    assert trunk - body == pytest.approx(shape, abs=1e-4)
    assert abs(trunk - body) < 0.1


def test_synthetic_truth_lands_upright(truth_post):
    *_, q, _ = truth_post
    lean = pf.trunk_from_upright_deg(q[-1])
    assert abs(lean) <= pf.UPRIGHT_TOL_DEG
    start = pf.trunk_from_upright_deg(q[0])  # near the handstand: 180 deg from upright
    assert abs(abs(start) - 180.0) <= pf.UPRIGHT_TOL_DEG


def test_trunk_from_upright_signs():
    q = np.zeros((5, 7))
    q[:, 2] = np.radians([270.0, 260.0, 280.0, 180.0, 90.0]) + 2 * np.pi  # x4 = x5 = 0
    np.testing.assert_allclose(pf.trunk_from_upright_deg(q), [0.0, -10.0, 10.0, -90.0, 180.0])
    assert isinstance(pf.trunk_from_upright_deg(q[0]), float)


def test_turns_to_upright_lands_upright():
    q0 = np.zeros(7)
    q0[2] = np.pi / 2  # exactly inverted: 1.5 turns land upright
    assert pf.turns_to_upright(q0) == pytest.approx(1.5)
    q0[2] = np.radians(60.0)  # 30 deg short of the handstand: it needs 1/12 turn more
    n = pf.turns_to_upright(q0)
    assert n == pytest.approx(1.5 + 30.0 / 360.0)
    q1 = q0.copy()
    q1[2] += 2 * np.pi * n
    assert pf.trunk_from_upright_deg(q1) == pytest.approx(0.0, abs=1e-9)
    assert pf.turns_to_upright(q0, turns=2.5) == pytest.approx(n + 1.0)


def test_bad_input_names_the_parameter():
    r = _rigid_spin(OPEN, n=11)
    with pytest.raises(ValueError, match="q"):
        pf.trunk_turns(r.q[:, :6])
    with pytest.raises(ValueError, match="q"):
        pf.trunk_turns(r.q[:1])
    with pytest.raises(ValueError, match="qdot"):
        pf.whole_body_turns(r.q, r.qdot[:-1], r.t, BODY)
    with pytest.raises(ValueError, match="t"):
        pf.whole_body_turns(r.q, r.qdot, r.t[::-1], BODY)
    with pytest.raises(ValueError, match="turns"):
        pf.turns_to_upright(r.q[0], turns=np.nan)
