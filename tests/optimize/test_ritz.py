"""Tests of vaultlib.optimize.ritz: polynomial trajectories, least-squares fits, Gauss-Legendre."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vaultlib.optimize import ritz

# Coefficient scales like Table IV.5's (a0 ~ 1 ... a5 ~ 1e4): exercises the conditioning.
SCALE = np.array([1.0, 5.0, 1e2, 1e3, 1e4, 3e4])


def _coefs(seed: int) -> np.ndarray:
    return np.random.default_rng(seed).normal(0, 1, (7, 6)) * SCALE


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_fit_recovers_exact_quintic(seed):
    coefs = _coefs(seed)
    t = np.linspace(0.0, 0.2, 21)  # 100 frames/s over a 0.2 s contact
    q, _, _ = ritz.evaluate(coefs, t)
    fitted = ritz.fit(t, q)
    assert fitted.shape == (7, 6)
    # compare the curves (the coefficients' conditioning makes a5 less precise than x(t))
    np.testing.assert_allclose(ritz.evaluate(fitted, t)[0], q, atol=1e-9 * np.abs(q).max())
    np.testing.assert_allclose(fitted, coefs, rtol=1e-5, atol=1e-6)


def test_fit_lower_degree_and_noise():
    rng = np.random.default_rng(4)
    coefs = _coefs(4)[:, :4]
    t = np.linspace(0.0, 0.2, 200)
    q = ritz.evaluate(coefs, t)[0]
    noisy = q + rng.normal(0, 1e-3, q.shape)
    fitted = ritz.fit(t, noisy, degree=3)
    assert fitted.shape == (7, 4)
    # least squares: residuals of the fit are no larger than those of the truth
    r_fit = ((ritz.evaluate(fitted, t)[0] - noisy) ** 2).sum(0)
    r_true = ((q - noisy) ** 2).sum(0)
    assert np.all(r_fit <= r_true)


@pytest.mark.parametrize("seed", [0, 1])
def test_evaluate_derivatives(seed):
    coefs = _coefs(seed)
    t = np.linspace(0.01, 0.2, 12)
    h = 1e-5
    q, qd, qdd = ritz.evaluate(coefs, t)
    assert q.shape == qd.shape == qdd.shape == (12, 7)
    q_p, qd_p, _ = ritz.evaluate(coefs, t + h)
    q_m, qd_m, _ = ritz.evaluate(coefs, t - h)
    np.testing.assert_allclose(qd, (q_p - q_m) / (2 * h), rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(qdd, (qd_p - qd_m) / (2 * h), rtol=1e-6, atol=1e-4)
    # analytic values at t = 0: the coefficients themselves
    q0, qd0, qdd0 = ritz.evaluate(coefs, 0.0)
    assert q0.shape == (7,)
    np.testing.assert_array_equal(q0, coefs[:, 0])
    np.testing.assert_array_equal(qd0, coefs[:, 1])
    np.testing.assert_array_equal(qdd0, 2 * coefs[:, 2])


@settings(max_examples=40, deadline=None)
@given(
    t_c=st.floats(0.05, 2.0),
    degree=st.integers(0, 7),
    seed=st.integers(0, 2**32 - 1),
)
def test_gauss_legendre_exact_to_degree_7(t_c, degree, seed):
    c = np.random.default_rng(seed).normal(0, 1, degree + 1)
    exact = nppoly_integral(c, t_c)
    nodes, weights = ritz.gauss_legendre(t_c, n=4)
    f = np.polynomial.polynomial.polyval(nodes, c)
    assert ritz.quadrature(f, t_c, n=4) == pytest.approx(exact, rel=1e-12, abs=1e-12)
    assert weights @ f == pytest.approx(exact, rel=1e-12, abs=1e-12)


def nppoly_integral(c: np.ndarray, t_c: float) -> float:
    """Exact integral over [0, t_c] of sum c_j t^j."""
    j = np.arange(len(c))
    return float((c * t_c ** (j + 1) / (j + 1)).sum())


def test_gauss_legendre_not_exact_beyond_degree_7():
    t_c = 0.2
    exact = t_c**9 / 9
    nodes, weights = ritz.gauss_legendre(t_c)
    assert ritz.quadrature(nodes**8, t_c) != pytest.approx(exact, rel=1e-6)
    assert np.all((nodes > 0) & (nodes < t_c)) and weights.sum() == pytest.approx(t_c)


def test_quadrature_of_accelerations_is_the_change_of_rates():
    coefs = _coefs(5)
    nodes, _ = ritz.gauss_legendre(0.2)
    got = ritz.quadrature(ritz.evaluate(coefs, nodes)[2], 0.2)  # integral of qddot, (7,)
    _, qd_end, _ = ritz.evaluate(coefs, 0.2)
    # qddot is a cubic: the quadrature gives exactly the change of the rates
    np.testing.assert_allclose(got, qd_end - coefs[:, 1], rtol=1e-10)


def test_population_rule_and_quadrature_are_the_single_ones_row_by_row():
    t_c = np.array([0.15, 0.2, 0.25])
    nodes, weights = ritz.gauss_legendre(t_c, n=5)
    assert nodes.shape == weights.shape == (3, 5)
    values = np.stack([np.cos(np.outer(nd, [1.0, 2.0])) for nd in nodes])  # (3, 5, 2)
    many = ritz.quadrature(values, t_c, n=5)
    assert many.shape == (3, 2)
    for i, tc in enumerate(t_c):
        one_nodes, one_weights = ritz.gauss_legendre(tc, n=5)
        np.testing.assert_array_equal(one_nodes, nodes[i])
        np.testing.assert_array_equal(one_weights, weights[i])
        exact = np.sin(np.array([1.0, 2.0]) * tc) / [1.0, 2.0]  # integral of cos(a t)
        np.testing.assert_allclose(many[i], exact, rtol=1e-9)
        np.testing.assert_allclose(ritz.quadrature(values[i], tc, n=5), many[i], rtol=1e-15)


def test_population_evaluation_agrees_with_one_trajectory_at_a_time():
    coefs = np.stack([_coefs(s) for s in (7, 8)])  # (2, 7, 6)
    times = np.array([[0.0, 0.05, 0.1], [0.02, 0.1, 0.21]])
    many = ritz.evaluate(coefs, times)
    for a in many:
        assert a.shape == (2, 3, 7)
    for i in range(2):
        # Horner (one trajectory) against sums of powers (a population): rounding only
        for a, b in zip(many, ritz.evaluate(coefs[i], times[i]), strict=True):
            np.testing.assert_allclose(a[i], b, rtol=1e-11, atol=1e-9 * np.abs(b).max())


def test_implicit_points():
    np.testing.assert_allclose(ritz.implicit_points(0.2), [0.05, 0.1, 0.15, 0.2])


def test_pack_unpack_round_trip():
    coefs = _coefs(6)
    x = ritz.pack(coefs, 0.19)
    assert x.shape == (43,)
    assert x[-1] == 0.19
    np.testing.assert_array_equal(x[6:12], coefs[1])  # coordinate-major: x2's a0..a5
    back, t_c = ritz.unpack(x)
    np.testing.assert_array_equal(back, coefs)
    assert t_c == 0.19
    pop = np.stack([x, ritz.pack(2 * coefs, 0.21)])
    back, t_c = ritz.unpack(pop)
    assert back.shape == (2, 7, 6)
    np.testing.assert_array_equal(back[1], 2 * coefs)
    np.testing.assert_array_equal(t_c, [0.19, 0.21])


def test_bad_input():
    t = np.linspace(0, 0.2, 10)
    q = np.zeros((10, 7))
    with pytest.raises(ValueError, match="more than degree"):
        ritz.fit(t[:5], q[:5])
    with pytest.raises(ValueError, match="strictly increasing"):
        ritz.fit(t[::-1], q)
    with pytest.raises(ValueError, match="strictly increasing"):
        ritz.fit(np.r_[t[:5], t[4:9]], q)
    bad = q.copy()
    bad[3, 4] = np.nan
    with pytest.raises(ValueError, match="q contains NaN.*row 3, x5"):
        ritz.fit(t, bad)
    with pytest.raises(ValueError, match="t contains NaN"):
        ritz.fit(np.r_[t[:9], np.nan], q)
    with pytest.raises(ValueError, match="q must have shape"):
        ritz.fit(t, q[:, :6])
    with pytest.raises(ValueError, match="degree"):
        ritz.fit(t, q, degree=-1)
    with pytest.raises(ValueError, match="coefs must have shape"):
        ritz.evaluate(np.zeros((6, 6)), t)
    with pytest.raises(ValueError, match="t must be"):
        ritz.evaluate(np.zeros((7, 6)), np.zeros((2, 2)))
    with pytest.raises(ValueError, match="t_c must be a positive"):
        ritz.gauss_legendre(0.0)
    with pytest.raises(ValueError, match="t_c must be a positive"):
        ritz.implicit_points(np.nan)
    with pytest.raises(ValueError, match="n must be a positive"):
        ritz.gauss_legendre(0.2, n=0)
    with pytest.raises(TypeError):
        ritz.gauss_legendre(0.2, 4)  # n is keyword-only
    with pytest.raises(ValueError, match="time along the node axis"):
        ritz.quadrature(np.zeros(3), 0.2)
    with pytest.raises(ValueError, match="t_c must be a positive"):
        ritz.gauss_legendre([0.2, -0.1])
    with pytest.raises(ValueError, match="t must have shape \\(2, p\\)"):
        ritz.evaluate(np.zeros((2, 7, 6)), np.zeros(3))
    with pytest.raises(ValueError, match="coefs must have shape \\(7, 6\\)"):
        ritz.pack(np.zeros((7, 5)), 0.2)
    with pytest.raises(ValueError, match="t_c must be a positive"):
        ritz.pack(np.zeros((7, 6)), -0.2)
    with pytest.raises(ValueError, match="x must have shape"):
        ritz.unpack(np.zeros(42))
    with pytest.raises(ValueError, match="coefs must be finite"):
        ritz.evaluate(np.full((7, 6), np.inf), t)
