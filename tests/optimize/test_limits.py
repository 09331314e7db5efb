"""The limits of the push-off optimum: multipliers checked against re-optimizations."""

import numpy as np
import pytest

from vaultlib import optimize, thesis
from vaultlib.optimize import limits

COLUMNS = ["constraint", "table", "multiplier", "predicted_gain", "predicted_gain_cm",
           "verified_gain", "verified_gain_cm", "verified_gain_height_cm",
           "verified_gain_distance_cm", "active_set_changed", "agree"]  # fmt: skip


@pytest.fixture(scope="module")
def search():
    """A small seeded multistart of the physical reading (its best is a local optimum)."""
    return optimize.multistart("physical", starts=4, seed=0)


@pytest.fixture(scope="module")
def table(search):
    return optimize.limiting_constraints(search, top=4)


def test_columns_and_order(table):
    assert set(COLUMNS) <= set(table.columns) and len(table) >= 1
    assert table["verified_gain"].is_monotonic_decreasing
    assert np.isfinite(table[COLUMNS[2:10]].astype(float).to_numpy()).all()
    np.testing.assert_allclose(table["predicted_gain_cm"], 100 * table["predicted_gain"])
    np.testing.assert_allclose(table["predicted_gain"], table["multiplier"] * table["step"])


def test_predicted_and_verified_gains_agree_where_the_active_set_holds(table):
    # Which relaxations change the active set depends on bounds lying within the activity
    # tolerance of their edge, so on the last digits of the solver (scipy releases differ):
    # what must hold is that every limit whose set held agrees, that every disagreement is
    # flagged as a changed set, and that most limits agree (on the locked and the lowest
    # versions, all four do here).
    rel = (table["verified_gain"] - table["predicted_gain"]).abs() / table["verified_gain"].abs()
    assert ((rel <= limits.AGREE_RTOL) == table["agree"]).all(), rel
    same = table[~table["active_set_changed"]]
    assert same["agree"].all(), same
    assert (table["agree"] | table["active_set_changed"]).all()
    assert table["agree"].mean() >= 0.5, table["agree"]


def test_relaxing_a_limit_never_loses(table):
    # the warm start stays feasible when a bound is moved outward, so the re-optimized value
    # can only be lower; a relaxation applied the wrong way round would start infeasible
    assert (table["verified_gain"] >= 0).all() and table["verified_gain"].iloc[0] > 0


def test_names_point_at_real_table_rows(table):
    iv4 = thesis.table("IV.4").index
    for name in table["table"]:
        if name.startswith("Table IV.4, t_c"):
            continue
        if name.startswith("Table IV.4"):
            kind, coord, side = name.removeprefix("Table IV.4, ").split()
            assert (kind, coord) in iv4 and side in ("min", "max")
        elif name.startswith("Table IV.5"):
            coord, coef, side = name.removeprefix("Table IV.5, ").split()
            assert coef in thesis.table("IV.5").columns and side in ("min", "max")
        else:
            assert name.startswith("eq")


def test_a_band_multiplier_is_twice_its_excess(search):
    # eq 34's penalty (e - delta)^2 falls by 2 e delta at first order when the edge moves out
    active = limits.active_limits(search)
    t = search.best.terms
    row = active[active["constraint"] == "postflight distance above its penalty band"]
    if t.distance > 3.851 + 1e-3:
        assert len(row) == 1
        # to the stationarity of the point SLSQP stops at: the multipliers solve the KKT
        # equations in least squares, and their error is bounded by what is left of them (its
        # residual: 0.004 with the locked versions, where the identity holds to 0.0008; 0.09
        # on other SIMD kernels, to 0.007), and by 2 % of the value where that residual is
        # large (0.48 with scipy 1.15's SLSQP)
        residual, twice = active.attrs["kkt_residual"], 2 * (t.distance - 3.851)
        assert abs(row["multiplier"].iloc[0] - twice) <= min(residual, 0.02 * twice)
    else:
        assert row.empty or row["multiplier"].iloc[0] < 2e-3


def test_a_pushoff_result_gives_the_limits_of_its_own_problem(search, table):
    assert search.best.problem is search.problem
    again = optimize.limiting_constraints(search.best, top=4, verify=False)
    assert "verified_gain" not in again.columns
    assert set(again["constraint"]) == set(table["constraint"])
    mine = table.set_index("constraint")["multiplier"]
    np.testing.assert_allclose(again.set_index("constraint")["multiplier"][mine.index], mine,
                               rtol=1e-9)  # fmt: skip


def test_a_result_without_its_problem_is_refused(search):
    from dataclasses import replace

    with pytest.raises(ValueError, match="carries no problem"):
        optimize.limiting_constraints(replace(search.best, problem=None), verify=False)


def test_options_are_checked(search):
    with pytest.raises(ValueError, match="step"):
        optimize.limiting_constraints(search, step=0.0)


def test_a_row_at_the_activity_threshold_is_refused_not_decided(search, monkeypatch):
    """Whether a bound is active becomes words; a row within ACTIVE_MARGIN of ACTIVE_TOL
    would let round-off choose them, so the limits refuse to say."""
    p, z = limits.polished_point(search)
    values = limits._rows(p, z)  # no row is close at the real optimum
    gap = np.abs(values - limits.ACTIVE_TOL)
    assert gap.min() >= limits.ACTIVE_MARGIN
    i = int(np.argmin(gap))
    monkeypatch.setattr(limits, "ACTIVE_TOL", float(values[i]) + limits.ACTIVE_MARGIN / 4)
    with pytest.raises(ValueError, match="round-off's choice"):
        limits._rows(p, z)
