"""Tests of vaultlib.smoothing.cutoff: the cut-off selectors, on signals of known spectrum."""

import numpy as np
import pytest
from signals import F_TOP, FS, band_limited

from vaultlib.smoothing import butterworth, oracle_cutoff
from vaultlib.smoothing.cutoff import (
    METHODS,
    default_cutoffs,
    power_spectrum_cutoff,
    residual_analysis,
    select_cutoff,
    sign_change_count,
    sign_change_cutoff,
    whiteness,
    whiteness_cutoff,
)

# --- sign changes -----------------------------------------------------------------------------


def test_sign_change_count_simple_cases():
    assert sign_change_count(np.array([1.0, -1, 1, -1, 1]), np.zeros(5)) == 4
    assert sign_change_count(np.arange(1.0, 6.0), np.zeros(5)) == 0
    assert sign_change_count(np.array([1.0, 0, 2, 0, -1]), np.zeros(5)) == 1  # zeros skipped
    two = sign_change_count(np.column_stack([[1.0, -1, 1], [1.0, 2, 3]]), np.zeros((3, 2)))
    assert two.tolist() == [2, 0]


def test_sign_changes_of_white_noise_are_binomial():
    # independent symmetric residuals change sign with probability 1/2 at each step
    n = 124  # the thesis's trial 2, x1
    counts = np.array(
        [
            sign_change_count(np.random.default_rng(s).standard_normal(n), np.zeros(n))
            for s in range(400)
        ]
    )
    mean, sd = (n - 1) / 2, np.sqrt(n - 1) / 2
    assert abs(counts.mean() - mean) < 4 * sd / np.sqrt(len(counts))
    assert 0.8 < counts.std() / sd < 1.2  # sd of a sample sd of 400 draws is about 3.5 %
    one = sign_change_count(np.random.default_rng(99).standard_normal(2001), np.zeros(2001))
    assert abs(one - 1000) < 4 * np.sqrt(2000) / 2


def test_sign_change_cutoff_crosses_the_white_noise_count():
    x, truth = band_limited(0)
    sel = sign_change_cutoff(x, FS)
    assert sel.expected == (len(x) - 1) / 2
    assert sel.counts[0] < sel.expected < sel.counts[-1]
    i = np.searchsorted(sel.cutoffs, sel.cutoff)
    assert sel.counts[i - 1] < sel.expected <= sel.counts[i]
    # the residual count at the chosen cut-off is white-like
    r = x - butterworth(x, FS, sel.cutoff)
    assert abs(sign_change_count(r, 0 * r) - sel.expected) < 3 * sel.sd


# --- the selectors on signals of known spectrum ------------------------------------------------


@pytest.mark.parametrize("method", ["sign_changes", "residual", "gcv", "whiteness"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_selectors_pass_the_signal_and_land_near_the_oracle(method, seed):
    # Stated band: above the highest component (its gain is then more than 1/2) and within a
    # factor of two of the oracle cut-off that minimises the RMS position error against the
    # truth; on these seeds the selectors fall at about 0.65-1.2 times the oracle.
    for sigma in (0.005, 0.02):
        x, truth = band_limited(seed, sigma=sigma)
        best = oracle_cutoff(x, truth, FS, default_cutoffs(FS))
        chosen = select_cutoff(x, FS, method)
        assert F_TOP < chosen, (sigma, chosen)
        assert 0.5 * best <= chosen <= 2 * best, (sigma, chosen, best)


def test_residual_analysis_intercept_estimates_the_noise_rms():
    for seed, sigma in [(3, 0.005), (4, 0.02), (5, 0.05)]:
        x, truth = band_limited(seed, sigma=sigma, n=400)
        res = residual_analysis(x, FS)
        noise_rms = np.sqrt(np.mean((x - truth) ** 2))
        # the line through the noise-only part extrapolates to the noise RMS at 0 Hz
        assert abs(res.intercept / noise_rms - 1) < 0.1
        assert res.slope < 0
        i = np.searchsorted(res.cutoffs, res.cutoff)
        assert res.rms[i - 1] > res.intercept >= res.rms[i]


def test_more_noise_means_a_lower_cutoff():
    for method in ("sign_changes", "residual", "gcv"):
        low, high = (select_cutoff(band_limited(6, sigma=s)[0], FS, method) for s in (0.003, 0.05))
        assert high < low


def test_power_spectrum_finds_the_highest_component():
    for seed in (0, 1):
        x, _ = band_limited(seed, sigma=0.005, n=250)
        res = power_spectrum_cutoff(x, FS)
        harmonic = FS / len(x)
        # F_TOP lies between harmonics of fs/n: its power leaks to the neighbouring ones
        assert F_TOP - harmonic <= res.cutoff <= F_TOP + 2 * harmonic
        assert res.cumulative[np.searchsorted(res.freqs, res.cutoff)] >= 0.99
        # a least-squares line leaves the ends apart: the jump leaks power upwards
        assert power_spectrum_cutoff(x, FS, detrend="linear").cutoff >= res.cutoff
    # a 0.5 % fraction holds nothing but the lowest component
    assert power_spectrum_cutoff(x, FS, fraction=0.005).cutoff < 1.2 + harmonic


def test_power_spectrum_parseval_and_noise():
    x, _ = band_limited(7, sigma=0.2, n=256)
    res = power_spectrum_cutoff(x, FS)
    i = np.arange(len(x))
    d = x - (x[0] + (x[-1] - x[0]) * i / (len(x) - 1))
    assert np.isclose(res.power.sum(), len(x) * np.sum((d - d.mean()) ** 2))
    assert res.cumulative[-1] == pytest.approx(1.0)
    # white noise spreads power up to fs/2: strong noise pushes the 99 % frequency up
    quiet = power_spectrum_cutoff(band_limited(7, sigma=0.001, n=256)[0], FS).cutoff
    assert res.cutoff > quiet


# --- whiteness --------------------------------------------------------------------------------


def test_whiteness_of_white_noise_and_of_a_correlated_process():
    rng = np.random.default_rng(10)
    n = 500
    e = rng.standard_normal(n)
    w = whiteness(e)
    assert w.acf[0] == 1.0 and len(w.acf) == 11
    assert np.mean(np.abs(w.acf[1:]) < w.bound) >= 0.8
    assert abs(w.durbin_watson - 2) < 4 * 2 / np.sqrt(n)
    assert w.pvalue > 0.01
    ar = np.zeros(n)  # AR(1), phi = 0.8: r_k = 0.8^k, d = 2 (1 - 0.8)
    for k in range(1, n):
        ar[k] = 0.8 * ar[k - 1] + e[k]
    a = whiteness(ar, max_lag=5)
    assert np.allclose(a.acf[1:4], 0.8 ** np.arange(1, 4), atol=0.1)
    assert a.durbin_watson == pytest.approx(0.4, abs=0.1)
    assert a.pvalue < 1e-10
    for z in (e, ar):  # d = 2 (1 - r_1) up to end terms of order 1/n
        r = whiteness(z)
        assert r.durbin_watson == pytest.approx(2 * (1 - r.acf[1]), abs=0.02)


def test_whiteness_cutoff_rules():
    x, _ = band_limited(11, sigma=0.02)
    closest = whiteness_cutoff(x, FS)
    assert closest.q[np.searchsorted(closest.cutoffs, closest.cutoff)] == closest.q.min()
    lowest = whiteness_cutoff(x, FS, rule="lowest")
    assert (
        lowest.white
        and lowest.pvalue[: np.searchsorted(lowest.cutoffs, lowest.cutoff)].max() < 0.05
    )
    if closest.white:
        assert lowest.cutoff <= closest.cutoff
    with pytest.raises(ValueError, match="rule='closest'"):
        whiteness_cutoff(x, FS, rule="lowest", alpha=0.9999)


# --- the dispatcher and any sampling rate -----------------------------------------------------


@pytest.mark.parametrize("method", METHODS)
def test_select_cutoff_scales_with_the_sampling_rate(method):
    # the same samples declared at twice the rate: every selector's answer doubles
    x, _ = band_limited(12, sigma=0.01)
    f1, r1 = select_cutoff(x, FS, method, full_output=True)
    f2 = select_cutoff(x, 2 * FS, method=method)
    assert isinstance(f1, float) and f1 == r1.cutoff
    assert f2 == pytest.approx(2 * f1, rel=1e-5)


def test_selector_bad_input():
    x, _ = band_limited(0)
    with pytest.raises(ValueError, match="method"):
        select_cutoff(x, FS, "signs")
    with pytest.raises(ValueError, match="1-D"):
        select_cutoff(np.column_stack([x, x]), FS, "residual")
    with pytest.raises(ValueError, match="1-D"):
        select_cutoff(np.column_stack([x, x]), FS, "gcv")
    with pytest.raises(ValueError, match="fs"):
        select_cutoff(x, 0.0, "sign_changes")
    with pytest.raises(ValueError, match="increasing"):
        residual_analysis(x, FS, [6.0, 5.0, 7.0])
    with pytest.raises(ValueError, match="cutoffs must lie"):
        sign_change_cutoff(x, FS, [4.0, 50.0])
    with pytest.raises(ValueError, match="fit_range"):
        residual_analysis(x, FS, fit_range=(20.0, 10.0))
    with pytest.raises(ValueError, match="extend the range"):
        residual_analysis(x, FS, np.linspace(30.0, 40.0, 11))
    with pytest.raises(ValueError, match="extend the range"):
        sign_change_cutoff(x, FS, np.linspace(0.5, 1.0, 6))
    with pytest.raises(ValueError, match="at least 10"):
        sign_change_cutoff(x[:9], FS)
    with pytest.raises(ValueError, match="fraction"):
        power_spectrum_cutoff(x, FS, fraction=1.0)
    with pytest.raises(ValueError, match="detrend"):
        power_spectrum_cutoff(x, FS, detrend="mean")
    with pytest.raises(ValueError, match="straight line"):
        power_spectrum_cutoff(np.linspace(0, 1, 50), FS)
    with pytest.raises(ValueError, match="max_lag"):
        whiteness(x, max_lag=0)
    with pytest.raises(ValueError, match="constant"):
        whiteness(np.ones(20))
    with pytest.raises(ValueError, match="alpha"):
        whiteness_cutoff(x, FS, alpha=0.0)
    bad = x.copy()
    bad[33] = np.nan
    with pytest.raises(ValueError, match="row 33"):
        select_cutoff(bad, FS, "spectrum")
    with pytest.raises(ValueError, match="smoothed has shape"):
        sign_change_count(x, x[:-1])
