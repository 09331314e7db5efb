"""The headline's like-for-like flights (vaultlib.views.optimum.like_for_like, issue 26): both
flights measured from take-off down to the same CM height, the higher of their two ends."""

from types import SimpleNamespace

import pandas as pd
import pytest

from vaultlib import assessment, deterministic, film
from vaultlib.views import optimum


def _result(end_height, *, y0=2.40, vx=4.0, vy=3.5):
    table = pd.Series({"HCMTO": y0, "VVTO": vy, "HVTO": vx})
    return SimpleNamespace(table=table, problem=SimpleNamespace(
        inputs=SimpleNamespace(landing_cm_height=end_height)))  # fmt: skip


@pytest.fixture(scope="module")
def trial():
    truth = film.load_truths()["trial2"]
    return truth, assessment.smooth(truth, cutoff=None)


@pytest.mark.parametrize("end_opt", [1.184, 2.0])
def test_both_flights_are_measured_to_the_higher_end(trial, end_opt):
    truth, s = trial
    end_ref = float(s.cm[truth.events["landing"], 1])
    result = _result(end_opt)
    same = optimum.like_for_like(truth, s, result)
    assert same["height"] == max(end_ref, end_opt)
    assert optimum.comparison_height(truth, s, result.problem) == same["height"]
    assert (same["end_ref"], same["end_opt"]) == (end_ref, end_opt)
    t_ref, d_ref = assessment.flight_to_height(truth, s, same["height"])
    assert (same["TPSF_ref"], same["DPSF_ref"]) == (t_ref, d_ref)
    t_opt = float(deterministic.flight_time(2.40, 3.5, same["height"]))
    assert same["TPSF_opt"] == pytest.approx(t_opt) and same["DPSF_opt"] == pytest.approx(4 * t_opt)
    # the film's own end: its TPSF and DPSF are the assessment's, to the interpolation
    if same["height"] == end_ref:
        values = assessment.assess(truth, cutoff=None)
        assert same["TPSF_ref"] == pytest.approx(values["TPSF"], abs=1e-9)
        assert same["DPSF_ref"] == pytest.approx(values["DPSF"], abs=1e-6)
