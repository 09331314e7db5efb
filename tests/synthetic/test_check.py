"""The synthetic truth's somersaults as the book shows them (vaultlib.synthetic.check): counted
on the trunk the way the postflight counts them, with the forearm and the whole body beside."""

from pathlib import Path

import pytest

from vaultlib import postflight as pf
from vaultlib.synthetic import TRIALS, load_truth
from vaultlib.synthetic.build import SOMERSAULTS
from vaultlib.synthetic.check import postflight, somersault_report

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
    import numpy as np

    from vaultlib.optimize import ritz
    from vaultlib.optimize.implicit import ProblemBounds, implicit_constraints
    from vaultlib.synthetic import check

    fits = check.pushoff_fits()
    assert list(fits) == list(TRIALS)
    b = ProblemBounds.thesis()
    from vaultlib import film, smoothing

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
    outside = check.coefficients_outside()
    assert iv5["outside"].sum() == outside.sum() and len(iv5) == 42
    assert (iv5["trials_min"] <= iv5["trials_max"]).all() and (iv5["departure"] >= 0).all()
    inside = (iv5["trials_min"] >= iv5["thesis_min"]) & (iv5["trials_max"] <= iv5["thesis_max"])
    assert ((iv5["outside"] == 0) == inside).all()
    # the reconstruction as generated (issue 25): most of the shapes lie outside Table IV.5
    assert outside.to_dict() == {"trial1": 30, "trial2": 30, "trial3": 32}
