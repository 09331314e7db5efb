"""Tests of vaultlib.complex: Box's Complex method on its published test problems."""

import numpy as np
import pytest

from vaultlib.complex import minimize_complex

SQRT3 = np.sqrt(3.0)
SEEDS = range(5)


# Box (1965), problem 1: maximize [9 - (x1 - 3)^2] x2^3 / (27 sqrt 3) subject to x1 >= 0,
# 0 <= x2 <= x1 / sqrt 3, 0 <= x1 + sqrt 3 x2 <= 6; optimum 1 at (3, sqrt 3). Posed as in the
# test run of Alg. 454: explicit 0 <= x1, x2 <= 100, two implicit variables x1/sqrt3 - x2 and
# x1 + sqrt3 x2, start (1, 0.5). Written with x[..., j] so one function serves both modes.
def box_f(x):
    x = np.asarray(x)
    x1, x2 = x[..., 0], x[..., 1]
    return -(9.0 - (x1 - 3.0) ** 2) * x2 * x2 * x2 / (27.0 * SQRT3)


def box_g(x):
    x = np.asarray(x)
    x1, x2 = x[..., 0], x[..., 1]
    return np.stack([x1 / SQRT3 - x2, x1 + SQRT3 * x2, 6.0 - x1 - SQRT3 * x2], axis=-1)


BOX = dict(fun=box_f, bounds=[(0.0, 100.0), (0.0, 100.0)], constraints=box_g, x0=[1.0, 0.5])


# Rosenbrock's post-office parcel problem: minimize -x1 x2 x3 subject to
# 0 <= x1 + 2 x2 + 2 x3 <= 72 and 0 <= xi <= 42; optimum -3456 at (24, 12, 12).
def po_f(x):
    x = np.asarray(x)
    return -x[..., 0] * x[..., 1] * x[..., 2]


def po_g(x):
    x = np.asarray(x)
    s = x[..., 0] + 2.0 * x[..., 1] + 2.0 * x[..., 2]
    return np.stack([s, 72.0 - s], axis=-1)


POST = dict(fun=po_f, bounds=[(0.0, 42.0)] * 3, constraints=po_g, x0=[10.0, 10.0, 10.0])


def recording(fun):
    """Wrap a scalar objective so that every point it is evaluated at is kept."""
    points = []

    def wrapped(x):
        points.append(np.array(x, dtype=float))
        return fun(x)

    return wrapped, points


def assert_feasible(points, problem, atol=0.0):
    points = np.atleast_2d(points)
    bounds = np.asarray(problem["bounds"])
    assert np.all(points >= bounds[:, 0]) and np.all(points <= bounds[:, 1])
    assert np.all(problem["constraints"](points) >= -atol)


@pytest.mark.parametrize("seed", SEEDS)
def test_box_problem(seed):
    res = minimize_complex(**BOX, seed=seed)
    assert res.success, res.message
    # The optimum is a corner where both implicit constraints meet; with beta = 1e-6 on the
    # spread the complex collapses onto it to ~1e-5 in F and x (seen 6e-6 at worst): 1e-4 / 1e-3
    # leaves a margin while still failing for any point that is not the corner.
    assert -res.fun == pytest.approx(1.0, abs=1e-4)
    np.testing.assert_allclose(res.x, [3.0, SQRT3], atol=1e-3)


@pytest.mark.parametrize("seed", SEEDS)
def test_post_office_problem(seed):
    res = minimize_complex(**POST, seed=seed)
    assert res.success, res.message
    # F is flat (quadratic) at the optimum on the active face: |dF| ~ 1e-6 of 3456 was seen,
    # with x within 2e-4; 1e-3 in F (3e-7 relative) and 1e-2 in x give a margin.
    assert res.fun == pytest.approx(-3456.0, abs=1e-3)
    np.testing.assert_allclose(res.x, [24.0, 12.0, 12.0], atol=1e-2)


@pytest.mark.parametrize("problem", [BOX, POST], ids=["box", "post-office"])
def test_every_evaluated_point_is_feasible(problem):
    fun, points = recording(problem["fun"])
    res = minimize_complex(**{**problem, "fun": fun}, seed=3)
    assert len(points) == res.nfev
    assert_feasible(points, problem)
    assert_feasible(res.vertices, problem)
    np.testing.assert_array_equal(problem["fun"](res.vertices), res.vertex_values)


def test_explicit_bounds_reset_delta_inside():
    # Optimum at the corner (1, 1, 1) of the box, so reflections keep leaving it: every
    # evaluated point must be inside, and reset coordinates sit exactly delta inside.
    fun, points = recording(lambda x: np.sum((x - 2.0) ** 2))
    res = minimize_complex(fun, [(-1.0, 1.0)] * 3, x0=np.zeros(3), seed=1, delta=1e-3)
    points = np.array(points)
    assert np.all(np.abs(points) <= 1.0)
    assert np.any(points == 1.0 - 1e-3)
    # Points between a reset one and the centroid lie even closer to the bound: x ends within
    # delta of the corner (a tolerance of the method's own resolution there).
    np.testing.assert_allclose(res.x, 1.0, atol=1e-3)


def test_history_and_result_fields():
    res = minimize_complex(**POST, seed=1)
    k, n = res.vertices.shape
    assert (k, n) == (6, 3) and res.vertex_values.shape == (6,)
    for key in ("fun", "spread", "nfev"):
        assert res.history[key].shape == (res.nit,)
    assert np.all(np.diff(res.history["fun"]) <= 0)  # the best value never gets worse
    assert np.all(res.history["spread"][-5:] <= 1e-6)  # gamma = 5 iterations within beta
    assert res.history["spread"][-6] > 1e-6  # ... and not 6: the search stopped at once
    assert res.fun == res.vertex_values.min() == res.history["fun"][-1]


def test_deterministic_and_seed_dependent():
    a = minimize_complex(**POST, seed=7)
    b = minimize_complex(**POST, seed=7)
    c = minimize_complex(**POST, seed=8)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.history["fun"], b.history["fun"])
    assert (a.x.tolist(), a.nit, a.nfev) == (b.x.tolist(), b.nit, b.nfev)
    assert not np.array_equal(a.vertices[1:], c.vertices[1:])
    n = min(a.nit, c.nit)
    assert not np.array_equal(a.history["fun"][:n], c.history["fun"][:n])


def test_generator_seed_accepted():
    a = minimize_complex(**POST, seed=np.random.default_rng(4))
    b = minimize_complex(**POST, seed=4)
    np.testing.assert_array_equal(a.vertices, b.vertices)


@pytest.mark.parametrize("problem", [BOX, POST], ids=["box", "post-office"])
@pytest.mark.parametrize("x0_given", [True, False])
def test_vectorized_matches_scalar(problem, x0_given):
    if not x0_given and problem is BOX:
        problem = {**problem, "bounds": [(0.0, 6.0), (0.0, 6.0)]}  # random x0 needs a denser hit
    opts = {**problem, "x0": problem["x0"] if x0_given else None, "seed": 2}
    calls = []

    def batched_f(X):
        assert X.ndim == 2
        calls.append(len(X))
        return problem["fun"](X)

    s = minimize_complex(**opts)
    v = minimize_complex(**{**opts, "fun": batched_f}, vectorized=True)
    np.testing.assert_array_equal(s.vertices, v.vertices)
    np.testing.assert_array_equal(s.history["fun"], v.history["fun"])
    assert (s.x.tolist(), s.fun, s.nit, s.nfev) == (v.x.tolist(), v.fun, v.nit, v.nfev)
    assert calls[0] == s.vertices.shape[0]  # the whole initial complex in one call
    assert_feasible(v.vertices, problem)


def test_random_first_vertex_is_feasible():
    res = minimize_complex(**{**POST, "x0": None}, seed=0)
    assert res.success
    assert res.fun == pytest.approx(-3456.0, abs=1e-3)  # as in test_post_office_problem


def test_inputs_not_mutated_and_x0_on_bound():
    x0 = np.array([0.0, 0.0, 0.0])  # on the low bounds and on the constraint s >= 0
    bounds = np.array(POST["bounds"])
    res = minimize_complex(po_f, bounds, po_g, x0, seed=0)
    np.testing.assert_array_equal(x0, 0.0)
    np.testing.assert_array_equal(bounds, POST["bounds"])
    assert res.fun < -3455.0


def test_unconstrained_quadratic_with_bounds_only():
    res = minimize_complex(lambda x: np.sum((x - 0.25) ** 2), [(-1, 1)] * 4, x0=np.zeros(4))
    assert res.success
    np.testing.assert_allclose(res.x, 0.25, atol=2e-3)  # spread 1e-6 in f ~ 1e-3 in x


def test_callback_progress_and_maxiter(capsys):
    seen = []
    res = minimize_complex(**POST, seed=0, callback=lambda x, f: seen.append(f), progress=25)
    assert len(seen) == res.nit and seen[-1] == res.fun
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == res.nit // 25 and "iteration" in lines[0]
    lines = []
    minimize_complex(**POST, seed=0, progress=lambda s: lines.append(s))
    assert len(lines) == res.nit // 100
    stop = minimize_complex(**POST, seed=0, callback=lambda x, f: len(seen) > 0)
    assert (stop.status, stop.nit, stop.success) == (4, 1, False)
    short = minimize_complex(**POST, seed=0, maxiter=3)
    assert (short.status, short.nit, short.success) == (1, 3, False)
    assert "maximum" in short.message


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"bounds": [(1.0, 0.0), (0.0, 1.0)]}, r"bounds: .*\[0\] low 1, high 0"),
        ({"bounds": [(0.0, np.inf), (0.0, 1.0)]}, r"bounds: non-finite .*\[0\]"),
        ({"bounds": [(0.0, 1.0), (np.nan, 1.0)]}, r"bounds: non-finite .*\[1\]"),
        ({"bounds": [0.0, 1.0]}, r"bounds: expected shape"),
        ({"x0": [1.0, 101.0]}, r"x0\[1\] = 101 > high 100 by 1"),
        ({"x0": [-2.0, 0.5]}, r"x0\[0\] = -2 < low 0 by 2"),
        ({"x0": [1.0, 0.6]}, r"constraints\(x0\)\[0\] = -0.0226.*short by 0.0226"),
        ({"x0": [5.0, 1.0]}, r"constraints\(x0\)\[2\] = -0.732"),
        ({"x0": [1.0]}, r"x0: expected 2 finite values"),
        ({"k": 2}, r"k: need at least"),
        ({"alpha": 0.0}, r"alpha"),
        ({"beta": -1.0}, r"beta"),
        ({"gamma": 2.5}, r"gamma"),
        ({"maxiter": -1}, r"maxiter"),
        ({"progress": 0}, r"progress"),
        ({"fun": lambda x: np.nan}, r"fun: non-finite"),
        ({"fun": lambda X: np.zeros(1), "vectorized": True}, r"fun: vectorized"),
        ({"constraints": lambda x: [-1.0], "x0": None}, r"x0: none of 10000"),
    ],
)
def test_bad_input_raises(change, match):
    with pytest.raises(ValueError, match=match):
        minimize_complex(**{**BOX, **change})


def test_x0_error_lists_every_violation():
    with pytest.raises(ValueError, match=r"x0\[0\].*x0\[2\]"):
        minimize_complex(po_f, POST["bounds"], po_g, [-1.0, 1.0, 50.0])


def box_initial(seed, k=4):
    """A feasible complex of the Box problem: points of its triangle, x0 as the first row."""
    rng = np.random.default_rng(seed)
    w = rng.dirichlet(np.ones(3), size=k - 1)
    corners = np.array([[0.5, 0.1], [5.5, 0.2], [3.0, 1.6]])  # inside the feasible triangle
    return np.vstack([BOX["x0"], w @ corners])


@pytest.mark.parametrize("vectorized", [False, True])
def test_given_initial_complex_is_used_as_is(vectorized):
    V0 = box_initial(0)
    fun, points = recording(box_f)
    if vectorized:
        fun = box_f
    res = minimize_complex(**{**BOX, "fun": fun}, initial=V0, maxiter=0, vectorized=vectorized)
    np.testing.assert_array_equal(res.vertices, V0)  # not moved, not retracted
    np.testing.assert_array_equal(res.vertex_values, box_f(V0))
    assert res.vertices.shape == (4, 2)  # k taken from initial
    if not vectorized:
        assert len(points) == 4


def test_given_initial_complex_solves_and_ignores_seed():
    V0 = box_initial(1)
    a = minimize_complex(**{**BOX, "x0": None}, initial=V0, seed=0)
    b = minimize_complex(**BOX, initial=V0, seed=5)  # x0 equal to initial[0] is accepted
    assert a.success and -a.fun == pytest.approx(1.0, abs=1e-4)  # as in test_box_problem
    np.testing.assert_array_equal(a.vertices, b.vertices)  # no random draw: seed unused
    np.testing.assert_array_equal(V0, box_initial(1))  # input not mutated


def test_initial_none_unchanged():
    # initial=None is Box's generation: the same complex as without the keyword.
    a = minimize_complex(**POST, seed=3, maxiter=0)
    b = minimize_complex(**POST, seed=3, maxiter=0, initial=None)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    assert not np.array_equal(a.vertices, minimize_complex(**POST, seed=4, maxiter=0).vertices)


@pytest.mark.parametrize("vectorized", [False, True])
@pytest.mark.parametrize(
    ("row", "value", "match"),
    [
        (2, [1.0, 3.0], r"initial: infeasible vertices: vertex 3 of 4: constraints\[0\] = -2.42"),
        (3, [-1.0, 0.1], r"vertex 4 of 4: x\[0\] = -1 < low 0, constraints\[0\]"),
        (1, [101.0, 0.0], r"vertex 2 of 4: x\[0\] = 101 > high 100"),
    ],
)
def test_infeasible_initial_vertex_raises_naming_it(vectorized, row, value, match):
    V = box_initial(2)
    V[row] = value
    with pytest.raises(ValueError, match=match):
        minimize_complex(**{**BOX, "x0": None}, initial=V, vectorized=vectorized)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"initial": np.zeros((2, 2))}, r"initial: expected shape \(k, 2\) with k >= n \+ 1 = 3"),
        ({"initial": np.zeros((4, 3))}, r"initial: expected shape"),
        ({"k": 5}, r"k: 5 disagrees with the 4 rows of initial"),
        ({"x0": [1.0, 0.4]}, r"x0: must be None or equal to initial\[0\]"),
        ({"initial": np.full((4, 2), np.nan), "x0": None}, r"non-finite .*\[1, 2, 3, 4\]"),
    ],
)
def test_bad_initial_raises(change, match):
    with pytest.raises(ValueError, match=match):
        minimize_complex(**{**BOX, "initial": box_initial(0), **change})
