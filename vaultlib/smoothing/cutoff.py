"""Cut-off frequency selectors for the dual-pass Butterworth filter of :mod:`vaultlib.smoothing`.

Each selector takes a 1-D signal sampled at ``fs`` (Hz), any sampling rate, and returns a
small frozen dataclass holding the chosen ``cutoff`` (Hz) and the diagnostics it came from:

* :func:`sign_change_cutoff` - Hamming's count of residual sign changes, as in the thesis;
* :func:`residual_analysis` - Winter's RMS residual against cut-off;
* :func:`power_spectrum_cutoff` - Winter & Wells: the frequency holding 99 % of the power;
* :func:`gcv_spline` - a cubic smoothing spline chosen by generalized cross-validation, and
  its equivalent cut-off (in :mod:`vaultlib.smoothing.gcv`, re-exported here);
* :func:`whiteness_cutoff` - the lowest cut-off whose residuals pass a Ljung-Box test.

:func:`select_cutoff` dispatches on ``method``. Residuals are ``raw - smoothed``. Unless said
otherwise the filter is ``butterworth(x, fs, f, order=2)`` without Winter's correction, the
thesis's filter; ``order`` and ``correct`` are passed through.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from vaultlib.smoothing.filters import _as_signal, _positive, butterworth
from vaultlib.smoothing.gcv import GCVSpline as GCVSpline  # re-exported
from vaultlib.smoothing.gcv import gcv_spline

METHODS = ("sign_changes", "residual", "spectrum", "gcv", "whiteness")
GRID_METHODS = ("sign_changes", "residual", "whiteness")  # the selectors that search a grid


def default_cutoffs(fs: float) -> np.ndarray:
    """The default grid of trial cut-offs: fs/100 to fs/4 in steps of fs/400 (1-25 Hz at 100 Hz)."""
    fs = _positive(fs, "fs")
    return np.linspace(fs / 100.0, fs / 4.0, 97)


def _prepare(x, fs, cutoffs, *, min_samples: int = 10):
    a = _as_signal(x, min_samples=min_samples)
    if a.ndim != 1:
        raise ValueError(f"x must be a 1-D signal of shape (n,), got {a.shape}")
    fs = _positive(fs, "fs")
    fc = default_cutoffs(fs) if cutoffs is None else np.asarray(cutoffs, dtype=float)
    if fc.ndim != 1 or fc.size < 2 or np.any(np.diff(fc) <= 0):
        raise ValueError("cutoffs must be a strictly increasing 1-D sequence of >= 2 values (Hz)")
    if fc[0] <= 0 or fc[-1] >= fs / 2:
        raise ValueError(f"cutoffs must lie in (0, fs/2) = (0, {fs / 2:g}) Hz")
    return a, fs, fc


def _residuals(a, fs, fc, order, correct):
    """Residuals raw - smoothed, one row per cut-off: (m, n) for a of (n,), (k, m, n) for (n, k).

    For (n, k) the filter runs once per cut-off over all k columns; column j's residuals are
    ``_residuals(a[:, j], ...)`` exactly (the filter treats columns independently), and each
    ``[j]`` is C-contiguous like the 1-D result.
    """
    if a.ndim == 1:
        return np.array([a - butterworth(a, fs, f, order=order, correct=correct) for f in fc])
    out = np.empty((a.shape[1], len(fc), a.shape[0]))
    for i, f in enumerate(fc):
        out[:, i, :] = (a - butterworth(a, fs, f, order=order, correct=correct)).T
    return out


def _first_crossing(fc, values, level, *, name: str) -> float:
    """Lowest cut-off where ``values`` (rising or falling through ``level``) reach it."""
    above = values >= level if values[0] < level else values <= level
    if not above.any() or above[0]:
        raise ValueError(
            f"the {name} does not cross {level:g} inside cutoffs [{fc[0]:g}, {fc[-1]:g}] Hz; "
            "extend the range of cutoffs"
        )
    i = int(np.argmax(above))
    v0, v1 = values[i - 1], values[i]
    return float(fc[i - 1] + (level - v0) / (v1 - v0) * (fc[i] - fc[i - 1]))


def sign_change_count(raw, smoothed, /) -> int | np.ndarray:
    """Number of sign changes between consecutive residuals ``raw - smoothed`` along axis 0.

    Exact zeros are skipped (they have no sign). For independent, symmetric noise the count is
    binomial(n - 1, 1/2): mean (n - 1)/2, standard deviation sqrt(n - 1)/2 (Hamming 1973).
    Returns an int for (n,) input, an int array of shape (k,) for (n, k).
    """
    r = _as_signal(raw, "raw", min_samples=2)
    s = _as_signal(smoothed, "smoothed")
    if s.shape != r.shape:
        raise ValueError(f"smoothed has shape {s.shape}, raw has shape {r.shape}")
    sign = np.sign(r - s).reshape(len(r), -1)
    counts = np.array([np.count_nonzero(np.diff(c[c != 0]) != 0) for c in sign.T])
    return int(counts[0]) if r.ndim == 1 else counts


@dataclass(frozen=True)
class SignChangeSelection:
    """Cut-off (Hz) where the residual sign-change count reaches the white-noise mean."""

    cutoff: float
    cutoffs: np.ndarray  # (m,) Hz
    counts: np.ndarray  # (m,) sign changes of the residual at each cut-off
    expected: float  # (n - 1)/2, the mean count for white residuals
    sd: float  # sqrt(n - 1)/2, its binomial standard deviation


def sign_change_cutoff(
    x, /, fs: float, cutoffs=None, *, order: int = 2, correct: bool = False
) -> SignChangeSelection:
    """The thesis's criterion: the lowest cut-off whose residuals change sign as often as noise.

    Too low a cut-off leaves signal in the residuals (long runs, few sign changes); too high a
    cut-off leaves only high-pass noise (more sign changes than white noise). The chosen
    cut-off is where the count first reaches (n - 1)/2, linearly interpolated on the grid.
    """
    a, fs, fc = _prepare(x, fs, cutoffs)
    return _sign_change_selection(len(a), fc, _residuals(a, fs, fc, order, correct))


def _sign_change_selection(n: int, fc, residuals) -> SignChangeSelection:
    """:func:`sign_change_cutoff` from the residuals (m, n) of a record of n samples."""
    counts = np.array([sign_change_count(r, 0 * r) for r in residuals])
    expected = (n - 1) / 2.0
    f = _first_crossing(fc, counts.astype(float), expected, name="sign-change count")
    return SignChangeSelection(f, fc, counts, expected, float(np.sqrt(n - 1) / 2.0))


@dataclass(frozen=True)
class ResidualAnalysis:
    """Winter's residual analysis: RMS residual against cut-off and its noise line."""

    cutoff: float  # Hz, where the residual curve falls to the intercept
    cutoffs: np.ndarray  # (m,) Hz
    rms: np.ndarray  # (m,) RMS residual, unit of x
    intercept: float  # the line's value at 0 Hz: an estimate of the noise RMS
    slope: float  # unit of x per Hz
    fit_range: tuple[float, float]  # Hz, the noise-dominated band the line is fitted to


def residual_analysis(
    x,
    /,
    fs: float,
    cutoffs=None,
    *,
    fit_range: tuple[float, float] | None = None,
    order: int = 2,
    correct: bool = False,
) -> ResidualAnalysis:
    """Winter's residual analysis (Biomechanics and Motor Control of Human Movement, sec. 3.4.4.4).

    The RMS residual R(f) = rms(x - butterworth(x, fs, f)) is computed for each cut-off. Above
    the signal's band the residual is noise only and falls almost linearly with f; a straight
    line fitted there (least squares on 20 cut-offs spread over ``fit_range``, default
    (fs/8, fs/4)) meets f = 0 at an estimate of the noise RMS, the intercept. The chosen
    cut-off is the lowest one where R(f) falls to the intercept: the signal distortion then
    equals the noise that the filter lets through.
    """
    a, fs, fc = _prepare(x, fs, cutoffs)
    fit = _fit_grid(fs, fit_range)
    at_fit, at_fc = (_residuals(a, fs, f, order, correct) for f in (fit, fc))
    return _residual_selection(fc, at_fc, fit, at_fit)


def _fit_grid(fs: float, fit_range) -> np.ndarray:
    """The 20 cut-offs (Hz) of :func:`residual_analysis`'s noise line."""
    lo, hi = (fs / 8.0, fs / 4.0) if fit_range is None else map(float, fit_range)
    if not 0 < lo < hi < fs / 2:
        raise ValueError(f"fit_range must satisfy 0 < low < high < fs/2, got ({lo:g}, {hi:g})")
    return np.linspace(lo, hi, 20)


def _residual_selection(fc, residuals, fit, fit_residuals) -> ResidualAnalysis:
    """:func:`residual_analysis` from the residuals (m, n) at ``fc`` and (20, n) at ``fit``."""
    slope, intercept = np.polyfit(fit, np.sqrt(np.mean(fit_residuals**2, axis=1)), 1)
    r = np.sqrt(np.mean(residuals**2, axis=1))
    f = _first_crossing(fc, r, intercept, name="RMS residual")
    fit_range = (float(fit[0]), float(fit[-1]))
    return ResidualAnalysis(f, fc, r, float(intercept), float(slope), fit_range)


@dataclass(frozen=True)
class SpectrumCutoff:
    """Frequency below which ``fraction`` of the detrended signal's power lies."""

    cutoff: float  # Hz, a harmonic of fs/n
    freqs: np.ndarray  # (h,) Hz, harmonics 1..n//2
    power: np.ndarray  # (h,) one-sided power of each harmonic (unit of x squared)
    cumulative: np.ndarray  # (h,) cumulative fraction of the power
    fraction: float


def power_spectrum_cutoff(
    x, /, fs: float, *, fraction: float = 0.99, detrend: str = "endpoints"
) -> SpectrumCutoff:
    """Winter & Wells (1978): the lowest harmonic below which ``fraction`` of the power lies.

    The record is treated as one period of a Fourier series (harmonics k fs/n). A linear trend
    is removed first, because a non-periodic record's end jump spreads power to every
    harmonic: ``detrend="endpoints"`` (default) subtracts the straight line through the first
    and last samples, so the periodic extension is continuous; ``"linear"`` subtracts the
    least-squares line. The mean is then removed, and the constant term is not counted.
    White noise spreads its power evenly up to fs/2, so the result rises with the noise level.
    """
    a = _as_signal(x, min_samples=4)
    if a.ndim != 1:
        raise ValueError(f"x must be a 1-D signal of shape (n,), got {a.shape}")
    fs = _positive(fs, "fs")
    if not 0 < fraction < 1:
        raise ValueError(f"fraction must be in (0, 1), got {fraction}")
    n = len(a)
    i = np.arange(n)
    if detrend == "endpoints":
        d = a - (a[0] + (a[-1] - a[0]) * i / (n - 1))
    elif detrend == "linear":
        d = a - np.polyval(np.polyfit(i, a, 1), i)
    else:
        raise ValueError(f"detrend must be 'endpoints' or 'linear', got {detrend!r}")
    d = d - d.mean()
    if np.max(np.abs(d)) <= 1e-12 * np.max(np.abs(a)):
        raise ValueError("x has no power after detrending (it is a straight line)")
    spectrum = np.abs(np.fft.rfft(d)) ** 2
    power = 2.0 * spectrum[1:]
    if n % 2 == 0:
        power[-1] /= 2.0  # the Nyquist term appears once
    cumulative = np.cumsum(power) / power.sum()
    freqs = np.fft.rfftfreq(n, 1.0 / fs)[1:]
    k = int(np.argmax(cumulative >= fraction - 1e-12))
    return SpectrumCutoff(float(freqs[k]), freqs, power, cumulative, float(fraction))


@dataclass(frozen=True)
class Whiteness:
    """Autocorrelation of a residual and two tests of whiteness."""

    lags: np.ndarray  # (h + 1,) 0..max_lag
    acf: np.ndarray  # (h + 1,) normalised autocorrelation, acf[0] = 1
    q: float  # Ljung-Box statistic over lags 1..max_lag
    pvalue: float  # P(chi2(max_lag) >= q): small means not white
    durbin_watson: float  # about 2 for white, < 2 positively, > 2 negatively correlated
    bound: float  # 1.96 / sqrt(n): the approximate 95 % band of one acf value of white noise


def whiteness(residual, /, *, max_lag: int | None = None) -> Whiteness:
    """Normalised autocorrelation of a 1-D residual, Ljung-Box Q and Durbin-Watson d.

    With e the residual minus its mean and r_k = sum e_t e_(t+k) / sum e_t^2,
    Q = n (n + 2) sum_(k=1..h) r_k^2 / (n - k), compared with chi2(h) (Ljung & Box 1978), and
    d = sum (e_t - e_(t-1))^2 / sum e_t^2, about 2 (1 - r_1). ``max_lag`` (h) defaults to
    min(10, n // 5).
    """
    e = _as_signal(residual, "residual", min_samples=4)
    if e.ndim != 1:
        raise ValueError(f"residual must be 1-D, got shape {e.shape}")
    n = len(e)
    h = min(10, n // 5) if max_lag is None else max_lag
    if int(h) != h or not 1 <= h <= n - 2:
        raise ValueError(f"max_lag must be an integer in [1, {n - 2}], got {max_lag}")
    h = int(h)
    e = e - e.mean()
    c0 = float(e @ e)
    if c0 <= 1e-300:
        raise ValueError("residual is constant: its autocorrelation is undefined")
    acf = np.array([1.0] + [float(e[:-k] @ e[k:]) / c0 for k in range(1, h + 1)])
    k = np.arange(1, h + 1)
    q = float(n * (n + 2) * np.sum(acf[1:] ** 2 / (n - k)))
    dw = float(np.sum(np.diff(e) ** 2) / c0)
    return Whiteness(np.arange(h + 1), acf, q, float(stats.chi2.sf(q, h)), dw, 1.96 / np.sqrt(n))


@dataclass(frozen=True)
class WhitenessSelection:
    """The cut-off whose residual looks white, by the Ljung-Box statistic."""

    cutoff: float  # Hz, a grid value
    cutoffs: np.ndarray  # (m,) Hz
    q: np.ndarray  # (m,) Ljung-Box statistic of the residual at each cut-off
    pvalue: np.ndarray  # (m,)
    durbin_watson: np.ndarray  # (m,)
    alpha: float
    rule: str  # "closest" or "lowest"
    white: bool  # whether the residual at the chosen cut-off passes at level alpha


def whiteness_cutoff(
    x,
    /,
    fs: float,
    cutoffs=None,
    *,
    rule: str = "closest",
    max_lag: int | None = None,
    alpha: float = 0.05,
    order: int = 2,
    correct: bool = False,
) -> WhitenessSelection:
    """The cut-off whose residual ``x - butterworth(x, fs, f)`` looks most like white noise.

    Below the signal's band the residual holds signal and is positively autocorrelated; above
    it the residual is high-pass filtered noise, negatively correlated at short lags (more so
    as the cut-off rises). ``rule="closest"`` (default) takes the cut-off of the grid with the
    smallest Ljung-Box Q; ``rule="lowest"`` takes the lowest cut-off whose residual passes the
    test at level ``alpha``, and raises ValueError if none does. Because a filter's residual is
    never exactly white, the test's power grows with n and long records may have no cut-off
    that passes: "lowest" suits short records, "closest" always answers.
    """
    a, fs, fc = _prepare(x, fs, cutoffs)
    if not 0 < alpha < 1:
        raise ValueError(f"alpha must be in (0, 1), got {alpha}")
    if rule not in ("closest", "lowest"):
        raise ValueError(f"rule must be 'closest' or 'lowest', got {rule!r}")
    residuals = _residuals(a, fs, fc, order, correct)
    return _whiteness_selection(fc, residuals, rule=rule, max_lag=max_lag, alpha=alpha)


def _whiteness_selection(fc, residuals, *, rule, max_lag, alpha) -> WhitenessSelection:
    """:func:`whiteness_cutoff` from the residuals (m, n) at ``fc``."""
    tests = [whiteness(r, max_lag=max_lag) for r in residuals]
    q = np.array([w.q for w in tests])
    p = np.array([w.pvalue for w in tests])
    dw = np.array([w.durbin_watson for w in tests])
    if rule == "closest":
        i = int(np.argmin(q))
    elif (p >= alpha).any():
        i = int(np.argmax(p >= alpha))
    else:
        raise ValueError(
            f"no cut-off in [{fc[0]:g}, {fc[-1]:g}] Hz leaves residuals that pass the Ljung-Box "
            f"test at alpha={alpha:g} (largest p-value {p.max():.3g}); use rule='closest'"
        )
    return WhitenessSelection(float(fc[i]), fc, q, p, dw, float(alpha), rule, bool(p[i] >= alpha))


def select_cutoff(x, /, fs: float, method: str, *, full_output: bool = False, **options):
    """Choose a Butterworth cut-off (Hz) for a 1-D signal ``x`` sampled at ``fs`` (Hz).

    Parameters
    ----------
    x : array_like, shape (n,)
        The raw signal, time along axis 0.
    fs : float
        Sampling rate (Hz).
    method : {"sign_changes", "residual", "spectrum", "gcv", "whiteness"}
        :func:`sign_change_cutoff`, :func:`residual_analysis`, :func:`power_spectrum_cutoff`,
        :func:`gcv_spline` (its equivalent cut-off; ``t = arange(n) / fs``) or
        :func:`whiteness_cutoff`.
    full_output : bool, keyword-only
        Also return the selector's result (its diagnostics).
    **options
        Keyword options of the selector (e.g. ``cutoffs``, ``fraction``, ``alpha``).

    Returns
    -------
    float, or (float, result) with ``full_output=True``

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(300) / 100.0
    >>> x = np.sin(2 * np.pi * 2.0 * t)
    >>> 1.5 <= select_cutoff(x, 100.0, "spectrum") <= 2.5
    True
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if method == "gcv":
        a = _as_signal(x)
        result = gcv_spline(a, np.arange(len(a)) / _positive(fs, "fs"), **options)
    else:
        selector = {
            "sign_changes": sign_change_cutoff,
            "residual": residual_analysis,
            "spectrum": power_spectrum_cutoff,
            "whiteness": whiteness_cutoff,
        }[method]
        result = selector(x, fs, **options)
    return (result.cutoff, result) if full_output else result.cutoff
