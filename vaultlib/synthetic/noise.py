"""The digitizing-error model of the synthetic reconstruction, and its calibration.

The thesis reports a digitizing error of +/-8.75 mm per point, of which +/-2.59 mm is
precision (the scatter of repeated digitizing of the same frame). It is read here as two
independent parts, for every joint and axis:

* precision: white noise, standard deviation 2.59 mm, independent frame to frame;
* the rest, sqrt(8.75^2 - 2.59^2) = 8.36 mm: a slowly varying error (marker drift on skin and
  clothing, the joint centre estimated from the outline, lens and film-plane distortion), modelled
  as white noise low-passed by the zero-phase 2nd-order Butterworth filter of
  :func:`vaultlib.smoothing.butterworth` with cut-off ``SLOW_CUTOFF_HZ`` and rescaled to that
  standard deviation,

so that the total standard deviation per point is 8.75 mm. The slow part's cut-off, 3 Hz, is
below the lowest smoothing cut-off the thesis tried (4 Hz): it is the systematic error that
smoothing cannot remove. :func:`calibrate_slow_cutoff` checks it against the thesis's residual
sign changes of trial 2's x1 (37, 67, 77 at 4, 6, 8 Hz): over 1-4 Hz the mean counts change
by one or two, so the sign changes hardly constrain it. They stay far below the thesis's
(means over 20 seeds about 9, 20, 40; the committed trial 2 gives 13, 29, 43): with 2.59 mm
of white error the residuals of the reconstruction are dominated by the part of the true
wrist motion that the filters remove (the wrist whirls round the CM in the salto; the
noise-free truth alone gives 7, 11, 13). The thesis's counts need residuals dominated by
frame-to-frame error: more white error than 2.59 mm, or a smoother true x1 than this
reconstruction's.
"""

from __future__ import annotations

import numpy as np

from vaultlib.smoothing import butterworth
from vaultlib.smoothing.cutoff import sign_change_count

PRECISION_M = 0.00259  # white (precision) part of the digitizing error (m), thesis Ch. IV
TOTAL_M = 0.00875  # total digitizing error per point (m), thesis Ch. IV
SLOW_CUTOFF_HZ = 3.0  # cut-off of the slowly varying part (Hz), below the 4 Hz smoothing
_PAD = 200  # frames generated on each side so that the slow part has no filter edge


def _lowpass(x: np.ndarray, cutoff: float, fs: float) -> np.ndarray:
    """The thesis's dual-pass 2nd-order Butterworth along axis 0, for (n, ...) arrays."""
    return butterworth(x.reshape(len(x), -1), fs, cutoff).reshape(x.shape)


def slow_gain(cutoff: float, fs: float) -> float:
    """Standard deviation of unit white noise after the zero-phase low-pass (-)."""
    impulse = np.zeros(4 * _PAD + 1)
    impulse[2 * _PAD] = 1.0
    return float(np.sqrt((_lowpass(impulse, cutoff, fs) ** 2).sum()))


def digitize(
    truth_joints,
    rng: np.random.Generator,
    *,
    fs: float = 100.0,
    precision: float = PRECISION_M,
    total: float = TOTAL_M,
    slow_cutoff: float = SLOW_CUTOFF_HZ,
) -> np.ndarray:
    """Add the digitizing error to true joint positions.

    Parameters
    ----------
    truth_joints : array_like, shape (n, 6, 2)
        True joint positions (m), time along axis 0.
    rng : numpy.random.Generator
        Source of the random draws (pass a seeded generator for reproducible files).
    fs : float, keyword-only
        Frame rate (frames/s).
    precision, total : float, keyword-only
        Standard deviations (m) of the white part and of the whole error; total >= precision.
    slow_cutoff : float, keyword-only
        Cut-off (Hz) of the slowly varying part, below fs / 2.

    Returns
    -------
    ndarray, shape (n, 6, 2)
        Digitized positions (m): truth + white + slow error. The input is not modified.

    Examples
    --------
    >>> truth = np.zeros((124, 6, 2))
    >>> err = digitize(truth, np.random.default_rng(1))
    >>> bool(0.006 < err.std() < 0.011)
    True
    """
    x = np.asarray(truth_joints, dtype=float)
    if x.ndim != 3 or x.shape[1:] != (6, 2):
        raise ValueError(f"truth_joints must have shape (n, 6, 2), got {x.shape}")
    if not 0 <= precision <= total:
        raise ValueError(f"need 0 <= precision <= total, got precision={precision}, total={total}")
    if not 0 < slow_cutoff < fs / 2:
        raise ValueError(f"slow_cutoff must be in (0, fs/2) = (0, {fs / 2}) Hz, got {slow_cutoff}")
    n = len(x)
    white = rng.normal(0.0, precision, size=x.shape)
    raw = rng.normal(0.0, 1.0, size=(n + 2 * _PAD, 6, 2))
    slow = _lowpass(raw, slow_cutoff, fs)[_PAD : _PAD + n] / slow_gain(slow_cutoff, fs)
    return x + white + np.sqrt(total**2 - precision**2) * slow


def residual_sign_changes(x, /, fs: float, cutoffs=(4.0, 6.0, 8.0)) -> np.ndarray:
    """Sign changes of x - smooth(x) for the thesis's dual-pass 2nd-order Butterworth filters.

    :func:`vaultlib.smoothing.cutoff.sign_change_count` of the residual of
    :func:`vaultlib.smoothing.butterworth` at each cut-off.

    Parameters
    ----------
    x : array_like, shape (n,)
        A digitized coordinate.
    fs : float
        Sampling rate (Hz).
    cutoffs : sequence of float
        Filter cut-offs (Hz).

    Returns
    -------
    ndarray of int, shape (len(cutoffs),)
    """
    x = np.asarray(x, dtype=float)
    return np.array([sign_change_count(x, butterworth(x, fs, c)) for c in cutoffs])


def calibrate_slow_cutoff(
    truth_x1, /, fs: float, target=(37, 67, 77), *, candidates=(1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0),
    seeds=range(20),
) -> tuple[float, np.ndarray]:  # fmt: skip
    """The slow-part cut-off whose mean sign-change counts are closest to ``target``.

    Parameters
    ----------
    truth_x1 : array_like, shape (n,)
        The true wrist x (m) of the trial (trial 2 in the thesis).
    fs : float
        Frame rate (Hz).
    target : sequence of int
        Published counts at 4, 6 and 8 Hz.
    candidates : sequence of float, keyword-only
        Slow-part cut-offs tried (Hz).
    seeds : iterable of int, keyword-only
        Seeds of the noise draws averaged for each candidate.

    Returns
    -------
    best : float
        The candidate with the least squared distance of the mean counts to ``target``.
    counts : ndarray, shape (len(candidates), 3)
        Mean counts of every candidate.
    """
    truth = np.zeros((len(truth_x1), 6, 2))
    truth[:, 0, 0] = truth_x1
    counts = []
    for c in candidates:
        runs = [
            residual_sign_changes(
                digitize(truth, np.random.default_rng(s), fs=fs, slow_cutoff=c)[:, 0, 0], fs
            )  # fmt: skip
            for s in seeds
        ]
        counts.append(np.mean(runs, axis=0))
    counts = np.array(counts)
    best = int(np.argmin(((counts - np.asarray(target)) ** 2).sum(1)))
    return float(candidates[best]), counts
