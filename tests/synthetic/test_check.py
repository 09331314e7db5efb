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
