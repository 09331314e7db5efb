"""Tests of the Table III.1 performance variables on motions with known answers."""

import numpy as np
import pandas as pd
import pytest
from scipy import optimize

from vaultlib import assessment, kinematics, thesis
from vaultlib.constants import G
from vaultlib.film import Trial
from vaultlib.segments import THESIS_LENGTHS, thesis_body

BODY = thesis_body()
FPS = 100.0


def make_trial(q, *, end_x=3.3, events=(20, 40, 120), name="test"):
    """A Trial whose joints are exactly the configurations q (n, 7)."""
    n = len(q)
    meta = {
        "subject_mass_kg": BODY.total_mass,
        "segment_lengths_m": list(THESIS_LENGTHS),
        "horse": {"height_m": 1.35, "end_x_m": end_x},
        "units": "m",
    }
    ev = dict(zip(("hand_contact", "takeoff", "landing"), events, strict=True))
    return Trial(
        name, np.arange(n) / FPS, kinematics.q_to_joints(q, BODY), np.arange(n), ev, FPS, meta
    )


def free_flight(n=140, h=-80.0, v0=(4.0, 4.5), y0=2.3, pose=(-0.1, 0.6, 0.2, -0.1)):
    """A rigid body in free flight: CM on a parabola, constant angular velocity h / I."""
    t = np.arange(n) / FPS
    q = np.zeros((n, 7))
    q[:, 3:] = pose
    inertia = kinematics.moment_of_inertia(q[:1], BODY)[0]
    q[:, 2] = 1.0 - (h / inertia) * t  # counter-clockwise omega = h / I; x3 is clockwise
    cm0 = kinematics.center_of_mass(q, BODY)  # CM with the wrist at the origin
    target = np.column_stack([1.0 + v0[0] * t, y0 + v0[1] * t - 0.5 * G * t**2])
    q[:, :2] = target - cm0
    return q, target


def test_free_flight_variables_match_ballistics():
    q, cm = free_flight()
    trial = make_trial(q)
    v = assessment.assess(trial, cutoff=None)
    to, ld = 40, 120
    # The CM velocity comes from central differences of the wrist, which circles the CM at
    # omega ~ 5 rad/s, r ~ 0.9 m: truncation r omega^3 dt^2 / 6 ~ 2e-3 m/s.
    assert v["HVTO"] == pytest.approx(4.0, abs=3e-3)
    assert v["VVTO"] == pytest.approx(4.5 - G * to / FPS, abs=3e-3)
    assert v["HCMTO"] == pytest.approx(cm[to, 1], abs=1e-12)
    assert v["DPSF"] == pytest.approx(cm[ld, 0] - cm[to, 0], abs=1e-12)
    # H about the CM does not depend on the wrist velocity, and x3 is linear: exact.
    assert v["AMPF"] == pytest.approx(-80.0, rel=1e-9)
    assert v["AMPSF"] == pytest.approx(-80.0, rel=1e-9)
    assert v["AHTO"] == pytest.approx(np.arctan2(v["VVTO"], v["HVTO"]))
    assert v["DELTA_VVH"] == pytest.approx(-G * (to - 20) / FPS, abs=6e-3)
    # HCM is the highest sampled CM height of the postflight rows.
    assert v["HCM"] == pytest.approx(cm[to : ld + 1, 1].max(), abs=1e-12)


def test_event_durations():
    trial = make_trial(free_flight()[0], events=(10, 31, 112))
    v = assessment.assess(trial, cutoff=None)
    assert v["THC"] == pytest.approx(0.21)
    assert v["TPSF"] == pytest.approx(0.81)


def test_translation_changes_only_djgd():
    q, _ = free_flight()
    shifted = q.copy()
    shifted[:, 0] += 0.5
    shifted[:, 1] += 0.1
    a = assessment.assess(make_trial(q), cutoff=6.0)
    b = assessment.assess(make_trial(shifted), cutoff=6.0)
    diff = b - a
    assert diff["DJGD"] == pytest.approx(0.5, abs=1e-9)
    for name in ("HCMTO", "HCM", "HJGD"):
        assert diff[name] == pytest.approx(0.1, abs=1e-9)
    same = diff.drop(["DJGD", "HCMTO", "HCM", "HJGD"])
    np.testing.assert_allclose(same.to_numpy(), 0.0, atol=1e-8)


def test_djgd_is_dpsf_minus_r():
    trial = make_trial(free_flight()[0], end_x=3.3)
    s = assessment.smooth(trial, cutoff=None)
    v = assessment.assess(trial, cutoff=None)
    r = 3.3 - s.cm[40, 0]
    assert v["DJGD"] == pytest.approx(v["DPSF"] - r, abs=1e-12)


def test_judged_thresholds():
    ok = pd.Series({"HJGD": 2.40, "DJGD": 2.5}, name="a")
    low = pd.Series({"HJGD": 2.30, "DJGD": 1.9}, name="b")
    assert assessment.judged(ok)["height met"] and assessment.judged(ok)["distance met"]
    j = assessment.judged(low)
    assert not j["height met"] and not j["distance met"]
    assert j["height margin (m)"] == pytest.approx(-0.05)


def test_monte_carlo_spread_grows_with_noise():
    trial = make_trial(free_flight()[0])

    def noise(scale):
        return lambda joints, rng: joints + rng.normal(0.0, scale, joints.shape)

    small = assessment.monte_carlo(trial, noise(0.002), n=20, seed=1).std()
    large = assessment.monte_carlo(trial, noise(0.008), n=20, seed=1).std()
    assert (large["VVTO"] > 2 * small["VVTO"]) and (large["AMPSF"] > 2 * small["AMPSF"])
    again = assessment.monte_carlo(trial, noise(0.002), n=20, seed=1).std()
    pd.testing.assert_series_equal(small, again)  # same seed, same numbers


def test_missing_horse_end_is_named():
    trial = make_trial(free_flight()[0])
    meta = dict(trial.meta)
    meta.pop("horse")
    bare = Trial("bare", trial.time, trial.joints, trial.frames, trial.events, FPS, meta)
    with pytest.raises(ValueError, match="horse.end_x_m"):
        assessment.assess(bare, cutoff=None)


def test_monte_carlo_needs_two_realisations():
    with pytest.raises(ValueError, match="at least 2"):
        assessment.monte_carlo(make_trial(free_flight()[0]), lambda j, r: j, n=1)


def test_reference_trial_is_the_best_judged_unless_one_is_marked():
    q = free_flight()[0]
    near = make_trial(q, end_x=3.3, name="near")  # the same flight, the horse 0.3 m nearer
    far = make_trial(q, end_x=3.0, name="far")
    scores = [assessment.judged_score(assessment.assess(t)) for t in (near, far)]
    assert scores[1] - scores[0] == pytest.approx(0.3, abs=1e-9)  # DJGD gains what r loses
    assert assessment.reference_trial([near, far]).name == "far"
    assert "highest judged score of the 2 trials" in assessment.reference_reason([near, far])
    marked = make_trial(q, end_x=3.3, name="marked")
    marked.meta["reference"] = True
    assert assessment.reference_trial([far, marked]).name == "marked"
    assert "metadata" in assessment.reference_reason([far, marked])
    assert "only trial" in assessment.reference_reason([near])
    with pytest.raises(ValueError, match="at least one trial"):
        assessment.reference_trial([])


def test_reference_flag_must_be_one_boolean():
    q = free_flight()[0]
    a, b = make_trial(q, name="a"), make_trial(q, name="b")
    a.meta["reference"] = "yes"
    with pytest.raises(ValueError, match="'a'.*true or false"):
        assessment.reference_trial([a, b])
    a.meta["reference"] = b.meta["reference"] = True
    with pytest.raises(ValueError, match="'a', 'b'.*mark one"):
        assessment.reference_trial([a, b])


def test_measured_vs_truth_is_zero_error_on_truth_itself():
    trial = make_trial(free_flight()[0], name="t")

    def noise(joints, rng):
        return joints + rng.normal(0.0, 0.003, joints.shape)

    table = assessment.measured_vs_truth([trial], {"t": trial}, noise, cutoff=None, n=10)
    np.testing.assert_allclose(table["error"].to_numpy(), 0.0, atol=1e-12)
    assert (table.loc[("t", "VVTO"), "mc_sd"] > 0) and table.index.names == ["trial", "variable"]
    bare = assessment.measured_vs_truth([trial], cutoff=None)
    assert bare["truth"].isna().all() and bare["mc_sd"].isna().all()


def test_relative_angle_passing_pi_is_smoothed_without_a_jump():
    q, _ = free_flight()
    q[:, 5] = 2.8 + 0.8 * np.linspace(0, 1, len(q))  # the hip flexes through pi
    s = assessment.smooth(make_trial(q), cutoff=6.0)
    assert np.abs(np.diff(s.q[:, 5])).max() < 0.05  # no 2 pi jump survives
    np.testing.assert_allclose(s.q[20:-20, 5], q[20:-20, 5], atol=1e-3)


def test_b_of_table_iv1_is_table_iv6_b():
    # One definition of b: the mean of HCM - HJGD. The thesis's own rows give its b.
    iv1 = thesis.table("IV.1")
    columns = ["trial_1", "trial_2", "trial_3"]
    b = assessment.cm_hip_offset(iv1.loc["HCM", columns], iv1.loc["HJGD", columns])
    assert b == pytest.approx(thesis.table("IV.6").loc["b", "value"], abs=1e-12)


def _spinning_flight(t, *, y0=2.35, vy=3.0, d=0.29):
    """CM on a parabola; the hip d from the CM at a turning angle phi(t) = 0.9 + 5 t + 12 t^2.

    Returns the CM and hip heights and the hip's vertical velocity. The hip starts 0.18 m above
    the CM and rises a little, passes below the CM as the body turns (faster and faster, as a
    tuck does), and about 0.5 s after take-off, upside down, rises d above the CM again, higher
    than the CM's peak.
    """
    phi, phi_rate = 0.9 + 5.0 * t + 12.0 * t**2, 5.0 + 24.0 * t
    cm = y0 + vy * t - 0.5 * G * t**2
    return cm, cm + d * np.cos(phi), vy - G * t - d * phi_rate * np.sin(phi)


def test_judged_hip_height_is_the_highest_hip_of_the_whole_postflight():
    t = np.arange(0.0, 0.8, 1e-3)  # s, 1 kHz
    cm, hip, rate = _spinning_flight(t)
    hjgd = assessment.judged_hip_height(cm, hip)
    # the maximum over the flight: at a root of the hip's velocity or at an end
    turns = np.flatnonzero(rate[:-1] * rate[1:] < 0)
    roots = [optimize.brentq(lambda s: _spinning_flight(s)[2], t[k], t[k + 1]) for k in turns]
    expected = _spinning_flight(np.array([t[0], t[-1], *roots]))[1].max()
    assert hjgd == pytest.approx(expected, abs=1e-5)
    assert hjgd > assessment.peak_cm_height(cm)  # this spinning flight's upside-down hip is it


def test_rising_hip_height_is_the_highest_hip_while_the_cm_rises():
    t = np.arange(0.0, 0.8, 1e-3)  # s, 1 kHz
    cm, hip, _ = _spinning_flight(t)
    hcm, hjgd = assessment.peak_cm_height(cm), assessment.rising_hip_height(cm, hip)
    # The rising half, t in [0, vy/g]: the hip's maximum from the roots of its velocity.
    peak = 3.0 / G
    grid = np.linspace(0.0, peak, 401)

    def rate(s):
        return _spinning_flight(s)[2]

    roots = [optimize.brentq(rate, a, b) for a, b in zip(grid[:-1], grid[1:], strict=True)
             if rate(a) * rate(b) < 0]  # fmt: skip
    assert len(roots) >= 1 and 0.0 < roots[0] < peak  # an interior first maximum
    expected = _spinning_flight(np.array([0.0, peak, *roots]))[1].max()
    # sampled at 1 kHz: near that maximum |hip"| < 30 m/s^2, so the error is < 30e-6 / 8 m
    assert hjgd == pytest.approx(expected, abs=1e-5)
    assert hcm == pytest.approx(2.35 + 3.0**2 / (2 * G), abs=1e-5)
    assert hjgd < hcm < hip.max()  # the later, upside-down hip is not the judged one
    assert assessment.cm_hip_offset([hcm], [hjgd]) == pytest.approx(hcm - hjgd)


def test_b_of_a_body_that_does_not_turn_is_its_fixed_cm_to_hip_distance():
    q, _ = free_flight(h=0.0)  # a rigid body in free flight without rotation
    trial = make_trial(q)
    v = assessment.assess(trial, cutoff=None)
    cm, hip = kinematics.center_of_mass(q, BODY)[:, 1], kinematics.q_to_joints(q, BODY)[:, 3, 1]
    offset = cm[0] - hip[0]
    np.testing.assert_allclose(cm - hip, offset, atol=1e-12)  # it is fixed
    assert v["HCM"] - v["HJGD"] == pytest.approx(offset, abs=1e-12)
    assert assessment.cm_hip_offset([v["HCM"]] * 2, [v["HJGD"]] * 2) == pytest.approx(offset)


def test_heights_need_matching_finite_records():
    with pytest.raises(ValueError, match="same shape"):
        assessment.judged_hip_height(np.ones(5), np.ones(4))
    with pytest.raises(ValueError, match="finite"):
        assessment.judged_hip_height(np.ones(5), np.array([1.0, np.nan, 1.0, 1.0, 1.0]))
    with pytest.raises(ValueError, match="same shape"):
        assessment.peak_cm_height(np.ones((3, 2)))
    with pytest.raises(ValueError, match="HCM and HJGD"):
        assessment.cm_hip_offset([2.7, 2.8], [2.6])


# --- a flight measured to a chosen CM height (like-for-like comparisons, issue 26) ------------
def _truth_flight():
    from vaultlib import film

    truth = film.load_truths()["trial2"]
    return truth, assessment.smooth(truth, cutoff=None)


def test_flight_to_height_is_the_ballistic_time_on_the_noise_free_truth():
    from vaultlib import deterministic

    truth, s = _truth_flight()
    to, ld = truth.events["takeoff"], truth.events["landing"]
    # the take-off state from the flight itself (the CM's parabola; a finite difference at the
    # take-off frame would mix the push-off's acceleration into it)
    t = (np.arange(to, ld + 1) - to) / truth.fps
    y0, vy, half_g = np.polynomial.polynomial.polyfit(t, s.cm[to : ld + 1, 1], 2)
    vx = np.polynomial.polynomial.polyfit(t, s.cm[to : ld + 1, 0], 1)[1]
    assert half_g == pytest.approx(-G / 2, rel=1e-6)  # it is a parabola
    for height in (s.cm[ld, 1], s.cm[ld, 1] + 0.3, s.cm[to, 1], s.cm[to : ld + 1, 1].max() - 0.2):
        t, d = assessment.flight_to_height(truth, s, float(height))
        expected = float(deterministic.flight_time(y0, vy, height))
        # linear interpolation between 10 ms frames of a parabola: < g dt^2 / 8 in height
        assert t == pytest.approx(expected, abs=2e-4)
        assert d == pytest.approx(vx * expected, abs=2e-3)


def test_flight_to_height_refuses_a_height_the_flight_does_not_reach():
    truth, s = _truth_flight()
    post = s.cm[truth.postflight, 1]
    with pytest.raises(ValueError, match="trial2: the CM does not come down to"):
        assessment.flight_to_height(truth, s, float(post.max()) + 0.01)  # above the peak
    with pytest.raises(ValueError, match="at the landing frame"):
        assessment.flight_to_height(truth, s, float(post[-1]) - 0.01)  # below the last frame
