"""Chapter 5's logic (vaultlib.postflight.simulation): the tuck from a trial, the tuck depth for a
given
number of turns, the push-off observation table, and the animation frames."""

import numpy as np
import pandas as pd
import pytest
from signals import LAND, OPEN, TUCK

from vaultlib import postflight as pf
from vaultlib import thesis
from vaultlib.kinematics import angular_momentum, center_of_mass, q_to_joints
from vaultlib.postflight import simulation as sim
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
    return sim.tuck_from_trial(trial_post.q, BODY)


def test_tuck_from_trial_recovers_the_poses_and_rotation(tuck, trial_post):
    np.testing.assert_allclose(tuck.tuck_pose, TUCK, atol=1e-9)  # held between 0.3 and 0.6
    np.testing.assert_allclose(tuck.landing_pose, LAND, atol=1e-9)
    assert 0.0 < tuck.u_tucked <= 0.3 and 0.6 <= tuck.u_opening < 1.0
    assert tuck.turns == pytest.approx(trial_post.turns, rel=1e-12)
    assert tuck.smallest_inertia <= tuck.mean_inertia <= trial_post.inertia.max()


def test_full_depth_reproduces_the_trial_and_zero_depth_stays_open(takeoff, tuck, trial_post):
    q0, qd0, t = takeoff
    full = sim.tuck_flight(q0, qd0, tuck, t, BODY, depth=1.0)
    none = sim.tuck_flight(q0, qd0, tuck, t, BODY, depth=0.0)
    assert full.inertia.min() == pytest.approx(tuck.smallest_inertia, rel=1e-9)
    assert none.turns < full.turns  # deeper tuck -> smaller I -> more turns (same H, same T)


def test_tuck_depth_gives_the_requested_turns(takeoff, tuck):
    q0, qd0, t = takeoff
    lo = sim.tuck_flight(q0, qd0, tuck, t, BODY, depth=0.0).turns
    hi = sim.tuck_flight(q0, qd0, tuck, t, BODY, depth=1.0).turns
    wanted = [lo + f * (hi - lo) for f in (0.3, 0.7)]
    depths = [sim.tuck_depth_for_turns(q0, qd0, tuck, t, BODY, turns=n) for n in wanted]
    for d, n in zip(depths, wanted, strict=True):
        flight = sim.tuck_flight(q0, qd0, tuck, t, BODY, depth=d)
        assert flight.turns == pytest.approx(n, abs=1e-4)
        assert np.ptp(angular_momentum(flight.q, flight.qdot, BODY)) < 1e-6  # H conserved
        assert flight.landing_cm_height == pytest.approx(Y_LAND, abs=1e-9)
    assert 0.0 < depths[0] < depths[1] < 1.0  # more turns need a deeper tuck


def test_bad_tuck_input_raises_naming_the_parameter(takeoff, tuck, trial_post):
    q0, qd0, t = takeoff
    with pytest.raises(ValueError, match="post_q"):
        sim.tuck_from_trial(trial_post.q[:, :6], BODY)
    with pytest.raises(ValueError, match="post_q"):  # rigid: I never falls
        sim.tuck_from_trial(np.repeat(trial_post.q[:1], 5, axis=0), BODY)
    with pytest.raises(ValueError, match="within"):
        sim.tuck_from_trial(trial_post.q, BODY, within=1.5)
    with pytest.raises(ValueError, match="depth"):
        sim.tuck_flight(q0, qd0, tuck, t, BODY, depth=np.nan)
    with pytest.raises(ValueError, match="turns"):
        sim.tuck_depth_for_turns(q0, qd0, tuck, t, BODY, turns=-1.0)
    with pytest.raises(ValueError, match="turns"):  # beyond even the full tuck
        sim.tuck_depth_for_turns(q0, qd0, tuck, t, BODY, turns=10.0)
    with pytest.raises(ValueError, match="bracket"):
        sim.tuck_depth_for_turns(q0, qd0, tuck, t, BODY, bracket=(1.0, 0.0))


def _pushoff(x5, x6, n=21):
    """A push-off whose x5, x6 follow the given functions of normalized time u."""
    u = np.linspace(0.0, 1.0, n)
    q = np.zeros((n, 7))
    q[:, 4], q[:, 5] = x5(u), x6(u)
    qd = np.gradient(q, u, axis=0)
    return u, q, qd


def test_pushoff_metrics_find_the_extremes():
    u, q, qd = _pushoff(lambda u: np.sin(np.pi * u), lambda u: (u - 0.25) ** 2 - 0.5)
    m = sim.pushoff_metrics(u, q, qd, takeoff_cm_height=2.3)
    assert m["largest x5 (shoulder extension)"] == pytest.approx(1.0)
    assert m["time of maximum hip extension"] == pytest.approx(0.25)
    assert m["smallest x6 (hip extension)"] == pytest.approx(-0.5)
    assert m["time of fastest shoulder flexion"] == pytest.approx(1.0)  # x5 falls fastest at end
    assert m["fastest shoulder flexion (rad/s)"] > 0
    assert m["x6 at take-off"] == pytest.approx(q[-1, 5])
    assert set(m.index) == {metric for metric, _ in sim.OBSERVATIONS.values()}


def test_observation_holds_agrees_with_its_numbers():
    trial = sim.pushoff_metrics(*_pushoff(np.sin, np.cos), takeoff_cm_height=2.34)
    simulated = sim.pushoff_metrics(
        *_pushoff(lambda u: 1.3 * np.sin(2 * u), lambda u: np.cos(u) - u), takeoff_cm_height=2.27
    )
    table = sim.pushoff_observations(trial, simulated)
    assert list(table.index) == list(sim.OBSERVATIONS)
    for name, (_, rel) in sim.OBSERVATIONS.items():
        a, b = table.loc[name, ["trial", "simulated"]]
        assert table.loc[name, "holds here"] == (b > a if rel == ">" else b < a)
    assert table.loc["lower take-off CM height in the simulation", "holds here"]
    swapped = sim.pushoff_observations(simulated, trial)  # strict inequalities flip
    differ = table["trial"] != table["simulated"]
    assert (swapped["holds here"][differ] != table["holds here"][differ]).all()


def test_bad_pushoff_input_raises_naming_the_parameter():
    u, q, qd = _pushoff(np.sin, np.cos)
    with pytest.raises(ValueError, match="qdot"):
        sim.pushoff_metrics(u, q, qd[:-1], takeoff_cm_height=2.3)
    with pytest.raises(ValueError, match="u"):
        sim.pushoff_metrics(u[:1], q[:1], qd[:1], takeoff_cm_height=2.3)
    m = sim.pushoff_metrics(u, q, qd, takeoff_cm_height=2.3)
    with pytest.raises(ValueError, match="simulated"):
        sim.pushoff_observations(m, m.drop("x6 at take-off"))
    with pytest.raises(ValueError, match="trial"):
        sim.pushoff_observations(pd.Series(dtype=float), m)


def test_animation_frames_are_in_step_and_the_preflight_moves_to_the_grip(trial_post):
    q = trial_post.q
    tj, tc = q_to_joints(q, BODY), center_of_mass(q, BODY)
    oq = q[10:].copy()
    oq[:, 0] += 0.4  # the optimum: its own frames from "hand contact", hands 0.4 m farther on
    oj, oc = q_to_joints(oq, BODY), center_of_mass(oq, BODY)
    counts = (4, 6, 8)
    fa, fb, ca, cb = sim.animation_frames(tj, tc, oj, oc, events=(10, 25, 60), n_push=20,
                                          counts=counts)  # fmt: skip
    assert fa.shape == fb.shape == (sum(counts), 6, 2) and ca.shape == cb.shape == (18, 2)
    np.testing.assert_allclose(fb[: counts[0]] - fa[: counts[0]], 0.0 * fa[:4] + [0.4, 0.0])
    np.testing.assert_allclose(cb[: counts[0]] - ca[: counts[0]], 0.0 * ca[:4] + [0.4, 0.0])
    np.testing.assert_allclose(fa[counts[0]], tj[10])  # each phase starts at its event
    np.testing.assert_allclose(fb[counts[0]], oj[0])
    np.testing.assert_allclose(fb[counts[0] + counts[1]], oj[19])  # the optimum's take-off
    np.testing.assert_allclose(fa[-1], tj[60])
    with pytest.raises(ValueError, match="events"):
        sim.animation_frames(tj, tc, oj, oc, events=(25, 10, 60), n_push=20)
    with pytest.raises(ValueError, match="n_push"):
        sim.animation_frames(tj, tc, oj, oc, events=(10, 25, 60), n_push=len(oj))
