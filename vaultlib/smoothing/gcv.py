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
from scipy import interpolate, linalg, optimize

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
    return _gcv_spline(a, tt, _sample_bands(tt))


def _sample_bands(t: np.ndarray) -> _SplineBands:
    """The spline bands of :func:`gcv_spline` for sample times ``t`` (s): time in samples."""
    return _SplineBands((t - t[0]) / float(np.mean(np.diff(t))))


def _gcv_spline(a: np.ndarray, tt: np.ndarray, bands: _SplineBands) -> GCVSpline:
    """:func:`gcv_spline` of a checked record ``a`` at times ``tt`` with ``_sample_bands(tt)``."""
    dt = float(np.mean(np.diff(tt)))
    # GCV with time in samples (bands.x = u): scipy searches lam in (0, n), not scale-free
    lam_u = _gcv_lam(bands, a, bands.fit(a, bands.gcv(a)))  # make_smoothing_spline(u, a)(u)
    lam = lam_u * dt**3  # the same smoother with t in seconds
    spline = interpolate.make_smoothing_spline(tt, a, lam=lam)
    impulse = np.zeros(len(a))
    impulse[len(a) // 2] = 1.0
    h = bands.fit(impulse, lam_u)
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


def _gcv_lam(bands: _SplineBands, y, fitted) -> float:
    """The lam that make_smoothing_spline(u, y, lam=None) chose by GCV, from its fitted values.

    scipy does not return lam. The residual sum of squares grows monotonically with lam, so
    the lam reproducing the GCV fit's residual sum is found by root finding in log(lam), ``u``
    (``bands.x``) in samples, between the lams of continuous-limit cut-offs 10 and 1e-3 / n
    cycles a sample.
    """
    target = float(np.sum((y - fitted) ** 2))

    def excess(log_lam):
        g = bands.fit(y, float(np.exp(log_lam)))
        return float(np.sum((y - g) ** 2)) - target

    lo, hi = (float(-4.0 * np.log(2 * np.pi * f)) for f in (10.0, 1e-3 / len(bands.x)))
    if excess(lo) >= 0:
        return float(np.exp(lo))
    if excess(hi) <= 0:
        return float(np.exp(hi))
    return float(np.exp(optimize.brentq(excess, lo, hi, xtol=1e-9, rtol=1e-12)))


class _SplineBands:
    """The lam-free part of ``make_smoothing_spline(x, y, lam=lam)``, built once for many fits.

    ``fit(y, lam)`` equals ``scipy.interpolate.make_smoothing_spline(x, y, lam=lam)(x)`` and
    ``gcv(y)`` the lam that ``make_smoothing_spline(x, y)`` chooses, bit for bit
    (``tests/smoothing/test_gcv.py`` checks both): the design and penalty bands of the natural
    cubic spline basis (unit weights) and the GCV criterion are scipy's own steps, in the same
    floating-point order (scipy 1.15-1.17, ``scipy/interpolate/_bsplines.py``, BSD licence),
    with the bands and their products made once and scipy's loops over the samples done on
    whole rows or on Python floats. scipy makes the bands again for every fit, about 20 times
    the cost of the banded solve; :func:`_gcv_lam`'s root finding fits a record some 15 times
    and the GCV search evaluates its criterion some 18 times.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Abscissas, strictly increasing, n >= 5.
    """

    def __init__(self, x: np.ndarray):
        x = self.x = np.ascontiguousarray(x, dtype=float)
        n = len(x)
        t = self.t = np.r_[[x[0]] * 3, x, [x[-1]] * 3]
        b = interpolate.BSpline.design_matrix(x, t, 3)
        X = np.zeros((5, n))  # the design matrix in the basis of natural splines
        for i in range(1, 4):
            X[i, 2:-2] = b[i : i - 4, 3:-3][np.diag_indices(n - 4)]
        X[1, 1] = b[0, 0]
        X[2, :2] = ((x[2] + x[1] - 2 * x[0]) * b[0, 0], b[1, 1] + b[1, 2])
        X[3, :2] = ((x[2] - x[0]) * b[1, 1], b[2, 2])
        X[1, -2:] = (b[-3, -3], (x[-1] - x[-3]) * b[-2, -2])
        X[2, -2:] = (b[-2, -3] + b[-2, -2], (2 * x[-1] - x[-2] - x[-3]) * b[-1, -1])
        X[3, -2] = b[-1, -1]
        w = np.ones(n)
        wE = np.zeros((5, n))  # the penalty matrix divided by the weights
        wE[2:, 0] = _divided_difference(x[:3]) / w[:3]
        wE[1:, 1] = _divided_difference(x[:4]) / w[:4]
        for j in range(2, n - 2):
            wE[:, j] = (
                (x[j + 2] - x[j - 2]) * _divided_difference(x[j - 2 : j + 3]) / w[j - 2 : j + 3]
            )
        wE[:-1, -2] = -_divided_difference(x[-4:]) / w[-4:]
        wE[:-2, -1] = _divided_difference(x[-3:]) / w[-3:]
        wE *= 6
        self._X, self._wE = X, wE
        self._XtWX, self._XtE = _banded_xtwy(X, w, X), _banded_xtwy(X, w, wE)

    def fit(self, y, lam: float) -> np.ndarray:
        """The smoothing spline of ``y`` (n,) with parameter ``lam``, at ``x``, shape (n,)."""
        y = np.ascontiguousarray(y, dtype=float)
        c, t = linalg.solve_banded((2, 2), self._X + lam * self._wE, y), self.t
        c0, c1, cm0, cm1 = c[0:1], c[1:2], c[-1:-2:-1], c[-2:-3:-1]  # as scipy keeps them
        c_ = np.r_[
            c0 * (t[5] + t[4] - 2 * t[3]) + c1,
            c0 * (t[5] - t[3]) + c1,
            c[1:-1],
            cm0 * (t[-4] - t[-6]) + cm1,
            cm0 * (2 * t[-4] - t[-5] - t[-6]) + cm1,
        ]
        return interpolate.BSpline.construct_fast(t, c_, 3)(self.x)

    def gcv(self, y) -> float:
        """The lam of least generalized cross-validation for ``y`` (n,), searched in (0, n)."""
        y = np.ascontiguousarray(y, dtype=float)
        n = len(self.x)
        est = optimize.minimize_scalar(self._gcv, bounds=(0, n), method="Bounded", args=(y,))
        if not est.success:
            raise ValueError(f"Unable to find minimum of the GCV function: {est.message}")
        return est.x

    def _gcv(self, lam, y) -> float:
        """The GCV criterion at ``lam``: mean squared residual / (1 - tr(A) / n)^2."""
        X, wE, XtWX = self._X, self._wE, self._XtWX
        n = X.shape[1]
        c = linalg.solve_banded((2, 2), X + lam * wE, y)
        res = np.zeros(n)
        tmp = wE * c
        for j in range(5):  # res[i] = sum over j of tmp[j, i + 2 - j], j rising
            lo, hi = max(0, j - 2), min(n, n + j - 2)
            res[lo:hi] += tmp[j, lo + 2 - j : hi + 2 - j]
        numer = np.linalg.norm(lam * res) ** 2 / n
        try:
            tr = _banded_inverse(XtWX + lam * self._XtE) * XtWX
        except linalg.LinAlgError:
            raise ValueError("Seems like the problem is ill-posed") from None
        tr[:-1] *= 2
        return numer / (1 - sum(sum(tr)) / n) ** 2


def _banded_xtwy(X: np.ndarray, w: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """The 4 unique bands (4, n) of the symmetric X^T W Y of two 5-banded (5, n) matrices."""
    WY = np.copy(Y)
    WY[2] *= w
    for i in range(2):
        WY[i, 2 - i :] *= w[: -2 + i]
        WY[3 + i, : -1 - i] *= w[1 + i :]
    n = X.shape[1]
    res = np.zeros((4, n))
    for j in range(4):  # scipy's sum(X[j:, i] * WY[:5 - j, i + j]), from 0, row by row
        acc = np.zeros(n - j)
        for r in range(5 - j):
            acc = acc + X[j + r, : n - j] * WY[r, j:]
        res[-j - 1, j:] = acc
    return res


def _banded_inverse(A: np.ndarray) -> np.ndarray:
    """The 3 central bands of the inverse of the banded (4, n) A = U^T D^-1 U; row 0 zeros.

    Hutchinson and de Hoog (1985), as scipy computes them, the recursion on Python floats.
    """
    U = linalg.cholesky_banded(A)
    for i in range(2, 5):
        U[-i, i - 1 :] /= U[-1, : -i + 1]
    D = (1.0 / (U[-1]) ** 2).tolist()
    U[-1] /= U[-1]
    u = U.tolist()
    n = U.shape[1]
    b = [[0.0] * n for _ in range(4)]
    # scipy's terms u[-k - 1][i + k] * b[-|k - j| - 1][i + min(k, j) + |k - j|], k = 1..reach
    terms = {
        (reach, j): [(u[-k - 1], k, b[-abs(k - j) - 1], max(k, j)) for k in range(1, reach + 1)]
        for reach in range(3)
        for j in range(reach + 1)
    }
    for i in range(n - 1, max(n - 4, -1), -1):  # the last rows: fewer than 3 terms
        reach = min(3, n - i - 1)
        for j in range(reach, -1, -1):
            total = 0.0
            for uk, k, bk, m in terms[reach, j]:
                total -= uk[i + k] * bk[i + m]
            if j == 0:
                b[-1][i] = total + D[i]
            else:
                b[-j - 1][i + j] = total
    u0, u1, u2 = u[0], u[1], u[2]
    b0, b1, b2, b3 = b
    for i in range(n - 4, -1, -1):  # terms[3, j] for j = 3, 2, 1, 0, written out
        a1, a2, a3 = u2[i + 1], u1[i + 2], u0[i + 3]
        b0[i + 3] = 0.0 - a1 * b1[i + 3] - a2 * b2[i + 3] - a3 * b3[i + 3]
        b1[i + 2] = 0.0 - a1 * b2[i + 2] - a2 * b3[i + 2] - a3 * b2[i + 3]
        b2[i + 1] = 0.0 - a1 * b3[i + 1] - a2 * b2[i + 2] - a3 * b1[i + 3]
        b3[i] = 0.0 - a1 * b2[i + 1] - a2 * b1[i + 2] - a3 * b0[i + 3] + D[i]
    out = np.array(b)
    out[0] = 0.0
    return out


def _divided_difference(x: np.ndarray) -> np.ndarray:
    """The coefficients 1 / prod_(k != i) (x_i - x_k) of a divided difference (scipy's steps)."""
    res = np.empty_like(x)
    for i in range(len(x)):
        pp = 1.0
        for k in range(len(x)):
            if k != i:
                pp *= x[i] - x[k]
        res[i] = 1.0 / pp
    return res
