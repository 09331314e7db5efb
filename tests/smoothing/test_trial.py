"""Tests of vaultlib.smoothing.trial: the one smoothing of a trial (unwrap, filter, derivatives)."""

import dataclasses

import numpy as np
import pytest

from vaultlib import assessment, film, kinematics
from vaultlib.film import Trial
from vaultlib.optimize import constraints, ritz, starts
from vaultlib.segments import thesis_body
from vaultlib.smoothing import butterworth, central_difference, smooth_trial
from vaultlib.smoothing.explorer_data import ExplorerData

BODY = thesis_body()
FS = 100.0
N = 120


def trial_of(q, name="motion"):
    """A Trial whose joints are exactly the configurations q (n, 7) of the thesis's body."""
    n = len(q)
    events = {"hand_contact": 20, "takeoff": 45, "landing": n - 10}
    meta = {"subject_mass_kg": BODY.total_mass, "units": "m"}
    joints = kinematics.q_to_joints(q, BODY)
    return Trial(name, np.arange(n) / FS, joints, np.arange(n), events, FS, meta)


def tucking_motion(n=N):
    """q (n, 7): a forward somersault (x3 past several multiples of pi) whose shoulder (x5)
    and hip (x6) pass +pi and whose knee (x7) passes -pi: every angle leaves (-pi, pi]."""
    t = np.arange(n) / FS
    q = np.zeros((n, 7))
    q[:, 0], q[:, 1] = 1.0 + 3.0 * t, 1.5 + 2.0 * t - 4.9 * t**2
    q[:, 2] = 0.5 + 9.0 * t  # 10.8 rad: almost two turns
    q[:, 3] = -0.2 + 0.1 * np.sin(3 * t)
    q[:, 4] = 2.6 + 0.9 * np.sin(2.5 * t)  # shoulder up to 3.5 rad
    q[:, 5] = 2.4 + 1.2 * t  # hip from 2.4 to 3.8 rad
    q[:, 6] = -2.7 - 0.8 * t  # knee from -2.7 to -3.65 rad
    return q


def test_angles_that_pass_pi_come_out_continuous_and_equal_the_motion():
    q = tucking_motion()
    wrapped = kinematics.joints_to_q(trial_of(q).joints)
    assert np.abs(np.diff(wrapped[:, 4:], axis=0)).max() > 6  # joints_to_q jumps by 2 pi there
    s = smooth_trial(trial_of(q), cutoff=None)
    # the first frame is in (-pi, pi], so the recovered angles equal the motion's
    np.testing.assert_allclose(s.q, q, atol=1e-12)
    smooth = smooth_trial(trial_of(q), cutoff=6.0)
    assert np.abs(np.diff(smooth.q[:, 2:], axis=0)).max() < 0.2  # no 2 pi step anywhere
    # a slow motion passes the 6 Hz filter: away from the ends the angles are the motion's
    np.testing.assert_allclose(smooth.q[15:-15], q[15:-15], atol=2e-3)


def test_derivatives_of_a_known_polynomial_motion_are_exact():
    # central differences are exact for quadratics (first derivative) and cubics (second),
    # ends included (one-sided second-order formulas)
    t = np.arange(N) / FS
    a = np.array([0.5, 1.2, 0.3, -0.2, 0.4, 0.6, -0.3])
    b = np.array([3.0, 2.0, -8.0, 0.5, -1.0, 2.0, -0.5])
    c = np.array([0.0, -4.9, 1.5, 0.2, 0.3, -0.4, 0.1])
    d = np.array([0.0, 0.0, 0.4, 0.0, 0.1, 0.0, 0.0])
    q = a + b * t[:, None] + c * t[:, None] ** 2
    s = smooth_trial(trial_of(q), cutoff=None)
    np.testing.assert_allclose(s.qdot, b + 2 * c * t[:, None], atol=1e-8)
    np.testing.assert_allclose(s.qddot, np.broadcast_to(2 * c, q.shape), atol=1e-5)
    cubic = q + d * t[:, None] ** 3
    s3 = smooth_trial(trial_of(cubic), cutoff=None)
    np.testing.assert_allclose(s3.qddot, 2 * c + 6 * d * t[:, None], atol=1e-5)
    np.testing.assert_array_equal(s.time, t)


def test_a_line_passes_the_filter_and_its_rates_are_constant():
    # a long padlen outlasts the filter's start-up transient: a line then passes unchanged
    t = np.arange(N) / FS
    q = np.array([0.5, 1.0, 0.3, -0.2, 0.4, 0.6, -0.3]) + np.outer(t, [3, 2, -8, 0.5, -1, 2, -1])
    s = smooth_trial(trial_of(q), cutoff=6.0, padlen=N - 1)
    np.testing.assert_allclose(s.q, q, atol=1e-8)
    np.testing.assert_allclose(s.qdot, np.broadcast_to(s.qdot[0], q.shape), atol=1e-5)


def test_filter_options_and_per_coordinate_cutoffs():
    q = tucking_motion() + np.random.default_rng(3).normal(0, 2e-3, (N, 7))
    trial = trial_of(q)
    raw = smooth_trial(trial, cutoff=None).q
    for kw in ({}, {"order": 4}, {"correct": True, "padtype": "even", "padlen": 20}):
        s = smooth_trial(trial, cutoff=5.0, **kw)
        np.testing.assert_array_equal(s.q, butterworth(raw, FS, 5.0, **kw))
        np.testing.assert_array_equal(s.qdot, central_difference(s.q, 1 / FS))
        np.testing.assert_array_equal(s.qddot, central_difference(s.q, 1 / FS, order=2))
    fc = np.array([4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0])
    per = smooth_trial(trial, cutoff=fc)
    for k, f in enumerate(fc):
        np.testing.assert_array_equal(per.q[:, k], butterworth(raw[:, k], FS, f))
    same = smooth_trial(trial, cutoff=np.full(7, 5.0))
    np.testing.assert_array_equal(same.q, smooth_trial(trial, cutoff=5.0).q)


def test_the_trial_is_not_modified_and_bad_cutoffs_are_refused():
    trial = trial_of(tucking_motion())
    before = trial.joints.copy()
    s = smooth_trial(trial)
    s.q[:] = 0.0
    np.testing.assert_array_equal(trial.joints, before)
    with pytest.raises(ValueError, match=r"cutoff must be a float or of shape \(7,\)"):
        smooth_trial(trial, cutoff=[6.0, 6.0])
    with pytest.raises(ValueError, match="cutoff must be in"):
        smooth_trial(trial, cutoff=60.0)
    with pytest.raises(ValueError, match="cutoff must be in"):
        smooth_trial(trial, cutoff=[6.0] * 6 + [np.nan])
    with pytest.raises(TypeError):
        smooth_trial(trial, 6.0)  # options are keyword-only
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.q = None


def test_every_chapter_smooths_a_trial_the_same_way():
    """Assessment, explorer, bounds and the fitted start take their q from smooth_trial, so an
    angle passing pi is unwrapped for all of them."""
    trial = film.load_trials()[1]
    s = smooth_trial(trial)
    a = assessment.smooth(trial)
    for name in ("q", "qdot", "qddot"):
        np.testing.assert_array_equal(getattr(a, name), getattr(s, name))
    data = ExplorerData([trial])
    np.testing.assert_array_equal(data.raw_q(trial.name), smooth_trial(trial, cutoff=None).q)
    for k, coordinate in enumerate(("x1", "x4", "x7")):
        col = (0, 3, 6)[k]
        c = data.curves(trial.name, coordinate, "velocity", 6.0)
        np.testing.assert_array_equal(c.smoothed, s.qdot[:, col])
    rows = trial.contact
    lo, hi = constraints.contact_extrema(trial)
    np.testing.assert_array_equal(lo[0], s.q[rows].min(axis=0))
    np.testing.assert_array_equal(hi[0], s.q[rows].max(axis=0))
    t = trial.time[rows] - trial.event_time("hand_contact")
    fitted = starts.fit_trial(trial)[:-1].reshape(7, 6)
    np.testing.assert_allclose(fitted, np.polynomial.polynomial.polyfit(t, s.q[rows], 5).T)


def test_bounds_and_fit_of_a_trial_whose_shoulder_passes_pi_are_those_of_the_motion():
    q = tucking_motion()
    trial = trial_of(q)
    rows = trial.contact
    wrapped = kinematics.joints_to_q(trial.joints)[rows]
    assert wrapped[:, 4].min() < 0 < q[rows, 4].min()  # x5 passes pi during the contact
    lo, hi = constraints.contact_extrema(trial, cutoff=None)
    np.testing.assert_allclose(lo[0], q[rows].min(axis=0), atol=1e-12)
    np.testing.assert_allclose(hi[0], q[rows].max(axis=0), atol=1e-12)
    coefs, t_c = ritz.unpack(starts.fit_trial(trial, cutoff=None))
    t = trial.time[rows] - trial.event_time("hand_contact")
    np.testing.assert_allclose(ritz.evaluate(coefs, t)[0], q[rows], atol=1e-6)
    assert t_c == pytest.approx(trial.event_time("takeoff") - trial.event_time("hand_contact"))
