"""Tests of vaultlib.smoothing: zero-phase Butterworth and finite differences."""

import numpy as np
import pytest
from scipy import signal
from signals import band_limited

from vaultlib.smoothing import (
    butterworth,
    butterworth_sos,
    central_difference,
    derivative,
    select_cutoff,
    spline_derivative,
    winter_correction,
)
from vaultlib.smoothing import cutoff as cutoff_module

FS = 100.0  # Hz, the thesis's film rate


def _sine(f, n=400, fs=FS, phase=0.3):
    t = np.arange(n) / fs
    return t, np.sin(2 * np.pi * f * t + phase)


# --- the filter -------------------------------------------------------------------------------


def test_symmetric_pulse_stays_symmetric_and_centred():
    t = np.arange(201) / FS
    pulse = np.exp(-(((t - t[100]) / 0.05) ** 2))
    y = butterworth(pulse, FS, 6.0)
    # zero phase: a symmetric input gives a symmetric output, its peak and centroid unmoved
    assert np.allclose(y, y[::-1], atol=1e-9)
    assert np.argmax(y) == 100
    assert np.isclose(np.sum(t * y) / np.sum(y), t[100], atol=1e-9)
    # the single pass delays it: the test can fail
    assert np.argmax(butterworth(pulse, FS, 6.0, passes=1)) > 100


@pytest.mark.parametrize("correct", [False, True])
def test_no_lag_of_a_sine_far_below_cutoff(correct):
    t, x = _sine(1.0)
    y = butterworth(x, FS, 10.0, correct=correct)
    basis = np.column_stack([np.sin(2 * np.pi * t), np.cos(2 * np.pi * t)])
    inner = slice(50, -50)  # away from the ends, where padding acts
    (a, b), *_ = np.linalg.lstsq(basis[inner], y[inner], rcond=None)
    (a0, b0), *_ = np.linalg.lstsq(basis[inner], x[inner], rcond=None)
    assert np.isclose(np.arctan2(b, a), np.arctan2(b0, a0), atol=1e-6)
    lagged = butterworth(x, FS, 10.0, passes=1)
    (a1, b1), *_ = np.linalg.lstsq(basis[inner], lagged[inner], rcond=None)
    assert np.arctan2(b1, a1) < np.arctan2(b0, a0) - 0.01


@pytest.mark.parametrize("order", [1, 2, 3, 4])
@pytest.mark.parametrize("fc", [2.0, 6.0, 20.0, 45.0])
def test_combined_dual_pass_gain_at_cutoff(order, fc):
    # with the correction the combined response is -3 dB at fc, without it -6 dB (gain 1/2)
    for correct, expected in [(True, 1 / np.sqrt(2)), (False, 0.5)]:
        sos = butterworth_sos(FS, fc, order=order, correct=correct)
        _, h = signal.sosfreqz(sos, worN=[fc], fs=FS)
        assert np.isclose(np.abs(h[0]) ** 2, expected, rtol=1e-9)
    # a single pass needs no correction: C = 1
    assert winter_correction(order, 1) == 1.0


@pytest.mark.parametrize("correct", [False, True])
def test_filtered_sine_at_cutoff_has_the_designed_amplitude(correct):
    t, x = _sine(6.0, n=2000)
    y = butterworth(x, FS, 6.0, correct=correct)
    inner = slice(200, -200)
    gain = np.sqrt(np.mean(y[inner] ** 2) / np.mean(x[inner] ** 2))
    assert np.isclose(gain, 1 / np.sqrt(2) if correct else 0.5, rtol=2e-3)


@pytest.mark.parametrize("order", [1, 2, 5, 8])
@pytest.mark.parametrize("correct", [False, True])
def test_all_poles_inside_the_unit_circle(order, correct):
    for fc in [0.5, 6.0, 30.0, 49.0]:
        sos = butterworth_sos(FS, fc, order=order, correct=correct)
        poles = np.concatenate([np.roots(section[3:]) for section in sos])
        assert len(poles) >= order and np.all(np.abs(poles) < 1.0)


def test_odd_padding_passes_a_straight_line_once_the_padding_outlasts_the_transient():
    t = np.arange(150) / FS
    line = 0.7 - 2.5 * t
    # each pass starts from the steady state of a constant, not of a ramp: the start-up
    # transient must die out inside the padding, so the end error shrinks as padlen grows
    errors = [np.max(np.abs(butterworth(line, FS, 6.0, padlen=p) - line)) for p in (9, 20, 40)]
    assert errors[0] > errors[1] > errors[2]
    assert np.allclose(butterworth(line, FS, 6.0, padlen=120), line, atol=1e-10)
    # mirror padding forces a zero slope at the ends, so it bends the line there
    assert not np.allclose(butterworth(line, FS, 6.0, padtype="even", padlen=120), line, atol=1e-3)


def test_columns_are_filtered_independently_and_input_not_mutated():
    rng = np.random.default_rng(5)
    x = rng.standard_normal((120, 3))
    before = x.copy()
    for kw in [{}, {"passes": 1}, {"padtype": None}, {"padtype": "constant", "padlen": 20}]:
        y = butterworth(x, FS, 8.0, **kw)
        assert y.shape == x.shape
        for j in range(3):
            assert np.allclose(y[:, j], butterworth(x[:, j], FS, 8.0, **kw))
    assert np.array_equal(x, before)


def test_single_pass_starts_from_steady_state():
    x = np.full(50, 3.0)
    assert np.allclose(butterworth(x, FS, 6.0, passes=1), 3.0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"cutoff": 0.0}, "cutoff"),
        ({"cutoff": -1.0}, "cutoff"),
        ({"cutoff": 50.0}, "cutoff"),
        ({"cutoff": 70.0}, "cutoff"),
        ({"fs": 0.0}, "fs"),
        ({"fs": np.nan}, "fs"),
        ({"order": 0}, "order"),
        ({"order": 1.5}, "order"),
        ({"passes": 3}, "passes"),
        ({"padtype": "reflect"}, "padtype"),
        ({"padlen": -1}, "padlen"),
    ],
)
def test_butterworth_bad_parameters(kwargs, match):
    args = {"fs": FS, "cutoff": 6.0} | kwargs
    fs, fc = args.pop("fs"), args.pop("cutoff")
    with pytest.raises(ValueError, match=match):
        butterworth(np.zeros(50), fs, fc, **args)


def test_butterworth_too_short_a_phase_says_how_many_samples():
    with pytest.raises(ValueError, match="at least 10 samples"):
        butterworth(np.zeros(9), FS, 6.0)
    with pytest.raises(ValueError, match="at least 31 samples"):
        butterworth(np.zeros(30), FS, 6.0, padlen=30)
    assert butterworth(np.zeros(9), FS, 6.0, padtype=None).shape == (9,)


def test_butterworth_nan_names_row_and_column():
    x = np.zeros((40, 3))
    x[7, 2] = np.nan
    with pytest.raises(ValueError, match="row 7, column 2"):
        butterworth(x, FS, 6.0)
    with pytest.raises(ValueError, match="row 4"):
        butterworth(np.r_[np.zeros(4), np.inf, np.zeros(30)], FS, 6.0)
    with pytest.raises(ValueError, match="shape"):
        butterworth(np.zeros((20, 2, 2)), FS, 6.0)


# --- derivatives ------------------------------------------------------------------------------


def test_central_differences_exact_for_low_degree_polynomials():
    dt = 0.01
    t = np.arange(12) * dt - 0.03
    quad = np.column_stack([1.0 + 0 * t, 2 - 3 * t, 0.5 + t - 4 * t**2])
    dquad = np.column_stack([0 * t, -3 + 0 * t, 1 - 8 * t])
    # first derivative: exact for degree <= 2 everywhere, the one-sided ends included
    assert np.allclose(central_difference(quad, dt), dquad, atol=1e-9)
    # second derivative: exact for degree <= 3 everywhere
    cubic = 1 - t + 2 * t**2 + 5 * t**3
    assert np.allclose(central_difference(cubic, dt, order=2), 4 + 30 * t, atol=1e-6)
    # a cubic's first derivative has the known interior truncation error a3 dt^2
    d = central_difference(t**3, dt)
    assert np.allclose(d[1:-1], 3 * t[1:-1] ** 2 + dt**2, atol=1e-12)
    assert derivative(cubic, 1 / dt, n=2) == pytest.approx(central_difference(cubic, dt, order=2))


@pytest.mark.parametrize("order", [1, 2])
def test_sine_derivatives_converge_at_second_order(order):
    errors = []
    for n in [50, 100, 200]:
        t = np.linspace(0.0, 1.0, n + 1)
        x = np.sin(2 * np.pi * 1.3 * t)
        w = 2 * np.pi * 1.3
        exact = w * np.cos(w * t) if order == 1 else -(w**2) * np.sin(w * t)
        d = central_difference(x, t[1] - t[0], order=order)
        errors.append((np.max(np.abs(d - exact)[1:-1]), np.max(np.abs(d - exact))))
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((rates > 1.8) & (rates < 2.3)), rates  # interior and ends alike


def test_central_difference_bad_input():
    with pytest.raises(ValueError, match="dt"):
        central_difference(np.zeros(10), 0.0)
    with pytest.raises(ValueError, match="order"):
        central_difference(np.zeros(10), 0.01, order=3)
    with pytest.raises(ValueError, match="at least 4"):
        central_difference(np.zeros(3), 0.01, order=2)
    with pytest.raises(ValueError, match="fs"):
        derivative(np.zeros(10), -100.0)


def test_spline_derivative_reproduces_quintics_and_follows_a_sine():
    t = np.linspace(0.0, 1.2, 61)
    p = np.polynomial.Polynomial([0.3, -1.0, 2.0, 0.5, -3.0, 1.5])
    x = np.column_stack([p(t), 2 * p(t)])
    for order in (1, 2, 3):
        expected = p.deriv(order)(t)
        d = spline_derivative(x, t, order=order)
        assert np.allclose(d[:, 0], expected, atol=1e-6 * np.max(np.abs(expected)))
        assert np.allclose(d[:, 1], 2 * expected, atol=2e-6 * np.max(np.abs(expected)))
    w = 2 * np.pi * 1.5
    v = spline_derivative(np.sin(w * t), t, order=1)
    assert np.max(np.abs(v - w * np.cos(w * t))) < 1e-3 * w
    # with smoothing the spline's residual sum of squares stays within s
    rng = np.random.default_rng(0)
    noisy = np.sin(w * t) + 0.01 * rng.standard_normal(len(t))
    fit = spline_derivative(noisy, t, order=0, s=len(t) * 0.01**2)
    assert np.sum((fit - noisy) ** 2) <= len(t) * 0.01**2 * (1 + 1e-3)


def test_spline_derivative_bad_input():
    t = np.linspace(0, 1, 20)
    with pytest.raises(ValueError, match="t must"):
        spline_derivative(np.zeros(20), t[::-1])
    with pytest.raises(ValueError, match="order"):
        spline_derivative(np.zeros(20), t, order=5)
    with pytest.raises(ValueError, match="s must"):
        spline_derivative(np.zeros(20), t, s=-1.0)
    with pytest.raises(ValueError, match="k must"):
        spline_derivative(np.zeros(20), t, k=7)


# --- the select_cutoff entry point ----------------------------------------------------------------


def _band_limited(seed, n=200, sigma=0.0):
    return band_limited(seed, n=n, sigma=sigma, fs=FS)


def test_select_cutoff_entry_point_matches_the_selectors():
    raw, _ = _band_limited(4, sigma=0.01)
    for method in ["sign_changes", "residual", "spectrum", "whiteness"]:
        assert select_cutoff(raw, FS, method) == cutoff_module.select_cutoff(raw, FS, method)
    f, result = select_cutoff(raw, FS, method="residual", full_output=True)
    assert f == result.cutoff
