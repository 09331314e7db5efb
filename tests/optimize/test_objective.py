"""Tests of vaultlib.optimize.objective, vaultlib.optimize.penalties, vaultlib.optimize.implicit
and vaultlib.optimize.performance (the chain's closed forms: tests/optimize/test_chain.py)."""

import dataclasses

import numpy as np
import pytest

from vaultlib import kinematics, thesis
from vaultlib.constants import G
from vaultlib.optimize import implicit, published, ritz
from vaultlib.optimize import objective as ob
from vaultlib.optimize import penalties as pen
from vaultlib.optimize import performance as pf
from vaultlib.optimize.starts import feasible_start, spread_starts
from vaultlib.segments import thesis_body

BODY = thesis_body()
T7 = thesis.table("IV.7")["value"]
DEC7 = thesis.printed_decimals("IV.7")["value"]


@pytest.fixture(scope="module")
def start():
    return feasible_start(0.2).x


@pytest.fixture(scope="module")
def matched():
    return published.match_table_iv7("physical")


def test_population_equals_single_points(start):
    # a single x takes plain floats (penalties.point_terms), a population NumPy: every term
    # must agree, on points inside and outside each band (near a feasible start, and anywhere)
    rng = np.random.default_rng(0)
    box = implicit.ProblemBounds.thesis().box()
    width = box[:, 1] - box[:, 0]
    near = start + 0.05 * width * rng.standard_normal((20, 43))
    pop = np.vstack([start, np.clip(near, *box.T), rng.uniform(box[:, 0], box[:, 1], (20, 43))])
    fields = [f for f in ob.Terms.__dataclass_fields__ if f != "impulse"]
    for form in ob.FORMULATIONS:
        many = ob.evaluate(pop, formulation=form)
        excess = ob.band_excess(many)  # (m, 8): below, above each band
        assert (excess > 0).any(axis=0).all()  # every band left on both sides
        assert ((excess[:, 0::2] <= 0) & (excess[:, 1::2] <= 0)).any()  # and inside one
        for i in range(len(pop)):
            one = ob.evaluate(pop[i], formulation=form)
            for f in fields:
                assert isinstance(getattr(one, f), float), f
                assert getattr(one, f) == pytest.approx(getattr(many, f)[i], rel=1e-12, abs=1e-15)
            np.testing.assert_allclose(one.impulse, many.impulse[i], rtol=1e-12)


def test_as_printed_vertical_velocity_exceeds_physical_by_g_tc(start):
    a = ob.evaluate(start, formulation="as_printed")
    p = ob.evaluate(start, formulation="physical")
    assert a.vv - p.vv == pytest.approx(G * start[-1], rel=1e-12)
    assert a.vh == p.vh  # eq 22 needs no correction: F_x1 has no weight


def test_impulse_is_cm_momentum_change(start):
    # impulse-momentum: int (F - M g y) dt = M (v_cm(t_c) - v_cm(0)) exactly; a converged
    # quadrature (40 points) must reproduce it to round-off, and 4 points approximate it
    c, tc = ritz.unpack(start)
    q, qd, _ = ritz.evaluate(c, [0.0, tc])
    dv = np.diff(kinematics.center_of_mass_velocity(q, qd, BODY), axis=0)[0]
    m = BODY.total_mass
    imp = ob.impulses(c[None], np.array([tc]), BODY, n=40)[0]
    np.testing.assert_allclose(imp[:2] - [0.0, m * G * tc], m * dv, rtol=1e-9)
    imp4 = ob.impulses(c[None], np.array([tc]), BODY)[0]
    assert np.all(np.abs(imp4[:2] - imp[:2]) < 0.2 * np.abs(m * dv) + 1.0)
    p = ob.evaluate(start, formulation="physical")
    assert p.vv == pytest.approx(ob.PushoffInputs.thesis().v_v0 + imp4[1] / m - G * tc)
    v1 = kinematics.center_of_mass_velocity(q, qd, BODY)[1]
    assert (p.state_vh, p.state_vv) == pytest.approx(tuple(v1), rel=1e-12)


def test_physical_am_is_takeoff_angular_momentum(start):
    p = ob.evaluate(start, formulation="physical")
    c, tc = ritz.unpack(start)
    q, qd, _ = ritz.evaluate(c, tc)
    assert p.am == pytest.approx(float(kinematics.angular_momentum(q, qd, BODY)), rel=1e-12)
    a = ob.evaluate(start, formulation="as_printed")
    assert a.am == pytest.approx(ob.PushoffInputs.thesis().am_pt + a.impulse[2], rel=1e-12)


def test_eq34_is_reward_plus_penalties_and_flight_lands(start):
    t = ob.evaluate(start, formulation="as_printed")
    assert t.j == pytest.approx(-(t.j1 + t.j2) + t.p_vv + t.p_vh + t.p_dst + t.p_am)
    assert t.distance == pytest.approx(t.vh * t.tpsf)
    inp = ob.PushoffInputs.thesis()
    y_land = t.ycm + t.vv * t.tpsf - 0.5 * G * t.tpsf**2
    assert y_land == pytest.approx(inp.landing_cm_height, abs=1e-9)


def test_band_penalty_zero_inside_parabolic_outside():
    v = np.linspace(2.0, 5.0, 61)
    p = pen.band_penalty(v, *pen.VH_RANGE)
    lo, hi = pen.VH_RANGE
    inside = (v >= lo) & (v <= hi)
    assert np.all(p[inside] == 0)
    np.testing.assert_allclose(p[v < lo], (v[v < lo] - lo) ** 2)
    np.testing.assert_allclose(p[v > hi], (v[v > hi] - hi) ** 2)


def test_vertical_velocity_bounds_reach_the_peak_band():
    y = np.linspace(2.2, 2.5, 7)
    lo, hi = pen.vertical_velocity_bounds(y)
    assert np.all(pen.postflight_height(y, lo) >= pen.CM_PEAK_RANGE[0] - 1e-12)
    assert np.all(pen.postflight_height(y, hi) <= pen.CM_PEAK_RANGE[1] + 1e-12)
    assert np.all((lo >= pen.VV_RANGE[0]) & (hi <= pen.VV_RANGE[1]))


def _close_to_printed(value, key):
    # agreement to the printed digits: half a unit of the last printed decimal, plus rounding
    # of the inputs (each printed to 3 decimals) propagated through the formulas
    return abs(value - T7[key]) <= 0.5 * 10.0 ** -DEC7[key] + 2e-3


def test_table_iv7_is_internally_consistent():
    s = pf.from_takeoff(T7["THC"], T7["HCMTO"], T7["HVTO"], T7["VVTO"], T7["AMPSF"], T7["AHD"])
    for key in ("HCM", "TPSF", "DPSF", "HJGD", "DJGD", "DELTA_HVH", "DELTA_VVH"):
        assert _close_to_printed(s[key], key), (key, s[key], T7[key])
    # r is defined so that DJGD = DPSF - r holds for the printed values
    assert ob.PushoffInputs.thesis().r == pytest.approx(T7["DPSF"] - T7["DJGD"])
    # AHTO as atan2(VVTO, HVTO) does not give the printed value (documented discrepancy)
    assert abs(s["AHTO"] - T7["AHTO"]) > 0.05


def test_penalty_only_sum_at_table_iv7_point(matched):
    assert matched.success
    np.testing.assert_allclose(matched.residuals.to_numpy(), 0.0, atol=1e-3)
    t = ob.evaluate(matched.x, formulation="physical")
    expected = (T7["HVTO"] - pen.VH_RANGE[1]) ** 2 + (T7["DPSF"] - pen.DST_RANGE[1]) ** 2
    assert t.p_vv == 0 and t.p_am == 0
    assert t.penalties == pytest.approx(expected, abs=2e-3)
    assert t.j < t.penalties - 1  # the reward term of eq 34 dominates there
    assert implicit.violations(matched.x) == []


def test_table_iv7_series_index(matched):
    assert list(matched.table.index) == list(T7.index)


def test_implicit_constraints_match_linear_rows(start):
    c, tc = ritz.unpack(start)
    v = implicit.linear_rows(tc) @ c.ravel()
    np.testing.assert_allclose(v, implicit.implicit_values(start).ravel(), rtol=1e-12)
    g = implicit.implicit_constraints(start)
    assert g.shape == (implicit.N_IMPLICIT,) == (168,)
    assert len(implicit.constraint_labels()) == 168


def test_implicit_constraint_detects_violation(start):
    x = start.copy()
    x[2 * 6] += 5.0  # x3 a0: forearm angle far above its range everywhere
    bad = implicit.violations(x)
    assert any("position x3" in b and "<= max" in b for b in bad)
    assert any(b.startswith("x3 a0") for b in bad)


def test_bad_inputs_raise(start):
    with pytest.raises(ValueError, match="formulation"):
        ob.evaluate(start, formulation="literal")
    with pytest.raises(ValueError, match="which"):
        ob.objective(start, which="reward")
    with pytest.raises(ValueError, match="x must have shape"):
        ob.evaluate(start[:-1])
    x = start.copy()
    x[-1] = -0.1
    with pytest.raises(ValueError, match="t_c"):
        ob.evaluate(x)


def test_eq34_is_reward_plus_squared_band_excess():
    # the identity the smooth reformulation of vaultlib.optimize.local rests on, wherever
    # VYLB <= VYUB: on feasible points spread over the problem, and on random points of the box
    rng = np.random.default_rng(4)
    box = implicit.ProblemBounds.thesis().box()
    pop = np.vstack([spread_starts(20, seed=4), rng.uniform(box[:, 0], box[:, 1], (200, 43))])
    for form in ob.FORMULATIONS:
        t = ob.evaluate(pop, formulation=form)
        ok = t.vylb <= t.vyub
        assert ok[:20].all() and ok.sum() > 30
        e = ob.band_excess(t)
        assert e.shape == (220, 8)
        pens = np.maximum(e, 0.0) ** 2
        np.testing.assert_allclose(pens[ok].sum(1), t.penalties[ok], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(pens[ok, 6:].sum(1), t.p_am[ok], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose((-(t.j1 + t.j2) + pens.sum(1))[ok], t.j[ok], rtol=1e-12)


def test_implicit_jacobian_matches_finite_differences():
    rng = np.random.default_rng(5)
    box = implicit.ProblemBounds.thesis().box()
    pop = rng.uniform(box[:, 0], box[:, 1], (3, 43))
    jac = implicit.implicit_jacobian(pop)
    assert jac.shape == (3, 168, 43)
    for x, j in zip(pop, jac, strict=True):
        h = 1e-6 * np.maximum(1.0, np.abs(x))
        fd = np.column_stack([
            (implicit.implicit_constraints(x + hk * e) - implicit.implicit_constraints(x - hk * e))
            / (2 * hk)
            for hk, e in zip(h, np.eye(43), strict=True)
        ])  # fmt: skip
        # central differences of polynomials of degree <= 5: error from rounding only
        np.testing.assert_allclose(j, fd, rtol=1e-6, atol=1e-6 * np.abs(fd).max())
        np.testing.assert_array_equal(implicit.implicit_jacobian(x), j)


def test_the_match_of_table_iv7_does_not_depend_on_blas_threads():
    # it runs on one thread itself: the same digits on a machine of any number of cores
    from threadpoolctl import threadpool_limits

    from vaultlib.optimize.published import match_table_iv7

    with threadpool_limits(limits=2, user_api="blas"):
        two = match_table_iv7("physical").x
    assert np.array_equal(two, match_table_iv7("physical").x)


def test_penalty_weights_scale_each_penalty_in_both_paths(start):
    # a weight multiplies its penalty alone; the smooth search's excesses, squared and summed,
    # give the weighted penalties back (it minimises those); the reward does not move
    rng = np.random.default_rng(1)
    box = implicit.ProblemBounds.thesis().box()
    pop = np.vstack([start, rng.uniform(box[:, 0], box[:, 1], (10, 43))])
    base = ob.PushoffInputs.thesis()
    assert base.weights == (1.0, 1.0, 1.0, 1.0)
    w = (2.0, 0.5, 4.0, 0.25)
    weighted = dataclasses.replace(base, weights=w)
    plain, heavy = (ob.evaluate(pop, i, formulation="physical") for i in (base, weighted))
    for k, name in enumerate(("p_vv", "p_vh", "p_dst", "p_am")):
        np.testing.assert_allclose(getattr(heavy, name), w[k] * getattr(plain, name), rtol=1e-12)
    np.testing.assert_allclose(heavy.j1 + heavy.j2, plain.j1 + plain.j2, rtol=1e-12)
    squares = np.sum(np.maximum(ob.band_excess(heavy, weighted), 0.0) ** 2, axis=1)
    np.testing.assert_allclose(squares, heavy.penalties, rtol=1e-12)
    one = ob.evaluate(pop[3], weighted, formulation="physical")  # the single-point path
    assert one.penalties == pytest.approx(heavy.penalties[3], rel=1e-12)
    for bad in ((1.0, 1.0, 1.0), (1.0, 0.0, 1.0, 1.0), (1.0, np.nan, 1.0, 1.0)):
        with pytest.raises(ValueError, match="weights"):
            dataclasses.replace(base, weights=bad)
