"""Cubic smoothing spline chosen by generalized cross-validation, and its equivalent cut-off.

A comparison for the thesis's Butterworth filter: ``scipy.interpolate.make_smoothing_spline``
picks its own smoothing by GCV, and :func:`gcv_spline` measures the frequency at which that
smoother's gain is 0.5, the same definition as the uncorrected dual-pass Butterworth cut-off.
One of the selectors of :mod:`vaultlib.smoothing.cutoff` (``method="gcv"``), which re-exports
:func:`gcv_spline` and :class:`GCVSpline`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import interpolate, optimize

from vaultlib.smoothing.filters import _as_signal


@dataclass(frozen=True)
class GCVSpline:
    """Cubic smoothing spline chosen by GCV, with its equivalent cut-off."""

    cutoff: float  # Hz, where the spline's gain (transfer function) is 0.5
    lam: float  # the GCV smoothing parameter of make_smoothing_spline
    smoothed: np.ndarray  # (n,) the spline at the sample times
    spline: interpolate.BSpline  # the fitted spline (derivatives by .derivative())
    freqs: np.ndarray  # Hz, frequency grid of the gain
    gain: np.ndarray  # amplitude gain of the spline smoother at mid-record
    cutoff_continuous: float  # Hz, (lam dt)^(-1/4) / (2 pi), the continuous-limit value


def gcv_spline(x, /, t) -> GCVSpline:
    """Smoothing spline ``scipy.interpolate.make_smoothing_spline(t, x, lam=None)`` (GCV).

    The spline minimises sum (x_i - g(t_i))^2 + lam * integral g''(t)^2 dt, with lam chosen by
    generalized cross-validation. Its equivalent cut-off is defined as the frequency at which
    the smoother's amplitude gain is 0.5, measured numerically: the same spline is fitted to
    a unit impulse at mid-record, and the first crossing of 0.5 by the magnitude of that
    impulse response's (zero-padded) Fourier transform is interpolated. For uniform sampling
    at interval dt the continuous limit of the gain is 1 / (1 + lam dt (2 pi f)^4): the shape
    of the thesis's uncorrected dual-pass second-order Butterworth, whose gain is also 0.5 at
    its cut-off, so the two cut-offs are comparable. Non-uniform ``t`` uses the mean interval.
    GCV is run with time in samples: scipy searches lam in (0, n), which in seconds misses the
    GCV minimum (it then returns a nearly straight line); lam is reported in seconds^3.

    Parameters
    ----------
    x : array_like, shape (n,)
        The raw signal.
    t : array_like, shape (n,)
        Sample times (s), strictly increasing.
    """
    a = _as_signal(x, min_samples=5)
    if a.ndim != 1:
        raise ValueError(f"x must be a 1-D signal of shape (n,), got {a.shape}")
    tt = np.asarray(t, dtype=float)
    if tt.shape != a.shape or not np.all(np.diff(tt) > 0):
        raise ValueError(f"t must be strictly increasing with shape ({len(a)},)")
    dt = float(np.mean(np.diff(tt)))
    u = (tt - tt[0]) / dt  # GCV in sample units: scipy searches lam in (0, n), not scale-free
    lam_u = _gcv_lam(u, a, interpolate.make_smoothing_spline(u, a, lam=None)(u))
    lam = lam_u * dt**3  # the same smoother with t in seconds
    spline = interpolate.make_smoothing_spline(tt, a, lam=lam)
    impulse = np.zeros(len(a))
    impulse[len(a) // 2] = 1.0
    h = interpolate.make_smoothing_spline(u, impulse, lam=lam_u)(u)
    nfft = max(8192, 16 * len(a))
    gain = np.abs(np.fft.rfft(h, nfft))
    freqs = np.fft.rfftfreq(nfft, dt)
    below = gain <= 0.5
    if not below.any():
        cutoff = float("inf")  # lam so small that the spline interpolates
    else:
        i = int(np.argmax(below))
        cutoff = float(np.interp(0.5, gain[[i, i - 1]], freqs[[i, i - 1]]))
    f_cont = float(lam_u**-0.25 / (2 * np.pi * dt))
    return GCVSpline(cutoff, lam, spline(tt), spline, freqs, gain, f_cont)


def _gcv_lam(u, y, fitted) -> float:
    """The lam that make_smoothing_spline(u, y, lam=None) chose by GCV, from its fitted values.

    scipy does not return lam. The residual sum of squares grows monotonically with lam, so
    the lam reproducing the GCV fit's residual sum is found by root finding in log(lam), ``u``
    in samples, between the lams of continuous-limit cut-offs 10 and 1e-3 / n cycles a sample.
    """
    target = float(np.sum((y - fitted) ** 2))

    def excess(log_lam):
        g = interpolate.make_smoothing_spline(u, y, lam=float(np.exp(log_lam)))(u)
        return float(np.sum((y - g) ** 2)) - target

    lo, hi = (float(-4.0 * np.log(2 * np.pi * f)) for f in (10.0, 1e-3 / len(u)))
    if excess(lo) >= 0:
        return float(np.exp(lo))
    if excess(hi) <= 0:
        return float(np.exp(hi))
    return float(np.exp(optimize.brentq(excess, lo, hi, xtol=1e-9, rtol=1e-12)))
