"""Decisions with a margin (vaultlib.views.decide): taken when clear, refused when round-off
could take them, and unchanged when their inputs move by 1e-9 (relative)."""

import numpy as np
import pandas as pd
import pytest

from vaultlib.views import decide


def test_above_decides_clear_cases_and_refuses_ties():
    assert decide.above(2.0, 1.0, what="x") is True
    assert decide.above(-2.0, -1.0, what="x") is False
    with pytest.raises(decide.TooClose, match="HVTO vs VVTO: 1.0 and 1.0000000001"):
        decide.above(1.0, 1.0000000001, what="HVTO vs VVTO")
    with pytest.raises(decide.TooClose, match="not finite"):
        decide.above(np.nan, 1.0, what="x")
    # the margin is relative to the larger magnitude, plus an absolute part
    assert decide.above(1.0 + 2e-6, 1.0, what="x")
    with pytest.raises(decide.TooClose):
        decide.above(1.0 + 2e-6, 1.0, what="x", atol=1e-5)


def test_sign_needs_an_absolute_margin():
    assert decide.sign(0.01, what="bias", atol=1e-6) == 1
    assert decide.sign(-0.01, what="bias", atol=1e-6) == -1
    with pytest.raises(decide.TooClose, match="bias"):
        decide.sign(-9e-13, what="bias", atol=1e-6)


def test_beyond_flags_values_near_the_limit_with_their_label():
    z = pd.Series([0.5, 2.5, np.nan, -3.0], index=["HCM", "DPSF", "TPSF", "AHD"])
    out = decide.beyond(z.abs(), 2.0, what="|z| > 2")
    assert out.tolist() == [False, True, False, True] and out.index.equals(z.index)
    with pytest.raises(decide.TooClose, match=r"\|z\| > 2 \('VVTO'\)"):
        decide.beyond(pd.Series({"HCM": 1.0, "VVTO": 2.0 + 1e-12}), 2.0, what="|z| > 2")
    assert decide.beyond(np.array([1.0, 3.0]), 2.0, what="x").tolist() == [False, True]


def test_ranked_checks_only_the_places_it_states():
    values = {"a": 3.0, "b": 2.0, "c": 1.0, "d": 1.0}
    assert decide.ranked(values, what="x", top=2) == ["a", "b", "c", "d"]
    with pytest.raises(decide.TooClose, match="'c' against 'd'"):
        decide.ranked(values, what="x")
    assert decide.ranked(values, what="x", ascending=True, top=0)[-1] == "a"
    assert decide.argmax(values, what="x") == "a"
    with pytest.raises(decide.TooClose):
        decide.argmin(values, what="x")  # c and d tie for the lowest
    assert decide.argmin({"a": 3.0, "b": np.nan, "c": 1.0}, what="x") == "c"
    with pytest.raises(decide.TooClose, match="no finite value"):
        decide.argmax([np.nan], what="x")
    assert decide.argmax(np.array([0.0, 5.0, 1.0]), what="frame") == 1


@pytest.mark.parametrize("seed", range(20))
def test_a_decision_taken_is_unchanged_by_a_relative_perturbation_of_1e_9(seed):
    """Whatever the values, a decision either is refused or survives 1e-9 of round-off."""
    rng = np.random.default_rng(seed)
    values = rng.normal(size=8) * 10.0 ** rng.integers(-3, 3)
    values[rng.integers(8)] = values[0] * (1 + rng.choice([1e-12, 1e-7, 1e-3]))
    moved = values * (1 + 1e-9 * rng.choice([-1.0, 1.0], size=8))
    limit = float(values[1]) * (1 + rng.choice([1e-13, 1e-4]))
    for decision in (
        lambda v: decide.ranked(v, what="order"),
        lambda v: decide.argmax(v, what="best"),
        lambda v: decide.beyond(v, limit, what="beyond").tolist(),
        lambda v: decide.above(v[0], v[2], what="above"),
    ):
        try:
            taken = decision(values)
        except decide.TooClose:
            continue
        assert decision(moved) == taken
