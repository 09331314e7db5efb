"""What a cut-off costs when the noise-free truth is known (synthetic trials).

:func:`error_against_truth` smooths a noisy signal with the dual-pass Butterworth filter of
:mod:`vaultlib.smoothing` at each cut-off of a grid and measures the RMS error of the position,
velocity or acceleration against the truth (:func:`errors_against_truth`: several derivatives
from one filtering per cut-off); :func:`oracle_cutoff` is the grid's best cut-off,
the yardstick the cut-off selectors of :mod:`vaultlib.smoothing.cutoff` are judged by. The names are
re-exported by :mod:`vaultlib.smoothing`. Time along axis 0; inputs are never modified.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vaultlib.smoothing.filters import _as_signal, _positive, butterworth, central_difference


@dataclass(frozen=True)
class TruthError:
    """RMS error against the noise-free truth as a function of cut-off.

    Attributes
    ----------
    cutoffs : ndarray, shape (m,)
        Cut-offs tried (Hz).
    rms : ndarray, shape (m,) or (m, k)
        RMS error of the smoothed (and differentiated) signal per cut-off and column, in the
        unit of ``x`` per s**derivative.
    derivative : int
        0 position, 1 velocity, 2 acceleration.
    oracle : float or ndarray, shape (k,)
        The cut-off of the grid with the smallest RMS error, per column.
    """

    cutoffs: np.ndarray
    rms: np.ndarray
    derivative: int
    oracle: float | np.ndarray


def error_against_truth(
    raw,
    truth,
    /,
    fs: float,
    cutoffs,
    *,
    derivative: int = 0,
    trim: int = 0,
    order: int = 2,
    correct: bool = False,
    padtype: str | None = "odd",
    padlen: int | None = None,
) -> TruthError:
    """RMS error of smoothed position, velocity or acceleration against the truth, per cut-off.

    Parameters
    ----------
    raw, truth : array_like, shape (n,) or (n, k)
        Noisy and noise-free samples of the same signal at rate ``fs``, time along axis 0.
    fs : float
        Sampling rate (Hz).
    cutoffs : array_like, shape (m,)
        Cut-offs to try (Hz), each in (0, fs/2).
    derivative : {0, 1, 2}, keyword-only
        Compare positions (0), velocities (1) or accelerations (2). Both the smoothed raw
        signal and the truth are differentiated with
        :func:`vaultlib.smoothing.central_difference`, so the error
        measures smoothing and noise, not the truncation error of the difference formula.
    trim : int, keyword-only
        Samples left out of the RMS at each end (0: the whole record, ends included).
    order, correct, padtype, padlen
        Passed to :func:`vaultlib.smoothing.butterworth`.

    Returns
    -------
    TruthError
        The RMS error for every cut-off and column, and the oracle cut-off (grid argmin).
    """
    if derivative not in (0, 1, 2):
        raise ValueError(f"derivative must be 0, 1 or 2, got {derivative}")
    options = dict(trim=trim, order=order, correct=correct, padtype=padtype, padlen=padlen)
    return errors_against_truth(raw, truth, fs, cutoffs, derivatives=(derivative,), **options)[0]


def errors_against_truth(
    raw,
    truth,
    /,
    fs: float,
    cutoffs,
    *,
    derivatives=(0, 1, 2),
    trim: int = 0,
    order: int = 2,
    correct: bool = False,
    padtype: str | None = "odd",
    padlen: int | None = None,
) -> tuple[TruthError, ...]:
    """:func:`error_against_truth` for several derivatives, filtering once per cut-off.

    Parameters
    ----------
    raw, truth, fs, cutoffs, trim, order, correct, padtype, padlen
        As for :func:`error_against_truth`.
    derivatives : sequence of {0, 1, 2}, keyword-only
        The derivatives compared (0 position, 1 velocity, 2 acceleration).

    Returns
    -------
    tuple of TruthError
        One per derivative, in the given order, each equal to
        ``error_against_truth(raw, truth, fs, cutoffs, derivative=d, ...)``.
    """
    derivatives = tuple(derivatives)
    if not derivatives or any(d not in (0, 1, 2) for d in derivatives):
        raise ValueError(f"derivatives must be a non-empty sequence of 0, 1, 2; got {derivatives}")
    r = _as_signal(raw, "raw", min_samples=4)
    tr = _as_signal(truth, "truth")
    if tr.shape != r.shape:
        raise ValueError(f"truth has shape {tr.shape}, raw has shape {r.shape}")
    fc = np.atleast_1d(np.asarray(cutoffs, dtype=float))
    if fc.ndim != 1 or fc.size == 0:
        raise ValueError("cutoffs must be a non-empty 1-D sequence of frequencies (Hz)")
    if int(trim) != trim or trim < 0 or 2 * trim >= len(r):
        raise ValueError(f"trim must be an integer in [0, {(len(r) - 1) // 2}], got {trim}")
    dt = 1.0 / _positive(fs, "fs")

    def diff(a, derivative):
        return a if derivative == 0 else central_difference(a, dt, order=derivative)

    keep = slice(int(trim), len(r) - int(trim))
    targets = [diff(tr, d)[keep] for d in derivatives]
    rms = [[] for _ in derivatives]
    for f in fc:
        y = butterworth(r, fs, f, order=order, correct=correct, padtype=padtype, padlen=padlen)
        for d, target, out in zip(derivatives, targets, rms, strict=True):
            out.append(np.sqrt(np.mean((diff(y, d)[keep] - target) ** 2, axis=0)))
    errors = []
    for d, values in zip(derivatives, rms, strict=True):
        values = np.array(values)
        best = fc[np.argmin(values, axis=0)]
        errors.append(TruthError(fc, values, int(d), float(best) if np.ndim(best) == 0 else best))
    return tuple(errors)


def oracle_cutoff(raw, truth, /, fs: float, cutoffs, **options) -> float | np.ndarray:
    """The cut-off of ``cutoffs`` (Hz) closest to the truth in RMS, per column.

    ``error_against_truth(raw, truth, fs, cutoffs, **options).oracle``: a float for 1-D input,
    an array of shape (k,) for (n, k). Options as in :func:`error_against_truth`.
    """
    return error_against_truth(raw, truth, fs, cutoffs, **options).oracle
