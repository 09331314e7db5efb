"""Tests of the cut-off study: identities with the truth-error and assessment code it builds on."""

import numpy as np
import pandas as pd
import pytest

from vaultlib import assessment, film, smoothing
from vaultlib import selector_study as cutoff_study
from vaultlib.smoothing.explorer_data import COORDINATES, DERIVATIVES

GRID = np.arange(2.0, 20.5, 0.5)  # Hz, an oracle grid like the chapter's
SEEDS = (0, 1)


@pytest.fixture(scope="module")
def truth():
    trials = film.load_trials()
    return film.load_truths()[assessment.reference_trial(trials).name]


@pytest.fixture(scope="module")
def study(truth):
    return cutoff_study.selector_study(truth, SEEDS, oracle_grid=GRID, grid=np.arange(1.0, 21.0))


def test_realisation_is_deterministic_and_leaves_truth_alone(truth):
    before = truth.joints.copy()
    a, b, c = (cutoff_study.realisation(truth, seed=s) for s in (3, 3, 4))
    np.testing.assert_array_equal(a.raw, b.raw)
    np.testing.assert_array_equal(a.trial.joints, b.trial.joints)
    assert not np.allclose(a.raw, c.raw)
    np.testing.assert_array_equal(truth.joints, before)
    assert a.raw.shape == a.true.shape == (truth.n_frames, 7)


def test_noise_free_realisation_is_the_truth(truth):
    r = cutoff_study.realisation(truth, seed=0, white=0.0, total=0.0)
    np.testing.assert_allclose(r.raw, r.true, atol=1e-12)


def test_rms_errors_match_error_against_truth_and_oracle_is_minimum(truth):
    _, raw, true = cutoff_study.realisation(truth, seed=5)
    ours = np.array([cutoff_study.rms_errors(raw, true, truth.fps, f) for f in GRID])  # (m,3,7)
    for n in range(3):
        ref = smoothing.error_against_truth(raw, true, truth.fps, GRID, derivative=n)
        np.testing.assert_allclose(ours[:, n], ref.rms, rtol=1e-12)
        np.testing.assert_array_equal(GRID[ours[:, n].argmin(axis=0)], ref.oracle)
    one = cutoff_study.rms_errors(raw[:, 1], true[:, 1], truth.fps, 6.0)
    np.testing.assert_allclose(one, ours[GRID == 6.0][0][:, 1], rtol=1e-12)


def test_error_ratio_at_the_oracle_is_one_and_the_minimum(truth):
    s = cutoff_study.selector_study(truth, [2], oracle_grid=GRID, methods=(), fixed=GRID)
    ratio = s.ratios[[f"{f:g} Hz" for f in GRID]].to_numpy()
    np.testing.assert_allclose(ratio.min(axis=1), 1.0, rtol=1e-12)
    np.testing.assert_array_equal(GRID[ratio.argmin(axis=1)], s.ratios["oracle"])


def test_study_tables(study, truth):
    r = study.ratios
    assert len(r) == len(SEEDS) * 7 * 3
    assert list(r.columns[:4]) == ["seed", "coordinate", "derivative", "oracle"]
    assert list(r.columns[4:]) == [*cutoff_study.METHODS, "6 Hz"]
    assert set(r["derivative"]) == set(DERIVATIVES)
    raw = cutoff_study.realisation(truth, seed=1).raw
    expect = [cutoff_study.choose_cutoff(x, truth.fps, "gcv") for x in raw.T]
    np.testing.assert_array_equal(study.chosen_for("gcv", 1), expect)
    med = np.nanmedian([study.chosen_for("residual", s) for s in SEEDS], axis=0)
    np.testing.assert_allclose(study.picked()["residual"].to_numpy(), med)
    assert list(study.oracle().index) == list(COORDINATES)


def test_study_chooses_as_choose_cutoff_does_column_by_column(study, truth):
    raw = cutoff_study.realisation(truth, seed=0).raw
    for m in cutoff_study.METHODS:  # batched over the columns, the same numbers bit for bit
        expect = [
            cutoff_study.choose_cutoff(x, truth.fps, m, grid=np.arange(1.0, 21.0)) for x in raw.T
        ]
        np.testing.assert_array_equal(study.chosen_for(m, 0), expect)


def test_study_is_deterministic(study, truth):
    again = cutoff_study.selector_study(truth, [1], oracle_grid=GRID, grid=np.arange(1.0, 21.0))
    pd.testing.assert_frame_equal(
        again.ratios, study.ratios[study.ratios["seed"] == 1].reset_index(drop=True)
    )


def test_empty_study_has_the_columns(truth):
    s = cutoff_study.selector_study(truth, [], oracle_grid=GRID)
    assert s.ratios.empty and "6 Hz" in s.ratios.columns and s.chosen.empty


@pytest.mark.parametrize("f", [4.0, 6.0, 8.0])
def test_single_cutoff_takeoff_reproduces_assess(truth, f):
    noisy = cutoff_study.realisation(truth, seed=7).trial
    ours = cutoff_study.takeoff(noisy, np.full(7, f))
    ref = assessment.assess(noisy, cutoff=f)[list(cutoff_study.TAKEOFF)]
    np.testing.assert_allclose(ours.to_numpy(), ref.to_numpy(), rtol=0, atol=1e-12)


def test_takeoff_cost_strategies_and_bias_rms(truth):
    fc = np.array([6.0, 7.0, 8.0, 6.0, 5.0, 9.0, 10.0])
    errors = cutoff_study.takeoff_cost(truth, {"fixed": fc, "rule": lambda seed: fc}, [0, 1, 2])
    assert list(errors.columns) == ["strategy", "seed", *cutoff_study.TAKEOFF]
    cols = list(cutoff_study.TAKEOFF)
    fixed, rule = (errors[errors.strategy == k][cols].to_numpy() for k in ("fixed", "rule"))
    np.testing.assert_array_equal(fixed, rule)
    true = assessment.assess(truth, cutoff=None)[cols]
    noisy = cutoff_study.realisation(truth, seed=1).trial
    np.testing.assert_allclose(fixed[1], (cutoff_study.takeoff(noisy, fc) - true).to_numpy())
    cost = cutoff_study.bias_rms(errors)
    for v in cols:  # RMS^2 = bias^2 + (population) variance
        var = errors.groupby("strategy", sort=False)[v].var(ddof=0)
        np.testing.assert_allclose(cost[(v, "RMS")] ** 2, cost[(v, "bias")] ** 2 + var)
    assert fixed.shape == (3, 3)


def test_choose_cutoff(truth):
    t = np.arange(300) / 100.0
    x = np.sin(2 * np.pi * 2.0 * t)
    assert 1.5 <= cutoff_study.choose_cutoff(x, 100.0, "spectrum") <= 2.5
    raw = cutoff_study.realisation(truth, seed=0).raw[:, 0]
    # the sign-change count of a real record does not reach (n - 1)/2 below 3 Hz
    assert np.isnan(cutoff_study.choose_cutoff(raw, truth.fps, "sign_changes", grid=[1.0, 2.0]))


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: cutoff_study.choose_cutoff(np.zeros(50), 100.0, "eyeball"), "method"),
        (lambda: cutoff_study.choose_cutoff(np.zeros((50, 2)), 100.0, "gcv"), "x"),
        (lambda: cutoff_study.choose_cutoff(np.zeros(50), -1.0, "gcv"), "fs"),
        (lambda: cutoff_study.rms_errors(np.zeros(20), np.zeros(20), 100.0, 50.0), "cutoff"),
        (lambda: cutoff_study.rms_errors(np.zeros(20), np.zeros(21), 100.0, 6.0), "truth"),
        (lambda: cutoff_study.realisation("trial2", seed=0), "truth"),
        (lambda: cutoff_study.bias_rms(pd.DataFrame({"strategy": []})), "errors"),
    ],
)
def test_bad_input_names_the_parameter(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_bad_input_with_a_trial(truth):
    with pytest.raises(ValueError, match="seed"):
        cutoff_study.realisation(truth, seed=1.5)
    with pytest.raises(ValueError, match="methods"):
        cutoff_study.selector_study(truth, [0], oracle_grid=GRID, methods=("eyeball",))
    with pytest.raises(ValueError, match="cutoffs"):
        cutoff_study.takeoff(truth, np.full(6, 6.0))
    assert cutoff_study.takeoff(truth, [6.0] * 6 + [np.nan]).isna().all()
    assert np.isnan(cutoff_study.rms_errors(np.zeros(20), np.zeros(20), 100.0, np.nan)).all()
