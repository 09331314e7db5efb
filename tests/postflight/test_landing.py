"""The simulated vault's landing (vaultlib.postflight.landing): the tuck opened to a stretched
body before the landing, within the joint-rate bounds, and what the flight's end says of it.

Physics as physics: the pose held over the final interval, the opening's peak rates against the
bounds (the quintic's 1.875 d / D), the mat height against the CM of a straight body computed
segment by segment, the angular momentum conserved through the opening."""

import numpy as np
import pytest
from signals import LAND, OPEN, TUCK

from vaultlib import postflight as pf
from vaultlib import thesis
from vaultlib.kinematics import angular_momentum, q_to_joints
from vaultlib.postflight import landing as pl
from vaultlib.postflight import tuck as pt
from vaultlib.segments import thesis_body

BODY = thesis_body()
IV7 = thesis.table("IV.7")["value"]
Y_LAND = thesis.table("IV.6").loc["landing_cm_height", "value"]
RATES = thesis.table("IV.8").loc["velocity"].loc[["x4", "x5", "x6", "x7"]]
ARMS = LAND[:2]


@pytest.fixture(scope="module")
def setting():
    """A Table IV.7-like take-off, a tucked 'trial' postflight and its tuck, a landing."""
    cm, v = (0.0, IV7["HCMTO"]), (IV7["HVTO"], IV7["VVTO"])
    q0, qd0 = pf.takeoff_state(OPEN, 1.6, cm, v, 1.3 * IV7["AMPSF"], BODY)  # enough to land
    t = np.linspace(0.0, pf.landing_time(cm, v, Y_LAND), 181)
    T = t[-1]
    prof = pf.tuck_profile(t, (0.0, 0.3 * T), (0.6 * T, T), TUCK, OPEN, landing_pose=LAND)
    tuck = pt.tuck_from_trial(pf.exact_flight(q0, qd0, prof, t, BODY).q, BODY)
    land = pl.stretched_landing(ARMS, rate_lo=RATES["min"], rate_hi=RATES["max"])
    return q0, qd0, t, tuck, land


def test_stretched_landing_straightens_hips_and_knees_and_checks_its_input():
    land = pl.stretched_landing(ARMS, rate_lo=RATES["min"], rate_hi=RATES["max"])
    np.testing.assert_array_equal(land.pose, [*ARMS, 0.0, 0.0])
    assert land.hold == pf.FINAL_INTERVAL == pytest.approx(1 / 9)
    for bad, match in (
        ({"arms": [0.1]}, "arms"),
        ({"rate_lo": -np.abs(RATES["min"])[:3]}, "rate_lo"),
        ({"rate_lo": np.abs(RATES["min"])}, "rate_lo < 0 < rate_hi"),
        ({"hold": 1.0}, "hold"),
    ):
        kw = {"arms": ARMS, "rate_lo": RATES["min"], "rate_hi": RATES["max"]} | bad
        with pytest.raises(ValueError, match=match):
            pl.stretched_landing(kw.pop("arms"), **kw)


def test_the_flight_holds_the_stretched_pose_through_the_final_interval(setting):
    q0, qd0, t, tuck, land = setting
    f = pt.tuck_flight(q0, qd0, tuck, t, BODY, depth=0.8, landing=land)
    held = f.t >= f.t[-1] - land.hold * (f.t[-1] - f.t[0]) + 1e-12
    assert held.sum() >= len(t) // 9
    np.testing.assert_allclose(f.q[held, 3:], np.broadcast_to(land.pose, (held.sum(), 4)),
                               atol=1e-12)  # fmt: skip
    np.testing.assert_allclose(f.qdot[held, 3:], 0.0, atol=1e-12)
    assert np.ptp(angular_momentum(f.q, f.qdot, BODY)) < 1e-6  # H conserved through the opening
    assert f.landing_cm_height == pytest.approx(Y_LAND, abs=1e-9)


def test_the_opening_peaks_at_the_bounds_of_its_slowest_joint(setting):
    q0, qd0, t, tuck, land = setting
    depth = 0.8
    tuck_pose = q0[3:] + depth * (tuck.tuck_pose - q0[3:])
    T = t[-1]
    start, end = pl.opening_window(tuck_pose, land, tuck.u_tucked * T, T, T)
    assert end == pytest.approx(T * (1 - land.hold))
    fine = np.linspace(0.0, T, 4001)
    f = pt.tuck_flight(q0, qd0, tuck, fine, BODY, depth=depth, landing=land)
    opening = (fine >= start) & (fine <= end)
    rates = f.qdot[opening, 3:]
    lo, hi = land.rate_lo, land.rate_hi
    assert np.all(rates >= lo - 1e-9) and np.all(rates <= hi + 1e-9)  # within the bounds ...
    d = land.pose - tuck_pose
    bound = np.where(d > 0, hi, -lo)
    slowest = int(np.argmax(np.abs(d) / bound))
    assert np.abs(rates[:, slowest]).max() == pytest.approx(bound[slowest], rel=1e-4)  # ... at one
    with pytest.raises(ValueError, match="hold"):  # an opening that would end before the tuck
        pl.opening_window(tuck_pose, land, 0.95 * T, T, T)


def test_the_mat_is_where_a_straight_upright_body_puts_its_ankles():
    # arms overhead and every joint straight: one vertical line, the ankles at its bottom; the
    # CM's height above them, segment by segment (each segment's CM from its wrist-side end)
    straight = np.zeros(4)
    below = np.cumsum(BODY.length[::-1])[::-1] - BODY.length  # length beyond each segment
    above_ankle = np.sum(BODY.mass * (below + BODY.length - BODY.com)) / BODY.mass.sum()
    mat = pl.mat_ankle_height(straight, Y_LAND, BODY)
    assert mat == pytest.approx(Y_LAND - above_ankle, abs=1e-12)
    # another landing height moves the mat by as much; bent arms lower the CM, raising the mat
    assert pl.mat_ankle_height(straight, Y_LAND + 0.1, BODY) == pytest.approx(mat + 0.1)
    assert pl.mat_ankle_height(np.r_[ARMS, 0, 0], Y_LAND, BODY) > mat


def test_an_upright_stretched_landing_has_its_feet_at_the_mat(setting):
    q0, qd0, t, tuck, land = setting
    sol = pt.tuck_for_somersaults(q0, qd0, tuck, t, BODY, turns=1.5, landing=land)
    assert sol.upright and sol.flight.turns == pytest.approx(sol.target_turns, abs=1e-5)
    mat = pl.mat_ankle_height(land.pose, Y_LAND, BODY)
    m = pl.landing_measures(sol.flight, BODY, mat_height=mat)
    assert m.stretched and m.at_mat and abs(m.ankle_above_mat) < 1e-3
    assert m.hip_flexion_deg == 0.0 and m.knee_flexion_deg == 0.0
    assert m.trunk_deg == pytest.approx(sol.flight.landing_trunk_deg)
    ankle = q_to_joints(sol.flight.q[-1:], BODY)[0, 5, 1]
    assert m.ankle_above_mat == pytest.approx(ankle - mat, abs=1e-12)
    # the opening starts inside its window, after the deepest hip flexion
    T = t[-1]
    tuck_pose = q0[3:] + sol.depth * (tuck.tuck_pose - q0[3:])
    start, end = pl.opening_window(tuck_pose, land, tuck.u_tucked * T, T, T)
    assert start <= m.open_time <= end
    assert start <= m.stretched_time <= end + t[1]
    i = int(np.argmin(np.abs(sol.flight.t - m.open_time)))
    assert m.open_cm_height == pytest.approx(sol.flight.cm[i, 1])


def test_a_bent_landing_is_neither_stretched_nor_at_the_mat(setting):
    q0, qd0, t, _, land = setting
    bent = np.array([-0.8, 2.2, 1.5, -1.3])  # a landing in a pike, hips and knees flexed
    T = t[-1]
    prof = pf.tuck_profile(t, (0.0, 0.3 * T), (0.6 * T, T), TUCK, OPEN, landing_pose=bent)
    tuck = pt.tuck_from_trial(pf.exact_flight(q0, qd0, prof, t, BODY).q, BODY)
    sol = pt.tuck_for_somersaults(q0, qd0, tuck, t, BODY, turns=1.5)  # opens to the trial's
    mat = pl.mat_ankle_height(land.pose, Y_LAND, BODY)
    m = pl.landing_measures(sol.flight, BODY, mat_height=mat)
    assert m.hip_flexion_deg == pytest.approx(np.degrees(bent[2]), abs=1e-6)
    assert m.knee_flexion_deg == pytest.approx(-np.degrees(bent[3]), abs=1e-6)
    assert not m.stretched and np.isnan(m.stretched_time)  # never stretched before landing
    assert m.ankle_above_mat > 0.2 and not m.at_mat  # a piked body lands with its feet high
