"""Tests of vaultlib.smoothing.truth: RMS error against the noise-free truth, the oracle cut-off."""

import numpy as np
import pytest
from signals import band_limited

from vaultlib import smoothing
from vaultlib.smoothing import central_difference
from vaultlib.smoothing import truth as truth_error
from vaultlib.smoothing.truth import error_against_truth, errors_against_truth, oracle_cutoff

FS = 100.0  # Hz, the thesis's film rate


def _band_limited(seed, n=200, sigma=0.0):
    return band_limited(seed, n=n, sigma=sigma, fs=FS)


@pytest.mark.parametrize("deriv", [0, 1, 2])
def test_noise_free_error_vanishes_at_high_cutoff_and_oracle_is_the_top(deriv):
    raw, truth = _band_limited(1)
    fc = np.linspace(4.0, 30.0, 27)
    result = error_against_truth(raw, truth, FS, fc, derivative=deriv, trim=10)
    scale = np.sqrt(np.mean(central_difference(truth, 1 / FS, order=deriv) ** 2) if deriv else 1)
    assert result.rms[-1] < 1e-3 * scale
    assert np.all(np.diff(result.rms) < 0)  # less smoothing, less distortion, without noise
    assert result.oracle == fc[-1]
    assert oracle_cutoff(raw, truth, FS, fc, derivative=deriv, trim=10) == fc[-1]


def test_noisy_oracle_is_interior_and_per_column():
    (r1, t1), (r2, t2) = _band_limited(2, sigma=0.01), _band_limited(3, sigma=0.05)
    raw, truth = np.column_stack([r1, r2]), np.column_stack([t1, t2])
    fc = np.linspace(2.0, 40.0, 39)
    for deriv in (0, 1, 2):
        result = error_against_truth(raw, truth, FS, fc, derivative=deriv, trim=10)
        assert result.rms.shape == (39, 2) and result.oracle.shape == (2,)
        assert np.all((result.oracle > fc[0]) & (result.oracle < fc[-1]))
        # more noise, more smoothing
        assert result.oracle[1] < result.oracle[0]
    # differentiating amplifies noise: the acceleration oracle is below the position oracle
    pos = error_against_truth(raw, truth, FS, fc, trim=10).oracle
    acc = error_against_truth(raw, truth, FS, fc, derivative=2, trim=10).oracle
    assert np.all(acc < pos)


def test_error_against_truth_bad_input():
    raw, truth = _band_limited(0)
    with pytest.raises(ValueError, match="derivative"):
        error_against_truth(raw, truth, FS, [6.0], derivative=3)
    with pytest.raises(ValueError, match="truth has shape"):
        error_against_truth(raw, truth[:-1], FS, [6.0])
    with pytest.raises(ValueError, match="trim"):
        error_against_truth(raw, truth, FS, [6.0], trim=100)
    with pytest.raises(ValueError, match="cutoffs"):
        error_against_truth(raw, truth, FS, [])
    with pytest.raises(ValueError, match="cutoff"):
        error_against_truth(raw, truth, FS, [60.0])
    bad = truth.copy()
    bad[17] = np.nan
    with pytest.raises(ValueError, match="truth contains NaN or inf at row 17"):
        error_against_truth(raw, bad, FS, [6.0])


def test_smoothing_re_exports_the_truth_error_names():
    """Notebooks call smoothing.error_against_truth: truth_error's function."""
    for name in ["TruthError", "error_against_truth", "oracle_cutoff"]:
        assert getattr(smoothing, name) is getattr(truth_error, name), name


@pytest.mark.parametrize("options", [{}, {"trim": 5, "padlen": 20}])
def test_errors_against_truth_are_error_against_truth_per_derivative(options):
    (r1, t1), (r2, t2) = _band_limited(4, sigma=0.01), _band_limited(5, sigma=0.03)
    raw, truth = np.column_stack([r1, r2]), np.column_stack([t1, t2])
    fc = np.linspace(2.0, 30.0, 15)
    both = errors_against_truth(raw, truth, FS, fc, derivatives=(2, 0), **options)
    assert [e.derivative for e in both] == [2, 0]
    for e in both:  # one filtering per cut-off for all derivatives: the same numbers
        one = error_against_truth(raw, truth, FS, fc, derivative=e.derivative, **options)
        np.testing.assert_array_equal(e.rms, one.rms)
        np.testing.assert_array_equal(e.oracle, one.oracle)
    (single,) = errors_against_truth(r1, t1, FS, fc, derivatives=[1])
    assert single.oracle == error_against_truth(r1, t1, FS, fc, derivative=1).oracle
    for bad in ((), (3,), (0, -1)):
        with pytest.raises(ValueError, match="derivatives"):
            errors_against_truth(r1, t1, FS, fc, derivatives=bad)
