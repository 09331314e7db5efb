"""Tests of the suggested events and sanity checks, on a synthetic vault with known events.

``vault_motion`` is also used by tests/test_importers.py and tests/test_cli.py.
"""

import numpy as np
import pytest

from vaultlib import kinematics
from vaultlib.constants import G
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers import events
from vaultlib.segments import thesis_body

BODY = thesis_body()
FPS = 100.0
POSE = np.array([0.15, -0.3, 0.25, -0.2])  # elbow, shoulder, hip, knee angles (rad)


def _cm_offset(x3):
    """CM minus wrist (m), shape (n, 2), for the fixed POSE and forearm angles x3 (n,)."""
    q = np.zeros((len(x3), 7))
    q[:, 2] = x3
    q[:, 3:] = POSE
    return kinematics.center_of_mass(q, BODY)


def _wrist_from_cm(cm, x3):
    q = np.zeros((len(x3), 7))
    q[:, 2], q[:, 3:] = x3, POSE
    q[:, :2] = cm - _cm_offset(x3)
    return q


def vault_motion(n=130, hc=20, to=40, ld=110, fps=FPS, omega=-6.0, wrist=(3.0, 1.35), x3c=2.2):
    """(time, joints (n, 6, 2), events as row indices) of a rigid-pose vault.

    Preflight: CM on a parabola, constant rotation, reaching the contact configuration at row
    ``hc``. Contact: the wrist fixed at ``wrist`` while the body turns about it at ``omega``
    (x3 rate, rad/s). Postflight from row ``to``: the CM ballistic from the contact's take-off
    state (position and velocity continuous), rotation continuing. From row ``ld`` on the
    body is still (landed).
    """
    t = np.arange(n) / fps
    x3 = x3c + omega * (t - t[hc])
    q = np.zeros((n, 7))
    q[:, 2], q[:, 3:] = x3, POSE
    # contact: wrist fixed
    q[hc:to, :2] = wrist
    # preflight: ballistic CM ending at the contact CM, horizontal 4.5 m/s, vertical 1.5 m/s
    cm_hc = np.asarray(wrist) + _cm_offset(x3[hc : hc + 1])[0]
    s = t[:hc] - t[hc]
    cm_pre = np.column_stack([cm_hc[0] + 4.5 * s, cm_hc[1] + 1.5 * s - 0.5 * G * s**2])
    q[:hc] = _wrist_from_cm(cm_pre, x3[:hc])
    # postflight: CM state at take-off of the rotation about the fixed wrist
    eps = 1e-6
    x3_to = np.array([x3[to] - eps, x3[to] + eps])
    r = _cm_offset(x3_to)
    v0 = (r[1] - r[0]) / (2 * eps) * omega
    cm_to = np.asarray(wrist) + _cm_offset(x3[to : to + 1])[0]
    s = t[to : ld + 1] - t[to]
    cm_post = np.column_stack([cm_to[0] + v0[0] * s, cm_to[1] + v0[1] * s - 0.5 * G * s**2])
    q[to : ld + 1] = _wrist_from_cm(cm_post, x3[to : ld + 1])
    q[ld + 1 :] = q[ld]  # landed: still
    ev = {"hand_contact": hc, "takeoff": to, "landing": ld + 1}
    return t, kinematics.q_to_joints(q, BODY), ev


def test_events_recovered_exactly_without_filtering():
    t, joints, truth = vault_motion()
    found = events.suggest_events(t, joints, fps=FPS, body=BODY, cutoff=None)
    assert {k: found[k] for k in truth} == truth


def test_events_recovered_within_a_few_frames_from_noisy_film():
    t, joints, truth = vault_motion()
    rng = np.random.default_rng(1)
    noisy = joints + rng.normal(0, 0.003, joints.shape)  # 3 mm digitizing noise
    found = events.suggest_events(t, noisy, fps=FPS, body=BODY)
    # The 6 Hz dual-pass filter spreads a velocity jump over ~+-4 frames (0.04 s).
    for k, row in truth.items():
        assert abs(found[k] - row) <= 4, (k, found[k], row)
    ev = found["evidence"]
    assert ev["wrist_speed"].shape == (len(t),) and ev["cm_acceleration"].shape == (len(t), 2)


def test_events_do_not_depend_on_the_frame_rate_when_time_is_the_same():
    t, joints, truth = vault_motion(n=260, hc=40, to=80, ld=220, fps=200.0, omega=-6.0)
    found = events.suggest_events(t, joints, fps=200.0, body=BODY, cutoff=None)
    assert {k: found[k] for k in truth} == truth


def test_no_contact_is_reported():
    t, joints, _ = vault_motion()
    flying = joints[45:105]  # postflight only
    with pytest.raises(ValueError, match="no horse contact"):
        events.suggest_events(t[45:105], flying, fps=FPS, body=BODY, cutoff=None)


def test_no_flight_phase_is_reported():
    t, joints, ev = vault_motion()
    still = joints.copy()
    still[ev["takeoff"] :] = joints[ev["takeoff"]]  # the body never leaves the horse
    still[: ev["hand_contact"]] = joints[: ev["hand_contact"]]
    with pytest.raises(ValueError, match="no flight phase"):
        events.suggest_events(t, still, fps=FPS, body=BODY, cutoff=None)


def test_film_ending_in_flight_is_reported():
    t, joints, _ = vault_motion()
    with pytest.raises(ValueError, match="ends in flight"):
        events.suggest_events(t[:100], joints[:100], fps=FPS, body=BODY, cutoff=None)


@pytest.mark.parametrize("fps", [10.0, 24.0, 20000.0])
def test_implausible_frame_rates_are_refused(fps):
    with pytest.raises(TrialFormatError, match="implausible"):
        events.check_frame_rate(fps)


def test_check_flight_refuses_events_that_cut_through_the_contact():
    t, joints, ev = vault_motion()
    events.check_flight(joints, ev, fps=FPS, body=BODY, cutoff=None)  # the true events pass
    wrong = {"hand_contact": 5, "takeoff": ev["hand_contact"], "landing": ev["takeoff"] - 1}
    with pytest.raises(TrialFormatError, match="no flight phase between take-off and landing"):
        events.check_flight(joints, wrong, fps=FPS, body=BODY, cutoff=None)


def test_plot_events_returns_a_figure():
    import matplotlib

    matplotlib.use("Agg")
    t, joints, _ = vault_motion()
    found = events.suggest_events(t, joints, fps=FPS, body=BODY, cutoff=None)
    fig = events.plot_events(t, found, evidence=found["evidence"], joints=joints)
    assert len(fig.axes) == 2
    lines = [ln for ln in fig.axes[0].lines if ln.get_xdata()[0] == t[found["takeoff"]]]
    assert lines  # a vertical line at take-off
