"""Free-flight physics (vaultlib.postflight) and the thesis's sequential method
(vaultlib.postflight.sequential): conservation laws, limits, bounds and bad input."""

import functools

import numpy as np
import pytest
from scipy.integrate import simpson
from signals import LAND, OPEN, TUCK

from vaultlib import postflight as pf
from vaultlib import thesis
from vaultlib.constants import G
from vaultlib.film import Trial
from vaultlib.kinematics import (
    angular_momentum,
    center_of_mass,
    moment_of_inertia,
    q_to_joints,
)
from vaultlib.postflight import sequential as ps
from vaultlib.segments import thesis_body

BODY = thesis_body()
IV7 = thesis.table("IV.7")["value"]
Y_LAND = thesis.table("IV.6").loc["landing_cm_height", "value"]
CM_X0 = 2.62  # take-off CM x (m): keeps the wrist inside Table IV.8's x1 range, both ends
FAST = {"maxiter": 200}  # Complex iterations per step in the tests (speed, not accuracy)


def _takeoff(H, vx, vy, y0, x3=1.6):
    return pf.takeoff_state(OPEN, x3, (CM_X0, y0), (vx, vy), H, BODY)


def _tucked_flight(H, vx, vy, y0, *, tuck=TUCK, dt=0.01):
    q0, qd0 = _takeoff(H, vx, vy, y0)
    T = pf.landing_time((CM_X0, y0), (vx, vy), Y_LAND)
    prof = functools.partial(
        pf.tuck_profile, t_tuck=(0.05, 0.3), t_open=(T - 0.3, T - 0.05), tuck_pose=tuck,
        open_pose=OPEN, landing_pose=LAND,
    )  # fmt: skip
    return q0, qd0, T, pf.exact_flight(q0, qd0, prof, np.linspace(0.0, T, round(T / dt) + 1), BODY)


@pytest.fixture(scope="module")
def optimum_flight():
    """Exact flight from a Table IV.7-like take-off (H = AMPSF, HVTO, VVTO, HCMTO)."""
    return _tucked_flight(IV7["AMPSF"], IV7["HVTO"], IV7["VVTO"], IV7["HCMTO"], dt=0.002)


@pytest.fixture(scope="module")
def reference():
    """A trial-2-like reference postflight at 100 frames/s (H from Table IV.6's AM_pt)."""
    am_pt = thesis.table("IV.6").loc["AM_pt", "value"]
    return _tucked_flight(am_pt, 4.0, 3.07, 2.338)[3]


@pytest.fixture(scope="module")
def sequential(optimum_flight, reference):
    q0, qd0, T, _ = optimum_flight
    return ps.sequential_postflight(
        q0, qd0, reference.q, reference.t, t_flight=T, seed=3, restarts=0, complex_options=FAST
    )


# --- exact flight ------------------------------------------------------------------------


def test_cm_acceleration_is_gravity(optimum_flight):
    *_, r = optimum_flight
    cm = center_of_mass(r.q, BODY)  # recomputed from q, not the stored parabola
    h = np.diff(r.t)[0]
    acc = (cm[2:] - 2 * cm[1:-1] + cm[:-2]) / h**2
    # Second differences of a parabola are exact; the tolerance covers rounding, 1e-15 m / h^2.
    np.testing.assert_allclose(acc, np.broadcast_to([0.0, -G], acc.shape), atol=1e-6)


def test_angular_momentum_is_constant(optimum_flight):
    q0, qd0, _, r = optimum_flight
    H = angular_momentum(r.q, r.qdot, BODY)
    np.testing.assert_allclose(H, angular_momentum(q0, qd0, BODY), rtol=1e-8)
    assert r.H == pytest.approx(IV7["AMPSF"], rel=1e-12)


def test_x3_rate_is_integrated_consistently(optimum_flight):
    *_, r = optimum_flight
    # x3's history must be the integral of the returned rate (trapezoid error ~ h^2 x3''').
    x3 = r.q[0, 2] + np.concatenate(
        [[0], np.cumsum(np.diff(r.t) * 0.5 * (r.qdot[1:, 2] + r.qdot[:-1, 2]))]
    )
    np.testing.assert_allclose(r.q[:, 2], x3, atol=1e-4)


def test_landing_height_and_grid_variant_agree(optimum_flight):
    q0, qd0, T, r = optimum_flight
    assert r.landing_cm_height == pytest.approx(Y_LAND, abs=1e-9)
    arrays = pf.tuck_profile(r.t, (0.05, 0.3), (T - 0.3, T - 0.05), TUCK, OPEN, landing_pose=LAND)
    r2 = pf.exact_flight(q0, qd0, arrays, r.t, BODY)
    assert r2.turns == pytest.approx(r.turns, abs=1e-6)  # spline quadrature vs solve_ivp


def test_rigid_body_rotates_uniformly():
    q0, qd0 = _takeoff(-90.0, 4.0, 3.0, 2.3)
    t = np.linspace(0.0, 0.8, 41)
    r = pf.exact_flight(q0, qd0, (np.tile(OPEN, (41, 1)), np.zeros((41, 4))), t, BODY)
    rate = 90.0 / moment_of_inertia(q0, BODY)  # x3dot = -H / I
    np.testing.assert_allclose(r.q[:, 2], q0[2] + rate * t, rtol=1e-12)
    seg = np.diff(q_to_joints(r.q, BODY), axis=1)  # the shape is rigid: lengths unchanged
    np.testing.assert_allclose(np.linalg.norm(seg, axis=-1), np.tile(BODY.length, (41, 1)))


def test_more_tuck_turns_more():
    turns = []
    for s in (0.0, 0.4, 0.7, 1.0):
        *_, r = _tucked_flight(IV7["AMPSF"], IV7["HVTO"], IV7["VVTO"], IV7["HCMTO"],
                               tuck=OPEN + s * (TUCK - OPEN), dt=0.02)  # fmt: skip
        turns.append(r.turns)
    assert np.all(np.diff(turns) > 0), turns


def test_rotation_needed_inverts_rigid_rotation():
    inertia = moment_of_inertia(np.r_[0, 0, 0, OPEN], BODY)
    T = 0.9
    turns = 90.0 * T / inertia / (2 * np.pi)
    assert pf.rotation_needed(turns, T, -90.0) == pytest.approx(inertia)


def test_rotation_needed_counts_the_trunk(optimum_flight):
    """With the joint motion's own trunk rotation (shape_turns), the mean inertia needed for
    the flight's trunk turns is the flight's harmonic time mean of I."""
    *_, r = optimum_flight
    shape = r.turns - pf.whole_body_turns(r.q, r.qdot, r.t, BODY)
    harmonic = r.t[-1] / simpson(1.0 / r.inertia, x=r.t)
    assert pf.rotation_needed(r.turns, r.t[-1], r.H, shape_turns=shape) == pytest.approx(harmonic)
    assert r.landing_trunk_deg == pf.trunk_from_upright_deg(r.q[-1])
    with pytest.raises(ValueError, match="shape_turns"):
        pf.rotation_needed(1.5, 0.9, -90.0, shape_turns=1.5)


def test_tuck_profile_is_smooth_and_hits_poses():
    t = np.linspace(0, 1, 2001)
    a, r = pf.tuck_profile(t, (0.1, 0.3), (0.6, 0.9), TUCK, OPEN, landing_pose=LAND)
    np.testing.assert_allclose(a[0], OPEN)
    np.testing.assert_allclose(a[1000], TUCK)
    np.testing.assert_allclose(a[-1], LAND)
    np.testing.assert_allclose(np.gradient(a, t, axis=0), r, atol=1e-3)
    # C2: the acceleration (differences of the rates) changes by at most jerk * h per step,
    # jerk <= 60 A / D^3 ~ 1.8e4 rad/s^3 here (9 rad/s^2 at h = 5e-4 s); a C1 profile would
    # jump by s''max A / D^2 ~ 350 rad/s^2 where a transition starts.
    acc = np.diff(r, axis=0) / np.diff(t)[0]
    assert np.abs(np.diff(acc, axis=0)).max() < 20.0


# --- sequential method -------------------------------------------------------------------


def test_sequential_stays_inside_table_iv8(sequential):
    c = sequential.checks
    assert c["inside_positions"].all() and c["inside_velocities"].all()
    assert c["inside_half_steps"].all() and c["relaxed"] == []
    lo, hi = thesis.postflight_bounds()
    assert np.all((sequential.q >= lo[0]) & (sequential.q <= hi[0]))


def test_sequential_shape_path_and_landing(sequential, reference, optimum_flight):
    s = sequential
    assert s.q.shape == (11, 7) and s.J.shape == (9,) and len(s.results) == 9
    np.testing.assert_allclose(s.t[-1], optimum_flight[2])
    np.testing.assert_allclose(s.q[0], optimum_flight[0])  # starts at the take-off state
    np.testing.assert_allclose(s.q[-1, 2:], reference.q[-1, 2:])  # ends in its landing pose
    assert s.cm[-1, 1] == pytest.approx(Y_LAND, abs=1e-9)  # moved onto the path
    assert np.all(s.J >= 0) and s.checks["cm_error"][-1] < 1e-9


def test_sequential_is_deterministic(optimum_flight, reference, sequential):
    q0, qd0, T, _ = optimum_flight
    again = ps.sequential_postflight(
        q0, qd0, reference.q, reference.t, t_flight=T, seed=3, restarts=0, complex_options=FAST
    )
    np.testing.assert_array_equal(again.q, sequential.q)


def test_flight_report_compares_methods(sequential):
    exact = pf.replay_exact(sequential, BODY, n_points=101)
    rep = pf.flight_report(sequential, exact, BODY)
    assert rep["turns_sequential"] == pf.trunk_turns(sequential.q)  # both on the trunk
    assert rep["turns_exact"] == pf.trunk_turns(exact.q)
    assert sequential.checks["forearm_turns"] == pf.forearm_turns(sequential.q)
    assert rep["landing_cm_height_thesis"] == pytest.approx(Y_LAND)
    assert rep["H_max_exact"] - rep["H_min_exact"] < 1e-8 * abs(rep["H_target"])
    assert rep["max_cm_error_exact"] < 1e-9
    assert rep["inside_bounds_sequential"]


def test_derived_bounds_from_trials(reference):
    joints = q_to_joints(reference.q, BODY)
    n = len(joints)
    trials = [Trial(f"t{i}", reference.t, joints + i * 0.1, np.arange(n),
                    {"hand_contact": 0, "takeoff": 0, "landing": n - 1}, 100.0)
              for i in range(2)]  # fmt: skip
    lo, hi = pf.derived_bounds(trials)
    assert lo.shape == hi.shape == (2, 7) and np.all(lo <= hi)
    assert lo[0, 0] == pytest.approx(reference.q[:, 0].min() + 0.05)  # mean of the two minima
    np.testing.assert_allclose(hi[0, 2:], reference.q[:, 2:].max(0), atol=1e-9)


# --- bad input ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"t_flight": 0.0}, "t_flight"),
        ({"t_flight": -1.0}, "t_flight"),
        ({"bounds": (np.ones((2, 7)), np.zeros((2, 7)))}, "bounds"),
        ({"n_intervals": 1}, "n_intervals"),
        ({"point3": "closest"}, "point3"),
        ({"variables": (7,)}, "variables"),
    ],
)
def test_sequential_bad_input(optimum_flight, reference, kwargs, name):
    q0, qd0, T, _ = optimum_flight
    args = {"t_flight": T} | kwargs
    with pytest.raises(ValueError, match=name):
        ps.sequential_postflight(q0, qd0, reference.q, reference.t, **args)


def test_reference_too_short(optimum_flight, reference):
    q0, qd0, T, _ = optimum_flight
    with pytest.raises(ValueError, match="reference_q"):
        ps.sequential_postflight(q0, qd0, reference.q[:5], reference.t[:5], t_flight=T)


def test_exact_flight_bad_input():
    q0, qd0 = _takeoff(-90.0, 4.0, 3.0, 2.3)
    t = np.linspace(0, 0.5, 11)
    still = (np.tile(OPEN, (11, 1)), np.zeros((11, 4)))
    with pytest.raises(ValueError, match="t:"):
        pf.exact_flight(q0, qd0, still, t[::-1], BODY)
    with pytest.raises(ValueError, match="joint_angles"):
        pf.exact_flight(q0, qd0, (np.tile(TUCK, (11, 1)), np.zeros((11, 4))), t, BODY)
    with pytest.raises(ValueError, match="joint_angles"):
        pf.exact_flight(q0, qd0, still[0], t, BODY)
    with pytest.raises(ValueError, match="t_tuck, t_open"):
        pf.tuck_profile(t, (0.3, 0.1), (0.4, 0.5), TUCK, OPEN)
    with pytest.raises(ValueError, match="turns"):
        pf.rotation_needed(0.0, 0.9, -90.0)


def test_package_exports_the_report():
    """Chapter 5 calls pf.replay_exact and pf.flight_report: the report module's functions."""
    from vaultlib.postflight import report as postflight_report

    for name in ["replay_exact", "flight_report", "derived_bounds"]:
        assert getattr(pf, name) is getattr(postflight_report, name), name
