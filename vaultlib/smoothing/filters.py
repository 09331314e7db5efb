"""Zero-phase Butterworth smoothing and finite-difference derivatives.

The thesis (Gervais 1986, ch. III-IV) smoothed the generalized coordinates with a second-order
low-pass Butterworth filter run forward and then backward (zero phase, fourth order overall)
and differentiated the result with central differences. This module does the same with scipy.
What a cut-off costs when the noise-free truth is known (synthetic trials) is measured by
:mod:`vaultlib.smoothing.truth`, whose names (:func:`error_against_truth`, :class:`TruthError`,
:func:`oracle_cutoff`) are re-exported here.
The cut-off *selectors* (sign changes, residual analysis, spectrum, GCV spline, whiteness) live
in :mod:`vaultlib.smoothing.cutoff`; :func:`select_cutoff` here is a thin entry point to them.

Conventions: time along axis 0, ``x`` of shape (n,) or (n, k) (k coordinates); ``fs`` in Hz,
cut-offs in Hz, ``dt`` in s; inputs are never modified.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import interpolate, signal

PADTYPES = ("odd", "even", "constant", None)  # the edge extensions sosfiltfilt offers


def _as_signal(x, name: str = "x", *, min_samples: int = 1) -> np.ndarray:
    """A float copy of ``x`` checked to be (n,) or (n, k), finite, with enough samples."""
    a = np.array(x, dtype=float)
    if a.ndim not in (1, 2):
        raise ValueError(f"{name} must have shape (n,) or (n, k), got {a.shape}")
    bad = ~np.isfinite(a)
    if bad.any():
        where = np.argwhere(bad)[0]
        at = f"row {where[0]}" + (f", column {where[1]}" if a.ndim == 2 else "")
        raise ValueError(f"{name} contains NaN or inf at {at} (of shape {a.shape})")
    if a.shape[0] < min_samples:
        raise ValueError(f"{name} needs at least {min_samples} samples, got {a.shape[0]}")
    return a


def _positive(value, name: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be a positive number, got {value}")
    return value


def winter_correction(order: int, passes: int) -> float:
    """Winter's factor C = (2^(1/passes) - 1)^(1/(2 order)) for a multi-pass Butterworth.

    Passing a Butterworth filter of ``order`` over the data ``passes`` times multiplies the
    gain; dividing the pre-warped cut-off by C puts the -3 dB point of the combined response
    back at the requested frequency (Winter, *Biomechanics and Motor Control of Human
    Movement*, 4th ed., 2009, sec. 3.4.4.3). C = 1 for one pass; about 0.802 for order 2, two
    passes.
    """
    return (2.0 ** (1.0 / passes) - 1.0) ** (1.0 / (2.0 * order))


def butterworth_sos(
    fs: float, cutoff: float, *, order: int = 2, passes: int = 2, correct: bool = False
) -> np.ndarray:
    """Second-order sections of *one* pass of the low-pass filter :func:`butterworth` applies.

    ``scipy.signal.butter(order, f, fs=fs, output="sos")`` with f = ``cutoff``, or with
    ``correct=True`` the pre-warped corrected cut-off of :func:`butterworth`'s Notes. The
    combined response of the filter is ``sosfreqz(sos)`` raised to the power ``passes`` (in
    magnitude). Returns an array of shape (ceil(order / 2), 6).
    """
    fs = _positive(fs, "fs")
    cutoff = float(cutoff)
    if not (0.0 < cutoff < fs / 2.0):
        raise ValueError(f"cutoff must be in (0, fs/2) = (0, {fs / 2:g}) Hz, got {cutoff:g}")
    if int(order) != order or order < 1:
        raise ValueError(f"order must be a positive integer, got {order}")
    if passes not in (1, 2):
        raise ValueError(f"passes must be 1 or 2, got {passes}")
    design = cutoff
    if correct:
        c = winter_correction(int(order), passes)
        design = fs / np.pi * np.arctan(np.tan(np.pi * cutoff / fs) / c)
    return _butter_sos(int(order), float(design), fs).copy()


@functools.lru_cache(maxsize=1024)
def _butter_sos(order: int, cutoff: float, fs: float) -> np.ndarray:
    """``signal.butter(order, cutoff, fs=fs, output="sos")``, designed once per process.

    A filter is designed from three numbers only, and the cut-off searches and Monte Carlo of
    chapter 3 ask for the same few thousand times (the design costs about as much as the
    filtering of a film). The array is read-only; :func:`butterworth_sos` hands out copies.
    """
    sos = signal.butter(order, cutoff, btype="low", fs=fs, output="sos")
    sos.flags.writeable = False
    return sos


def butterworth(
    x,
    /,
    fs: float,
    cutoff: float,
    *,
    order: int = 2,
    passes: int = 2,
    correct: bool = False,
    padtype: str | None = "odd",
    padlen: int | None = None,
) -> np.ndarray:
    """Low-pass Butterworth filter along axis 0, dual pass (zero phase) by default.

    A thin wrapper over ``scipy.signal.butter(order, ..., output="sos")`` and
    ``scipy.signal.sosfiltfilt`` (``passes=2``) or ``sosfilt`` (``passes=1``).

    Parameters
    ----------
    x : array_like, shape (n,) or (n, k)
        Samples at the uniform rate ``fs``, time along axis 0 (any unit; returned in it).
    fs : float
        Sampling rate (Hz).
    cutoff : float
        Cut-off frequency (Hz), ``0 < cutoff < fs / 2``. With ``correct=False`` it is the
        -3 dB point of *one* pass, so the dual-pass gain there is 1/2 (-6 dB), as in the thesis.
    order : int, keyword-only
        Order of one pass (2 in the thesis; the dual pass is effectively of order 4).
    passes : {2, 1}, keyword-only
        2: forward and backward (zero phase); 1: forward only (phase lag; for comparison).
    correct : bool, keyword-only
        Apply Winter's multi-pass correction (:func:`winter_correction`) so that the
        *combined* response is -3 dB (gain 1/sqrt(2)) at ``cutoff``.
    padtype : {"odd", "even", "constant", None}, keyword-only
        Edge extension before the dual pass (see Notes).
    padlen : int or None, keyword-only
        Samples added at each end; None is scipy's default ``3 * (2 * sections + 1)``,
        9 for ``order=2``. The signal must be longer than ``padlen``.

    Returns
    -------
    ndarray, shape of ``x``
        The filtered signal (a new array).

    Notes
    -----
    Edge handling (the contact and flight phases are short, so the ends matter): before the
    dual pass, sosfiltfilt extends each end by ``padlen`` samples. ``"odd"`` (the default)
    reflects the signal through its end point, :math:`x_{-j} = 2 x_0 - x_j`, which keeps the
    end value and slope; ``"even"`` mirrors it (zero slope forced at the ends), ``"constant"``
    repeats the end value, and None does not pad. Each pass starts from the filter's steady
    state for a constant equal to its first sample (``sosfilt_zi``), so a signal with a slope
    at the end starts a transient that lasts a few times ``fs / cutoff`` samples. A line is
    passed unchanged only when ``padlen`` outlasts that transient; scipy's default padlen is
    shorter than it at the thesis's 6 Hz and 100 Hz, and leaves an end error proportional to
    the end slope (and larger ones in the derivatives). A ``padlen`` of about
    ``2 * fs / cutoff`` makes it negligible, when the record is longer than that. Compare
    against truth (:func:`vaultlib.smoothing.truth.error_against_truth`) to see what the ends
    cost. With ``passes=1`` there is no padding, only the steady-state start.

    The corrected cut-off is applied through the bilinear pre-warping,

    .. math:: f_a = \\frac{f_s}{\\pi} \\arctan\\left(\\frac{\\tan(\\pi f_c / f_s)}{C}\\right),
       \\qquad C = \\left(2^{1/p} - 1\\right)^{1/(2N)},

    so that the combined digital gain :math:`|H(f_c)|^p` is exactly :math:`1/\\sqrt{2}`.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(200) / 100.0
    >>> x = np.sin(2 * np.pi * 1.0 * t)
    >>> y = butterworth(x, 100.0, 6.0)
    >>> bool(np.max(np.abs(y - x)[20:-20]) < 1e-2)
    True
    """
    if padtype not in PADTYPES:
        raise ValueError(f"padtype must be one of {PADTYPES}, got {padtype!r}")
    if padlen is not None and (int(padlen) != padlen or padlen < 0):
        raise ValueError(f"padlen must be a non-negative integer or None, got {padlen}")
    sos = butterworth_sos(fs, cutoff, order=order, passes=passes, correct=correct)
    a = _as_signal(x)
    if passes == 1:
        zi = signal.sosfilt_zi(sos)
        zi = zi[:, :, None] * a[0] if a.ndim == 2 else zi * a[0]
        return signal.sosfilt(sos, a, axis=0, zi=zi)[0]
    ntaps = 2 * len(sos) + 1 - min(int((sos[:, 2] == 0).sum()), int((sos[:, 5] == 0).sum()))
    edge = 0 if padtype is None else (3 * ntaps if padlen is None else int(padlen))
    if a.shape[0] <= edge:
        raise ValueError(
            f"x has {a.shape[0]} samples along axis 0; the dual pass with padlen={edge} needs "
            f"at least {edge + 1} samples in the phase (pass a smaller padlen or padtype=None)"
        )
    return signal.sosfiltfilt(sos, a, axis=0, padtype=padtype, padlen=padlen)


def central_difference(x, /, dt: float, *, order: int = 1) -> np.ndarray:
    """First or second derivative along axis 0 by central differences.

    Parameters
    ----------
    x : array_like, shape (n,) or (n, k)
        Uniformly sampled signal, time along axis 0.
    dt : float
        Sampling interval (s).
    order : {1, 2}, keyword-only
        Derivative order.

    Returns
    -------
    ndarray, shape of ``x``
        The derivative, in the unit of ``x`` per s (``order=1``) or per s^2 (``order=2``).

    Notes
    -----
    Interior: :math:`(x_{i+1} - x_{i-1}) / 2\\Delta t` and
    :math:`(x_{i+1} - 2 x_i + x_{i-1}) / \\Delta t^2`, both second-order accurate. Ends:
    one-sided second-order formulas, :math:`(-3 x_0 + 4 x_1 - x_2) / 2\\Delta t` (via
    ``numpy.gradient(..., edge_order=2)``) and :math:`(2 x_0 - 5 x_1 + 4 x_2 - x_3) /
    \\Delta t^2` (mirrored at the last sample). First derivatives are exact for polynomials of
    degree <= 2, second derivatives for degree <= 3, at every sample.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(5) * 0.1
    >>> np.allclose(central_difference(t**2, 0.1), 2 * t)
    True
    """
    dt = _positive(dt, "dt")
    if order not in (1, 2):
        raise ValueError(f"order must be 1 or 2, got {order}")
    a = _as_signal(x, min_samples=order + 2)
    if order == 1:
        return np.gradient(a, dt, axis=0, edge_order=2)
    d2 = np.empty_like(a)
    d2[1:-1] = a[2:] - 2.0 * a[1:-1] + a[:-2]
    d2[0] = 2.0 * a[0] - 5.0 * a[1] + 4.0 * a[2] - a[3]
    d2[-1] = 2.0 * a[-1] - 5.0 * a[-2] + 4.0 * a[-3] - a[-4]
    return d2 / dt**2


def derivative(x, /, fs: float, *, n: int = 1) -> np.ndarray:
    """The ``n``-th derivative (n = 1, 2) along axis 0 by central differences at rate ``fs`` (Hz).

    The same as ``central_difference(x, 1 / fs, order=n)``; see there for the end formulas.
    """
    return central_difference(x, 1.0 / _positive(fs, "fs"), order=n)


def spline_derivative(x, /, t, *, order: int = 1, s: float = 0.0, k: int = 5) -> np.ndarray:
    """Derivative along axis 0 from a smoothing B-spline, for comparison with finite differences.

    A thin wrapper over ``scipy.interpolate.make_splrep`` (one spline per column).

    Parameters
    ----------
    x : array_like, shape (n,) or (n, k)
        Samples, time along axis 0.
    t : array_like, shape (n,)
        Sample times (s), strictly increasing (need not be uniform).
    order : int, keyword-only
        Derivative order, 0 <= order < k (0 returns the spline's values).
    s : float, keyword-only
        Smoothing condition: the sum of squared residuals per column may not exceed ``s``
        (0 interpolates; about ``n * sigma**2`` for noise of standard deviation sigma).
    k : int, keyword-only
        Spline degree (5, quintic, by default so that the acceleration is smooth).

    Returns
    -------
    ndarray, shape of ``x``
        The spline's ``order``-th derivative at ``t``.
    """
    if int(k) != k or not 1 <= k <= 5:
        raise ValueError(f"k must be an integer in 1..5, got {k}")
    if int(order) != order or not 0 <= order < k:
        raise ValueError(f"order must be an integer in 0..{k - 1}, got {order}")
    if s < 0:
        raise ValueError(f"s must be >= 0, got {s}")
    a = _as_signal(x, min_samples=k + 1)
    tt = np.asarray(t, dtype=float)
    if tt.shape != a.shape[:1] or not np.all(np.diff(tt) > 0):
        raise ValueError(f"t must be strictly increasing with shape ({a.shape[0]},)")
    cols = a.reshape(len(a), -1)
    out = np.column_stack(
        [interpolate.make_splrep(tt, c, k=int(k), s=float(s))(tt, nu=int(order)) for c in cols.T]
    )
    return out.reshape(a.shape)
