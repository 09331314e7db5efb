"""The simulated postflight's tuck (vaultlib.postflight.tuck): taken from a trial, scaled until
the trunk turns the somersaults wanted or lands upright; what it says when it cannot."""

import numpy as np
import pytest
from scipy.integrate import simpson
from signals import LAND, OPEN, TUCK

from vaultlib import postflight as pf
from vaultlib import thesis
from vaultlib.kinematics import angular_momentum
from vaultlib.postflight import tuck as pt
from vaultlib.segments import thesis_body

BODY = thesis_body()
IV7 = thesis.table("IV.7")["value"]
Y_LAND = thesis.table("IV.6").loc["landing_cm_height", "value"]


@pytest.fixture(scope="module")
def takeoff():
    """A Table IV.7-like take-off state and its time grid to the Table IV.6 landing height."""
    cm, v = (0.0, IV7["HCMTO"]), (IV7["HVTO"], IV7["VVTO"])
    q0, qd0 = pf.takeoff_state(OPEN, 1.6, cm, v, IV7["AMPSF"], BODY)
    return q0, qd0, np.linspace(0.0, pf.landing_time(cm, v, Y_LAND), 61)


@pytest.fixture(scope="module")
def trial_post(takeoff):
    """A 'trial' postflight: an exact flight tucking into TUCK over 0.2-0.35 of the flight,
    holding it to 0.6 and opening to LAND."""
    q0, qd0, t = takeoff
    T = t[-1]
    prof = pf.tuck_profile(t, (0.0, 0.3 * T), (0.6 * T, T), TUCK, OPEN, landing_pose=LAND)
    return pf.exact_flight(q0, qd0, prof, t, BODY)


@pytest.fixture(scope="module")
def tuck(trial_post):
    return pt.tuck_from_trial(trial_post.q, BODY)


def test_tuck_from_trial_recovers_the_poses_and_rotation(tuck, trial_post):
    np.testing.assert_allclose(tuck.tuck_pose, TUCK, atol=1e-9)  # held between 0.3 and 0.6
    np.testing.assert_allclose(tuck.landing_pose, LAND, atol=1e-9)
    assert 0.0 < tuck.u_tucked <= 0.3 and 0.6 <= tuck.u_opening < 1.0
    assert tuck.turns == pytest.approx(trial_post.turns, rel=1e-12)
    assert tuck.turns == pf.trunk_turns(trial_post.q)  # the trunk's, not the forearm's
    assert tuck.forearm_turns == pf.forearm_turns(trial_post.q)
    assert tuck.smallest_inertia <= tuck.mean_inertia <= trial_post.inertia.max()


def test_full_depth_reproduces_the_trial_and_zero_depth_stays_open(takeoff, tuck, trial_post):
    q0, qd0, t = takeoff
    full = pt.tuck_flight(q0, qd0, tuck, t, BODY, depth=1.0)
    none = pt.tuck_flight(q0, qd0, tuck, t, BODY, depth=0.0)
    assert full.inertia.min() == pytest.approx(tuck.smallest_inertia, rel=1e-9)
    assert none.turns < full.turns  # deeper tuck -> smaller I -> more turns (same H, same T)


def test_tuck_depth_gives_the_requested_turns(takeoff, tuck):
    q0, qd0, t = takeoff
    lo = pt.tuck_flight(q0, qd0, tuck, t, BODY, depth=0.0).turns
    hi = pt.tuck_flight(q0, qd0, tuck, t, BODY, depth=1.0).turns
    wanted = [lo + f * (hi - lo) for f in (0.3, 0.7)]
    depths = [pt.tuck_depth_for_turns(q0, qd0, tuck, t, BODY, turns=n) for n in wanted]
    for d, n in zip(depths, wanted, strict=True):
        flight = pt.tuck_flight(q0, qd0, tuck, t, BODY, depth=d)
        assert flight.turns == pytest.approx(n, abs=1e-4)
        assert flight.turns == pf.trunk_turns(flight.q)  # the depth is sought on the trunk
        assert np.ptp(angular_momentum(flight.q, flight.qdot, BODY)) < 1e-6  # H conserved
        assert flight.landing_cm_height == pytest.approx(Y_LAND, abs=1e-9)
    assert 0.0 < depths[0] < depths[1] < 1.0  # more turns need a deeper tuck


def test_bad_tuck_input_raises_naming_the_parameter(takeoff, tuck, trial_post):
    q0, qd0, t = takeoff
    with pytest.raises(ValueError, match="post_q"):
        pt.tuck_from_trial(trial_post.q[:, :6], BODY)
    with pytest.raises(ValueError, match="post_q"):  # rigid: I never falls
        pt.tuck_from_trial(np.repeat(trial_post.q[:1], 5, axis=0), BODY)
    with pytest.raises(ValueError, match="within"):
        pt.tuck_from_trial(trial_post.q, BODY, within=1.5)
    with pytest.raises(ValueError, match="depth"):
        pt.tuck_flight(q0, qd0, tuck, t, BODY, depth=np.nan)
    with pytest.raises(ValueError, match="turns"):
        pt.tuck_depth_for_turns(q0, qd0, tuck, t, BODY, turns=-1.0)
    with pytest.raises(ValueError, match="bracket"):
        pt.tuck_depth_for_turns(q0, qd0, tuck, t, BODY, bracket=(1.0, 0.0))


def test_out_of_reach_says_how_far_the_model_gets(takeoff, tuck):
    q0, qd0, t = takeoff
    full = pt.tuck_flight(q0, qd0, tuck, t, BODY, depth=1.0).turns
    none = pt.tuck_flight(q0, qd0, tuck, t, BODY, depth=0.0).turns
    with pytest.raises(pt.TurnsOutOfReach, match="turns: 10.000 trunk somersaults") as info:
        pt.tuck_depth_for_turns(q0, qd0, tuck, t, BODY, turns=10.0)
    err = info.value
    assert isinstance(err, ValueError) and "short of" in str(err)
    assert err.turns == 10.0 and err.closest_depth == 1.0  # the deepest tuck gets farthest
    assert err.closest_turns == pytest.approx(full) and err.reach[1] == pytest.approx(full)
    assert err.reach[0] == pytest.approx(none)
    with pytest.raises(pt.TurnsOutOfReach, match="beyond") as info:  # a stiff body over-turns
        pt.tuck_depth_for_turns(q0, qd0, tuck, t, BODY, turns=0.5 * none)
    assert info.value.closest_depth == 0.0


def test_tuck_for_an_upright_landing(takeoff, tuck):
    q0, qd0, t = takeoff
    sol = pt.tuck_for_somersaults(q0, qd0, tuck, t, BODY, turns=1.5)
    assert sol.aim == "upright" and sol.target_turns == pf.turns_to_upright(q0, turns=1.5)
    # this take-off leaves the trunk short of the handstand, so upright needs more than 1.5
    assert pf.trunk_from_upright_deg(q0) > -180.0 + 1.0 and sol.target_turns > 1.5
    assert sol.flight.turns == pytest.approx(sol.target_turns, abs=1e-5)
    assert sol.flight.landing_trunk_deg == pytest.approx(0.0, abs=1e-2) and sol.upright
    assert sol.flight.forearm_turns != pytest.approx(sol.flight.turns, abs=1e-2)


def test_tuck_for_exact_turns_and_the_inertia_it_needs(takeoff, tuck):
    q0, qd0, t = takeoff
    sol = pt.tuck_for_somersaults(q0, qd0, tuck, t, BODY, turns=1.5, aim="turns")
    f = sol.flight
    assert sol.target_turns == 1.5 and f.turns == pytest.approx(1.5, abs=1e-5)
    # 1.5 turns from a trunk short of the handstand land it short of upright by as much
    lean0 = (pf.trunk_from_upright_deg(q0) + 540.0 + 180.0) % 360.0 - 180.0
    assert lean0 < -pf.UPRIGHT_TOL_DEG  # this take-off is 18 deg short of the handstand
    assert f.landing_trunk_deg == pytest.approx(lean0, abs=1e-3)
    assert not sol.upright
    assert sol.whole_body_turns == pf.whole_body_turns(f.q, f.qdot, f.t, BODY)
    assert sol.shape_turns == pytest.approx(f.turns - sol.whole_body_turns, abs=1e-12)
    # the inertia needed is this flight's harmonic time mean of I: |H| T / (2 pi n_body)
    harmonic = (f.t[-1] - f.t[0]) / simpson(1.0 / f.inertia, x=f.t)
    assert sol.inertia_needed == pytest.approx(harmonic, rel=1e-4)
    assert sol.inertia_needed != pytest.approx(pf.rotation_needed(1.5, f.t[-1], f.H), rel=1e-3)
    with pytest.raises(ValueError, match="aim"):
        pt.tuck_for_somersaults(q0, qd0, tuck, t, BODY, aim="forearm")
