"""Tests of vaultlib.optimize.starts.spread_complex (the other starts are tested in
test_optimize.py)."""

import dataclasses

import numpy as np
import pytest

from vaultlib.complex import minimize_complex
from vaultlib.optimize import implicit, ritz, scaled_problem, starts
from vaultlib.optimize.implicit import ProblemBounds
from vaultlib.optimize.starts import Scaling, feasible_start, spread_complex

BOUNDS = ProblemBounds.thesis()
K = 2 * ritz.N_VARS  # the Complex's k = 2n = 86


@pytest.fixture(scope="module")
def spread():
    return spread_complex(K, seed=0)


def test_every_point_strictly_feasible(spread):
    assert spread.shape == (K, ritz.N_VARS)
    assert all(implicit.violations(x) == [] for x in spread)
    assert np.all(implicit.implicit_constraints(spread) > 0)  # strictly inside (margin kept)
    z = Scaling.from_bounds(BOUNDS).to_z(spread)
    assert np.all((z[:, :-1] > 0) & (z[:, :-1] < 1))
    lo, hi = BOUNDS.t_c
    assert np.all((spread[:, -1] >= lo) & (spread[:, -1] <= hi))


def test_wider_than_box_retracted_complex(spread):
    # Box's generation from the LP start: uniform draws retracted towards the accepted
    # centroid. Compare the spread (per-coordinate std in scaled variables, averaged).
    fun, cons, sc = scaled_problem(BOUNDS, formulation="physical", objective="full")
    z0 = np.clip(sc.to_z(feasible_start(BOUNDS.t_c[1]).x), 0, 1)
    box = minimize_complex(fun, [(0, 1)] * ritz.N_VARS, cons, x0=z0, seed=0, maxiter=0,
                           vectorized=True).vertices  # fmt: skip
    ours = sc.to_z(spread)
    # seen 0.27 against 0.0006: a factor 10 fails only if the spread collapses too
    assert ours.std(axis=0).mean() > 10 * box.std(axis=0).mean()
    assert ours[:, -1].std() > 0.2  # t_c drawn over its range (uniform: std 0.29 of range)


def fresh_spread(k, **kwargs):
    """spread_complex computed afresh (its memory of earlier calls emptied first)."""
    starts._spread_memo.clear()
    return spread_complex(k, **kwargs)


def test_deterministic_and_seed_dependent(spread):
    np.testing.assert_array_equal(fresh_spread(5, seed=0), spread[:5])
    np.testing.assert_array_equal(
        fresh_spread(5, seed=np.random.default_rng(0)), fresh_spread(5, seed=0)
    )
    assert not np.array_equal(fresh_spread(5, seed=1), spread[:5])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"k": 0}, "k: must be"), ({"k": 2.5}, "k: must be"), ({"max_weight": 1.0}, "max_weight")],
)
def test_bad_input_raises(kwargs, match):
    with pytest.raises(ValueError, match=match):
        spread_complex(**{"k": 3, "seed": 0, **kwargs})


def test_a_remembered_call_is_the_fresh_computation():
    # the same call again is answered from memory: the same points, a copy, and the
    # generator advanced exactly as by the computation (so later draws do not change)
    starts._spread_memo.clear()
    fresh_rng = np.random.default_rng(7)
    fresh = spread_complex(4, seed=fresh_rng)
    after_fresh = fresh_rng.uniform(size=3)
    assert len(starts._spread_memo) == 1
    again_rng = np.random.default_rng(7)
    again = spread_complex(4, seed=again_rng)
    np.testing.assert_array_equal(again, fresh)
    np.testing.assert_array_equal(again_rng.uniform(size=3), after_fresh)
    again[:] = 0.0  # the caller's copy: the memory keeps its points
    np.testing.assert_array_equal(spread_complex(4, seed=7), fresh)
    starts._spread_memo.clear()  # and recomputing gives the same points
    np.testing.assert_array_equal(spread_complex(4, seed=7), fresh)
    other = dataclasses.replace(BOUNDS, t_c=(BOUNDS.t_c[0], BOUNDS.t_c[1] - 0.01))
    assert not np.array_equal(spread_complex(4, other, seed=7), fresh)  # bounds are the key
    for _ in range(starts.SPREAD_MEMO + 2):
        spread_complex(1, seed=np.random.default_rng(len(starts._spread_memo) + 100))
    assert len(starts._spread_memo) <= starts.SPREAD_MEMO
