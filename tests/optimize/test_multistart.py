"""The multistart search, its local solver and the equal-terms solver comparison."""

import numpy as np
import pandas as pd
import pytest

from vaultlib import thesis
from vaultlib.optimize import implicit, multistart
from vaultlib.optimize import objective as ob
from vaultlib.optimize.compare import compare_solvers
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.local import smooth_problem, solve_local
from vaultlib.optimize.multistart import reach_tolerance, search_from
from vaultlib.optimize.starts import spread_starts

BOUNDS = ProblemBounds.thesis()
COLUMNS = ["t_c0", "J0", "J", "J_full", "penalties", "t_c", "status", "nit", "nfev", "wall_s",
           "cpu_s"]  # fmt: skip


@pytest.fixture(scope="module")
def search():
    return multistart("physical", starts=3, seed=0)


def test_runs_table_and_best(search):
    runs = search.runs
    assert isinstance(runs, pd.DataFrame) and len(runs) == 3
    assert set(COLUMNS + ["reached"]) <= set(runs.columns)
    assert runs["status"].map(type).eq(str).all() and (runs["nfev"] > 0).all()
    # every run ends on a point that meets every bound, no worse than where it started
    for x in search.points:
        assert implicit.violations(x, BOUNDS) == []
    assert (runs["J"] <= runs["J0"]).all()
    # the values are eq 34 at the points reported
    np.testing.assert_allclose(runs["J"], ob.objective(search.points, formulation="physical"))
    assert search.best.j_full == pytest.approx(runs["J"].min(), rel=1e-12)
    assert list(search.best.table.index) == list(thesis.table("IV.7").index)
    assert search.n_reached == int(runs["reached"].sum()) >= 1


def test_best_is_no_worse_than_any_of_its_runs(search):
    # the done-when test of issue 12: the multistart's best J may not be worse than the best
    # of its own runs by more than 0.1 %, nor than its starts
    best_run = float(search.runs["J"].min())
    assert search.best.j_full <= best_run + reach_tolerance(best_run)
    assert search.best.j_full < float(search.runs["J0"].min())
    reached = search.runs["J"] <= search.best.j_full + reach_tolerance(search.best.j_full)
    np.testing.assert_array_equal(reached, search.runs["reached"])


def test_result_does_not_depend_on_jobs():
    one = multistart("as_printed", starts=2, seed=3, maxiter=15, jobs=1)
    two = multistart("as_printed", starts=2, seed=3, maxiter=15, jobs=2)
    np.testing.assert_array_equal(one.points, two.points)
    np.testing.assert_array_equal(one.runs["J"], two.runs["J"])
    assert list(one.runs["status"]) == list(two.runs["status"])


def test_spread_starts_cover_tc_and_own_their_seeds():
    x = spread_starts(5, seed=11)
    lo, hi = BOUNDS.t_c
    slices = np.floor((x[:, -1] - lo) / (hi - lo) * 5)
    np.testing.assert_array_equal(slices, np.arange(5))  # one start in each fifth of the range
    assert all(implicit.violations(p, BOUNDS) == [] for p in x)
    np.testing.assert_array_equal(spread_starts(5, seed=11), x)
    assert not np.array_equal(spread_starts(5, seed=12), x)
    with pytest.raises(ValueError, match="n: must be a positive integer"):
        spread_starts(0)


def test_penalties_only_reach_zero():
    # the thesis's reported 0.0999 is not a minimum of its penalty sum: local searches from
    # spread starts drive it to zero (REPRODUCTION-NOTES §9)
    r = multistart("physical", objective="penalties", starts=3, seed=0)
    assert r.best.j_penalties < 1e-3 < 0.0999
    assert r.runs["J"].min() == pytest.approx(r.best.j_penalties)


def test_local_search_refuses_an_infeasible_start_and_bad_options():
    p = smooth_problem(BOUNDS, formulation="physical", objective="full")
    z = p.scaling.to_z(spread_starts(1, seed=0)[0])
    bad = z.copy()
    bad[:-1] = 1.0  # every coefficient at the top of its box: far outside Table IV.4
    assert p.constraints(bad).min() < 0
    with pytest.raises(ValueError, match="z0: the start violates"):
        solve_local(p, bad)
    with pytest.raises(ValueError, match="method must be one of"):
        solve_local(p, z, method="nelder-mead")
    with pytest.raises(ValueError, match="objective must be one of"):
        smooth_problem(BOUNDS, formulation="physical", objective="reward")
    with pytest.raises(ValueError, match="jobs"):
        multistart("physical", starts=1, jobs=0)


def test_trust_constr_stops_at_its_evaluation_budget():
    p = smooth_problem(BOUNDS, formulation="physical", objective="full")
    z = p.scaling.to_z(spread_starts(1, seed=0)[0])
    run = solve_local(p, z, method="trust-constr", maxiter=50, maxfev=2000)
    assert run.status in ("evaluation limit", "iteration limit", "converged")
    assert run.nfev < 2000 + 3 * 87  # a stage stops at the first iteration past the budget
    assert run.fun <= p.value(z)
    assert implicit.violations(p.point(run.z), BOUNDS) == []


def test_compare_solvers_on_equal_terms():
    ref = multistart("physical", starts=5, seed=1, maxiter=10)
    c = compare_solvers(ref, trust_starts=1, trust_maxiter=3)
    t = c.table
    assert len(t) == 4 and c.budget == int(ref.runs["nfev"].sum())
    assert list(t["J"]) == sorted(t["J"])  # ranked
    assert t["feasible"].all()
    de, cx = t.loc["differential evolution"], t.loc["Complex"]
    assert de["evaluations"] <= c.budget + len(ref.starts)
    assert cx["evaluations"] <= c.budget + 45  # the last iteration may retract 40 times
    # every solver keeps the best point it was given: none ends worse than its best start
    others = t.drop(index="trust-constr from 1 starts")
    assert (others["J"] <= ref.runs["J0"].min() + 1e-9).all()
    assert t.loc["trust-constr from 1 starts", "J"] <= ref.runs["J0"].iloc[0]
    np.testing.assert_array_equal(c.starts, ref.starts)
    assert len(ref.starts) <= c.de_feasible <= de["evaluations"]  # the starts are feasible
    with pytest.raises(ValueError, match="at least 5 starts"):
        compare_solvers(search_from(ref.starts[:2], ref.problem, maxiter=2))


@pytest.mark.parametrize("objective", ["full", "penalties"])
@pytest.mark.parametrize("formulation", ["physical", "as_printed"])
def test_one_point_in_floats_equals_its_batch_of_one(formulation, objective):
    # the local searches evaluate single points in plain floats, where they used a batch of
    # one before: the two must give the same numbers, bit for bit, or the searches' paths
    # (and the chapters' numbers) would change with the speed-up
    p = smooth_problem(BOUNDS, formulation=formulation, objective=objective)
    z = p.scaling.to_z(spread_starts(16, BOUNDS, seed=3))
    z = np.vstack([z, np.clip(z + np.random.default_rng(3).normal(0, 0.05, z.shape), 0, 1)])
    for k, zk in enumerate(z):
        r, ex = p.reward_and_excess(zk)
        rows_r, rows_ex = p.reward_and_excess(zk[None])
        assert np.ndim(r) == 0 and ex.shape == (8,)
        assert r == rows_r[0] and np.array_equal(ex, rows_ex[0]), k
