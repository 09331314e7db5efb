"""vaultlib.optimize.stored: the book's point of the flat optimal set, stored and checked."""

import json
from dataclasses import replace

import numpy as np
import pytest

from vaultlib.optimize import limits, multistart, stored
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.local import smooth_problem
from vaultlib.optimize.objective import FORMULATIONS, evaluate


@pytest.fixture(scope="module")
def small():
    """A short search of the thesis's problem: far from the optimum's J."""
    return multistart("physical", starts=2, maxiter=5)


@pytest.mark.parametrize("formulation", FORMULATIONS)
def test_the_stored_point_is_an_optimum_of_this_code(formulation):
    record = json.loads(stored.store_path(formulation).read_text())
    x = np.array(record["x"])
    assert record["formulation"] == formulation and x.shape == (43,)
    p = smooth_problem(ProblemBounds.thesis(), formulation=formulation, objective="full")
    z = p.scaling.to_z(x)
    assert p.constraints(z).min() >= 0.0  # every bound met
    j = float(evaluate(x, formulation=formulation).j)
    assert j == pytest.approx(record["j"], rel=1e-9, abs=0)  # eq 34 as stored
    assert j < -2.38  # the best value of chapter 4's search, not a start's
    # no local search from it gains POLISH_TOL: it is its own polish, on any machine
    best = limits.solve_local(p, z, maxiter=limits.MAXITER)
    assert j - best.fun < limits.POLISH_TOL


def test_written_then_read_back_to_the_same_bits(small, tmp_path):
    path = stored.write(small, folder=tmp_path)
    assert path == tmp_path / "physical.json"
    p, z = limits.polished_point(small)
    got = stored.stored_optimum(replace(small, best=replace(small.best, j_full=float(p.value(z)))),
                                folder=tmp_path)  # fmt: skip
    np.testing.assert_array_equal(got.best.x, p.point(z))
    assert got.best.method == "stored optimum"
    assert got.runs is small.runs and got.points is small.points  # the search's own runs


def test_a_search_that_disagrees_fails_naming_the_file_and_the_command(small):
    with pytest.raises(ValueError, match=r"physical\.json.*this build's best J.*make optimum"):
        stored.stored_optimum(small)


def test_only_the_thesis_problem_is_stored(small, tmp_path):
    b = ProblemBounds.thesis()
    other = replace(b, t_c=(b.t_c[0], b.t_c[1] + 0.01))
    search = replace(small, problem=replace(small.problem, bounds=other))
    with pytest.raises(ValueError, match="thesis's problem"):
        stored.stored_optimum(search)
    with pytest.raises(ValueError, match="thesis's problem"):
        stored.write(search, folder=tmp_path)
    penalties = replace(small, problem=replace(small.problem, objective="penalties"))
    with pytest.raises(ValueError, match="thesis's problem"):
        stored.stored_optimum(penalties)


def _bad(tmp_path, record):
    (tmp_path / "physical.json").write_text(record if isinstance(record, str) else
                                            json.dumps(record))  # fmt: skip


def test_bad_files_fail_naming_the_file(small, tmp_path):
    with pytest.raises(FileNotFoundError, match=r"physical\.json: no stored optimum.*make optimum"):
        stored.stored_optimum(small, folder=tmp_path)
    good = json.loads(stored.store_path("physical").read_text())
    for record, match in (
        ("{not json", "not a stored optimum"),
        ({"x": good["x"]}, "not a stored optimum"),  # no J
        ({**good, "x": good["x"][:42]}, "43 finite numbers"),
        ({**good, "x": good["x"][:42] + [float("nan")]}, "43 finite numbers"),
    ):
        _bad(tmp_path, record)
        with pytest.raises(ValueError, match=rf"physical\.json.*{match}"):
            stored.stored_optimum(small, folder=tmp_path)
    x = list(good["x"])
    x[-1] = ProblemBounds.thesis().t_c[1] + 0.05  # a contact time beyond its range
    _bad(tmp_path, {**good, "x": x})
    with pytest.raises(ValueError, match=r"physical\.json: the stored point violates"):
        stored.stored_optimum(small, folder=tmp_path)
