"""Tests of vaultlib.optimize.starts and of the thesis's Complex run (reproduce_thesis)."""

import dataclasses
import inspect

import numpy as np
import pytest

from vaultlib import thesis
from vaultlib.complex import minimize_complex
from vaultlib.optimize import implicit, reproduce_thesis, ritz, scaled_problem, starts
from vaultlib.optimize import objective as ob
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.local import solve_local
from vaultlib.optimize.multistart import multistart
from vaultlib.optimize.problem import fd_gradient
from vaultlib.optimize.starts import Scaling, StartPoint, feasible_start, project, spread_starts

BOUNDS = ProblemBounds.thesis()


@pytest.mark.parametrize("t_c", np.linspace(0.17, 0.22, 6))
def test_lp_start_is_interior_and_feasible(t_c):
    s = feasible_start(t_c)
    assert s.margin > 0
    assert implicit.violations(s.x) == []
    assert np.all(implicit.implicit_constraints(s.x) > 0)
    z = Scaling.from_bounds(BOUNDS).to_z(s.x)[:-1]
    assert np.all((z > 0) & (z < 1))
    assert s.x[-1] == t_c


@pytest.mark.parametrize("t_c", [0.1, 0.25, float("nan")])
def test_tc_outside_range_raises(t_c):
    with pytest.raises(ValueError, match="t_c"):
        feasible_start(t_c)


def test_infeasible_bounds_raise_listing_violations():
    lo, hi = BOUNDS.lower.copy(), BOUNDS.upper.copy()
    lo[0, 2] = hi[0, 2] = BOUNDS.coef_upper[2, 0] + 1.0  # x3 forced out of its coefficient box
    hi[0, 2] += 0.01
    with pytest.raises(ValueError, match="infeasible bounds.*position x3"):
        feasible_start(0.2, dataclasses.replace(BOUNDS, lower=lo, upper=hi))
    crossed = dataclasses.replace(BOUNDS, lower=BOUNDS.upper, upper=BOUNDS.lower)
    with pytest.raises(ValueError, match="min .* > max"):
        feasible_start(0.2, crossed)


def test_projection_restores_feasibility_without_moving_tc():
    x = feasible_start(0.19).x.copy()
    x[6 * 2 + 1] = BOUNDS.coef_upper[2, 1] + 3.0  # x3 a1 outside its box
    assert implicit.violations(x)
    y = project(x)
    assert implicit.violations(y) == []
    assert y[-1] == x[-1]


def test_start_violating_constraints_raises():
    x = feasible_start(0.2).x.copy()
    x[0] = BOUNDS.coef_upper[0, 0] + 1.0
    bad = StartPoint(x, 0.0, "user")
    with pytest.raises(ValueError, match="start violates.*x1 a0"):
        reproduce_thesis(start=bad, maxiter=5)


def test_bad_options_raise():
    with pytest.raises(ValueError, match="formulation"):
        reproduce_thesis("exact", maxiter=1)
    with pytest.raises(ValueError, match="objective"):
        reproduce_thesis(objective="reward", maxiter=1)
    with pytest.raises(ValueError, match="initial must be one of"):
        reproduce_thesis(initial="uniform", maxiter=1)
    with pytest.raises(ValueError, match="method"):
        multistart("physical", method="nelder-mead", starts=1)


@pytest.fixture(scope="module")
def short_run():
    return reproduce_thesis("physical", seed=1, maxiter=300)


def test_short_reproduction_improves_and_stays_feasible(short_run):
    r = short_run
    assert implicit.violations(r.x) == []
    j0 = ob.objective(r.start.x, formulation="physical")
    assert r.j_full < j0
    assert len(r.runs) == 3
    # each run starts from the best of the previous: best values never increase
    assert np.all(np.diff(r.history["fun"].to_numpy()) <= 0)
    assert list(r.table.index) == list(thesis.table("IV.7").index)
    assert r.j_full == pytest.approx(ob.objective(r.x, formulation="physical"))
    assert r.coefs.shape == (7, 6) and r.t_c == r.x[-1]


@pytest.fixture(scope="module")
def short_box_run():
    return reproduce_thesis("physical", seed=1, maxiter=300, initial="box")


def test_spread_complex_stays_wide_box_collapses(short_run, short_box_run):
    # Box's generation retracts nearly every draw towards the start; the spread complex is
    # drawn inside the feasible set. After 300 iterations of run 1 (of 86 vertices) the
    # complexes still differ by two orders of magnitude in scaled spread (seen ~0.2 against
    # ~1e-3); a factor 10 fails if either generation changes character.
    wide = short_run.runs[0].vertices.std(axis=0).mean()  # scaled variables, as searched
    narrow = short_box_run.runs[0].vertices.std(axis=0).mean()
    assert wide > 10 * narrow
    for r in (short_run, short_box_run):
        assert implicit.violations(r.x) == []
        assert r.runs[0].vertices.shape == (2 * ritz.N_VARS, ritz.N_VARS)
        assert r.j_full < ob.objective(r.start.x, formulation="physical")


def test_reproduction_is_deterministic(short_run):
    starts._spread_memo.clear()  # recompute the initial complexes too
    again = reproduce_thesis("physical", seed=1, maxiter=300)
    np.testing.assert_array_equal(again.x, short_run.x)
    # run i uses child i of SeedSequence(seed), so one run of seed 2 compares with run 1
    other = reproduce_thesis("physical", seed=2, maxiter=300, runs=1)
    assert not np.array_equal(other.runs[0].x, short_run.runs[0].x)


def test_fd_gradient_matches_quadratic():
    a = np.arange(1.0, 5.0)

    def f(z):
        return (np.atleast_2d(z) ** 2) @ a

    z = np.array([0.1, -0.3, 0.7, 0.2])
    np.testing.assert_allclose(fd_gradient(f, z), 2 * a * z, rtol=1e-6)


def test_reported_optimum_is_the_best_of_its_runs(short_run):
    # each of the three runs keeps its best vertex and starts the next: the result must be
    # the best value any run reached (a wrong pick, e.g. of the last vertex, fails here)
    best_of_runs = min(r.fun for r in short_run.runs)
    assert short_run.j_full <= best_of_runs + 1e-3 * max(abs(best_of_runs), 1.0)
    assert short_run.j_full == pytest.approx(short_run.runs[-1].fun, rel=1e-12)


@pytest.mark.parametrize(
    ("function", "options"),
    [
        (reproduce_thesis, ("seed", "progress")),
        (multistart, ("objective", "starts", "seed", "jobs")),
        (solve_local, ("method", "maxiter")),
        (fd_gradient, ("h",)),
        (minimize_complex, ("seed",)),
    ],
)
def test_options_are_keyword_only(function, options):
    params = inspect.signature(function).parameters
    assert all(params[o].kind is inspect.Parameter.KEYWORD_ONLY for o in options)


def test_one_point_takes_the_single_point_path():
    # the Complex evaluates one point a step as a batch (1, 43): it goes to the objective's
    # single-point path (43,); larger batches go to the population path unchanged
    fun, _, sc = scaled_problem(BOUNDS, formulation="physical", objective="full")
    z = sc.to_z(spread_starts(3, seed=5))
    one = fun(z[:1])
    assert isinstance(one, np.ndarray) and one.shape == (1,) and one.dtype == float
    assert one[0] == fun(z[0])
    x = sc.to_x(z)  # larger batches: the population path itself
    np.testing.assert_array_equal(fun(z), ob.objective(x, formulation="physical", which="full"))
