"""Chapter 5's display logic (vaultlib.postflight.simulation): the push-off observation table
and the animation frames. The tuck and its depth are tested in test_tuck.py."""

import numpy as np
import pandas as pd
import pytest
from signals import LAND, OPEN, TUCK

from vaultlib import postflight as pf
from vaultlib import thesis
from vaultlib.kinematics import center_of_mass, q_to_joints
from vaultlib.postflight import simulation as sim
from vaultlib.postflight import tuck as pt
from vaultlib.segments import thesis_body

BODY = thesis_body()
IV7 = thesis.table("IV.7")["value"]
Y_LAND = thesis.table("IV.6").loc["landing_cm_height", "value"]


@pytest.fixture(scope="module")
def trial_post():
    """A 'trial' postflight: an exact flight from a Table IV.7-like take-off, tucking into TUCK
    over 0.3 of the flight, holding it to 0.6 and opening to LAND."""
    cm, v = (0.0, IV7["HCMTO"]), (IV7["HVTO"], IV7["VVTO"])
    q0, qd0 = pf.takeoff_state(OPEN, 1.6, cm, v, IV7["AMPSF"], BODY)
    t = np.linspace(0.0, pf.landing_time(cm, v, Y_LAND), 61)
    T = t[-1]
    prof = pf.tuck_profile(t, (0.0, 0.3 * T), (0.6 * T, T), TUCK, OPEN, landing_pose=LAND)
    return pf.exact_flight(q0, qd0, prof, t, BODY)


def test_simulation_re_exports_the_tuck_for_the_chapter():
    for name in ("TrialTuck", "tuck_from_trial", "tuck_flight", "tuck_depth_for_turns",
                 "TurnsOutOfReach", "TuckSolution", "tuck_for_somersaults"):  # fmt: skip
        assert getattr(sim, name) is getattr(pt, name), name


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
