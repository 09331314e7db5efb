"""vaultlib.optimize.PushoffProblem: one problem, carried by every result, never the thesis's
by default."""

import importlib
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from vaultlib import film, optimize, squad
from vaultlib.optimize import PushoffProblem, limits
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.pushoff import as_problem

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from own_data_sets import MASS, other_gymnast_trial  # noqa: E402


@pytest.fixture(scope="module")
def lena():
    """Two trials of another gymnast (57.5 kg, shorter segments, 120 fps, no truth)."""
    return [other_gymnast_trial("trial1", "lena_first", seed=1),
            other_gymnast_trial("trial3", "lena_second", seed=2)]  # fmt: skip


@pytest.fixture(scope="module")
def own(lena):
    return PushoffProblem.from_trials(lena)


@pytest.fixture(scope="module")
def search(own):
    return optimize.multistart(own, starts=2, maxiter=10)


def test_the_thesis_problem_is_the_thesis_tables_and_body():
    p = PushoffProblem.thesis(formulation="as_printed")
    assert p.is_thesis and p.formulation == "as_printed" and p.objective == "full"
    assert p.body.total_mass == pytest.approx(68.92, abs=0.01)
    assert "Tables IV.4-IV.6" in p.source
    assert as_problem("physical").is_thesis  # a reading alone: the thesis's problem


def test_from_trials_is_that_gymnasts_problem(own, lena):
    assert not own.is_thesis
    assert own.body.total_mass == pytest.approx(MASS)
    assert own.body.total_mass == film.body_for(lena[0]).total_mass
    assert own.individual.best_trial in own.source and "lena_first" in own.source
    thesis = ProblemBounds.thesis()
    assert not np.array_equal(own.bounds.upper, thesis.upper)  # not the thesis's IV.4


def test_every_result_carries_its_problem_through_the_limits(own, search):
    assert search.problem is own and search.best.problem is own
    assert not search.problem.is_thesis
    # the limits analyse the problem the result solved: its bounds, not the thesis's
    p, z = limits.polished_point(search)
    assert p.bounds is own.bounds and p.body is own.body and p.inputs is own.inputs
    p2, _ = limits._problem(search.best)
    np.testing.assert_array_equal(p2.bounds.upper, own.bounds.upper)
    assert p2.body.total_mass == pytest.approx(MASS)
    table = optimize.limiting_constraints(search.best, top=2, verify=False)
    targets = " ".join(table["target"].astype(str))
    assert len(table) >= 1 and targets  # rows named from the gymnast's own bounds


def test_the_complex_takes_a_problem_too(own):
    r = optimize.reproduce_thesis(own, seed=0, runs=1, maxiter=3)
    assert r.problem is own and r.table is not None


def test_the_squad_optimizes_each_gymnast_on_its_own_problem(tmp_path, lena, monkeypatch):
    for t in lena:
        film.save_trial(t, tmp_path)
    seen = []
    ms_module = importlib.import_module("vaultlib.optimize.multistart")  # (the package's
    # attribute of that name is the function)

    original = ms_module.multistart

    def spy(problem, **kwargs):
        seen.append(problem)
        return original(problem, **kwargs)

    monkeypatch.setattr(ms_module, "multistart", spy)
    row = squad.optimize_gymnast("lena", sorted(tmp_path.glob("*.json")), seed=0, starts=2,
                                 maxiter=5, limits=1)  # fmt: skip
    assert row["status"] == "ok", row["status"]
    (problem,) = seen
    assert isinstance(problem, PushoffProblem) and not problem.is_thesis
    assert problem.body.total_mass == pytest.approx(MASS)


def test_a_problem_with_bounds_beside_it_is_an_error(own):
    with pytest.raises(ValueError, match="beside a PushoffProblem"):
        optimize.multistart(own, starts=1, bounds=ProblemBounds.thesis())
    with pytest.raises(ValueError, match="objective"):
        replace(own, objective="reward")
    with pytest.raises(TypeError, match="body"):
        replace(own, body=None)


def test_the_simulation_starts_from_the_results_own_problem(search, own):
    from vaultlib.views import optimum

    start = optimum.takeoff(search.best)
    assert start.body is own.body and start.landing_cm_height == own.inputs.landing_cm_height
    thesis = optimize.PushoffProblem.thesis()
    assert start.landing_cm_height != thesis.inputs.landing_cm_height  # the gymnast's own
    # the take-off's CM is the polynomials' in this body, its velocity Table IV.7's
    np.testing.assert_allclose(start.cm[1], search.best.table["HCMTO"], atol=1e-9)
    assert start.velocity == (search.best.table["HVTO"], search.best.table["VVTO"])
