"""The synthetic truth's somersaults as the book shows them (vaultlib.synthetic.check): counted
on the trunk the way the postflight counts them, with the forearm and the whole body beside."""

from pathlib import Path

import numpy as np
import pytest

from vaultlib import assessment, film, thesis
from vaultlib import postflight as pf
from vaultlib.constants import HIP_HEIGHT_REQUIRED
from vaultlib.segments import thesis_body
from vaultlib.synthetic import TRIALS, check, load_truth
from vaultlib.synthetic.build import HAND_LENGTH, SOMERSAULTS, pushoff_plan, targets
from vaultlib.synthetic.check import postflight, somersault_report
from vaultlib.synthetic.pushoff import TOLERANCE

DATA = Path(__file__).resolve().parents[2] / "data" / "trials"


@pytest.fixture(scope="module")
def report():
    return somersault_report(DATA)


def test_report_counts_like_the_postflight(report):
    assert list(report.index) == list(TRIALS)
    for name in TRIALS:
        t, q, qd = postflight(load_truth(name, DATA))
        assert report.loc[name, "trunk"] == pf.trunk_turns(q)
        assert report.loc[name, "forearm (x3)"] == pf.forearm_turns(q)
        assert report.loc[name, "landing trunk (deg)"] == pf.trunk_from_upright_deg(q[-1])
        assert len(t) == len(q) == len(qd) and t[0] < t[-1]


def test_trunk_turns_the_vault_and_the_forearm_over_counts(report):
    # the builder aims the trunk at SOMERSAULTS; trial 2's full tuck falls short (1.49)
    assert (report["trunk"] <= SOMERSAULTS + 1e-6).all()
    assert (report["trunk"] > SOMERSAULTS - 0.02).all()
    assert (report["forearm (x3)"] > report["trunk"] + 0.1).all()  # arms swing forward
    assert ((report["trunk"] - report["whole body"]).abs() < 0.1).all()  # shape term only
    assert (report["landing trunk (deg)"].abs() <= pf.UPRIGHT_TOL_DEG).all()


def test_the_thesis_fits_of_the_reconstruction_against_tables_iv4_and_iv5():
    from vaultlib import smoothing
    from vaultlib.optimize import ritz
    from vaultlib.optimize.implicit import ProblemBounds, implicit_constraints

    fits = check.pushoff_fits()
    assert list(fits) == list(TRIALS)
    b = ProblemBounds.thesis()

    truths = film.load_truths()
    for name, x in fits.items():
        truth = truths[name]
        # a quintic fitted to the contact: close to the true coordinates over it
        coefs, t_c = ritz.unpack(x)
        rows = truth.contact
        t = truth.time[rows] - truth.event_time("hand_contact")
        q_fit = ritz.evaluate(coefs, t)[0]
        q = smoothing.smooth_trial(truth, cutoff=None).q[rows]
        assert np.sqrt(np.mean((q_fit - q) ** 2)) < 0.05  # m or rad
        assert t_c == pytest.approx(truth.event_time("takeoff") - truth.event_time("hand_contact"))
        g = implicit_constraints(x, b)
        assert check.table_iv4_check().at[name, "violated"] == int((g < 0).sum())
    iv5 = check.table_iv5_check()
    outside = check.coefficients_outside(tol=TOLERANCE)
    assert iv5["outside"].sum() == outside.sum() and len(iv5) == 42
    assert (iv5["trials_min"] <= iv5["trials_max"]).all() and (iv5["departure"] >= 0).all()
    strict = check.table_iv5_check(tol=0.0)
    inside = (strict["trials_min"] >= strict["thesis_min"]) & (
        strict["trials_max"] <= strict["thesis_max"]
    )
    assert ((strict["outside"] == 0) == inside).all()
    assert strict["outside"].sum() == check.coefficients_outside().sum()
    tolerant = check.table_iv5_check(tol=0.2)
    assert (tolerant["matched"] == (tolerant["departure"] <= 0.2 + 1e-9)).all()


# Table IV.5's ranges the reconstruction misses by more than 30 % of their width, with the
# departure of each (range widths), as data/trials holds them (issue 25). Before issue 25 the
# trials lay outside IV.5 in 30, 30 and 32 of 42 coefficients and missed 41 of 42 ranges by
# more than a tenth of their width.
MISSED = {
    ("x1", "a1"): 0.641, ("x3", "a0"): 1.403, ("x3", "a1"): 0.767, ("x3", "a2"): 0.901,
    ("x3", "a3"): 0.857, ("x3", "a4"): 0.892, ("x3", "a5"): 0.980, ("x4", "a0"): 1.066,
    ("x4", "a1"): 1.050, ("x5", "a0"): 0.841, ("x5", "a1"): 1.531, ("x5", "a5"): 0.397,
    ("x6", "a0"): 0.630, ("x6", "a1"): 0.387,
}  # fmt: skip


def test_table_iv5_ranges_are_reproduced_but_the_named_ones():
    iv5 = check.table_iv5_check(DATA, tol=0.3)
    missed = iv5[~iv5["matched"]]
    assert set(missed.index) == set(MISSED)
    for key, departure in MISSED.items():
        assert missed.at[key, "departure"] == pytest.approx(departure, abs=0.005), key
    # the others: both ends within 30 % of the width, none near that line
    assert iv5.loc[iv5["matched"], "departure"].max() < 0.3 / 1.25
    # the build's own tolerance: 5 % of the width, to the solver's accuracy, for 15 of 42
    assert (check.table_iv5_check(DATA)["departure"] <= 0.051).sum() >= 14


def test_no_pose_inside_table_iv5_has_the_contact_angle_of_trials_1_and_3():
    from vaultlib import kinematics as kin
    from vaultlib.optimize.implicit import ProblemBounds

    low, high = check.contact_angle_reach()
    assert low == pytest.approx(0.2759, abs=1e-3) and high == pytest.approx(0.6505, abs=1e-3)
    # the extremes bound every pose of the box (random poses and the 32 corners)
    b = ProblemBounds.thesis()
    lo, hi = b.coef_lower[2:, 0], b.coef_upper[2:, 0]
    rng = np.random.default_rng(25)
    corners = np.array(np.meshgrid(*zip(lo, hi, strict=True), indexing="ij")).reshape(5, -1).T
    poses = np.vstack([lo + (hi - lo) * rng.random((4000, 5)), corners])
    ahc = kin.hand_cm_angle(np.column_stack([np.zeros((len(poses), 2)), poses]), thesis_body())
    assert low - 1e-9 <= ahc.min() and ahc.max() <= high + 1e-9
    assert ahc.max() > high - 0.01 and ahc.min() < low + 0.01  # and are reached, near enough
    # Table IV.1: trial 2 inside, trials 1 and 3 outside by more than 0.1 rad
    target = {n: targets(n)["AHC"] for n in TRIALS}
    assert low < target["trial2"] < high
    assert target["trial1"] > high + 0.1 and target["trial3"] > high + 0.15


def test_the_push_off_plan_holds_its_linear_constraints():
    from vaultlib import thesis
    from vaultlib.synthetic.contact import _basis, clamped_knots, fit_map
    from vaultlib.synthetic.pushoff import N_GRID, TOLERANCE

    p = pushoff_plan()
    lo, hi = thesis.coefficient_bounds()
    width = hi - lo
    imp_lo, imp_hi = thesis.implicit_bounds()
    fitted = []
    for i, name in enumerate(TRIALS):
        tc = targets(name)["THC"]
        knots = clamped_knots(tc, p.start.shape[1])
        a = (fit_map(knots, tc, 0.01) @ p.start[i]).T  # (7, 6)
        fitted.append(a)
        tol = 1e-6 * width
        assert np.all(a >= lo - TOLERANCE * width - tol) and np.all(
            a <= hi + TOLERANCE * width + tol
        )
        values = _basis(knots, np.linspace(0.0, tc, N_GRID))
        for d in range(3):
            slack = p.acceleration_excess * (imp_hi[d] - imp_lo[d]) if d == 2 else 0.0
            span = 1e-6 * (imp_hi[d] - imp_lo[d])
            v = values[d] @ p.start[i]
            assert np.all(v >= imp_lo[d] - slack - span) and np.all(v <= imp_hi[d] + slack + span)
        lower, upper = p.targets(i)
        assert np.all(a >= lower - tol) and np.all(a <= upper + tol)
    fitted = np.array(fitted)
    rows = np.arange(7)[:, None], np.arange(6)[None, :]
    at_low = fitted[p.lower_trial, rows[0], rows[1]]
    at_high = fitted[p.upper_trial, rows[0], rows[1]]
    assert np.all(np.abs(at_low - lo) <= (TOLERANCE + 1e-6) * width)
    assert np.all(np.abs(at_high - hi) <= (TOLERANCE + 1e-6) * width)
    assert (p.lower_trial != p.upper_trial).all()
    # only the shoulder (x5) needs more acceleration than Table IV.4 allows
    assert p.acceleration_excess[4] == pytest.approx(0.329, abs=0.01)
    assert np.all(np.delete(p.acceleration_excess, 4) < 1e-6)


def test_fit_map_is_the_thesis_fit_of_the_spline():
    from vaultlib.optimize import ritz
    from vaultlib.synthetic.contact import _basis, clamped_knots, fit_map

    rng = np.random.default_rng(3)
    for tc in (0.17, 0.19, 0.22):
        knots = clamped_knots(tc, 14)
        coef = rng.normal(size=(14, 7))
        t = 0.01 * np.arange(round(tc / 0.01))
        q = _basis(knots, t)[0] @ coef
        np.testing.assert_allclose(fit_map(knots, tc, 0.01) @ coef, ritz.fit(t, q).T,
                                   rtol=1e-7, atol=1e-7 * np.abs(ritz.fit(t, q)).max())  # fmt: skip


def test_the_centre_of_pressure_lies_under_the_hand_while_it_pushes():
    cop = check.cop_range(DATA)
    assert (cop["min"] > -0.002).all() and (cop["max"] < HAND_LENGTH + 0.002).all()
    assert (cop["peak_fy_bw"] > 2).all()  # the hands do push


@pytest.fixture(scope="module")
def hip_study():
    return check.hip_height_study(DATA)


def test_no_postflight_that_turns_the_vault_keeps_the_hip_below_the_cm_peak(hip_study):
    b_thesis = assessment.cm_hip_offset(*(thesis.table("IV.1").loc[v, ["trial_1", "trial_2",
                                          "trial_3"]] for v in ("HCM", "HJGD")))  # fmt: skip
    assert b_thesis == pytest.approx(0.071, abs=5e-4)
    turning = hip_study[hip_study["turns"] >= SOMERSAULTS - 0.01]
    assert set(turning.index.get_level_values("trial")) == set(TRIALS)
    assert turning["b"].max() < b_thesis - 0.02
    near = hip_study[(hip_study["b"] - b_thesis).abs() <= 0.02]
    assert len(near) and near["turns"].max() < SOMERSAULTS - 0.1
    # a deeper tuck turns more; the hip then lies farther from the CM
    for name in TRIALS:
        at_once = hip_study.xs((name, 0.0), level=("trial", "delay"))
        assert np.all(np.diff(at_once["turns"]) > 0) and np.all(np.diff(at_once["hip_cm"]) > 0)


def test_the_study_flies_the_committed_postflights_again():
    """At each trial's own tuck depth and no delay, the study's b is the truth's literal b."""
    truths = film.load_truths(DATA)
    for name in TRIALS:
        lam = load_truth(name, DATA).lam
        row = check.hip_height_study(DATA, lams=(lam,), delays=(0.0,)).loc[(name, lam, 0.0)]
        u = truths[name]
        s = assessment.smooth(u, cutoff=None)
        cm, hip = s.cm[u.postflight, 1], s.joints[u.postflight, assessment.HIP, 1]
        b = assessment.peak_cm_height(cm) - assessment.judged_hip_height(cm, hip)
        assert row["b"] == pytest.approx(b, abs=1e-5)
        assert row["turns"] == pytest.approx(pf.trunk_turns(u_q(name)), abs=1e-6)
        assert assessment.judged_hip_height(cm, hip) > HIP_HEIGHT_REQUIRED  # the judges' 2.35 m


def u_q(name):
    return postflight(load_truth(name, DATA))[1]
