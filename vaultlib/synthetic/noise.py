"""The digitizing-error model of the synthetic reconstruction, and its calibration.

The thesis measured its film analysis three ways (ch. IV.A): known distances on film (a total
of +/-8.75 mm per point), repeated readings of one point on the digitizing board (its precision,
+/-2.59 mm), and seven random frames digitized a second time (the two digitizations differ by
1.305 cm on average, s = 0.659 cm). The model reads them as two independent parts, for every
joint and axis, whose standard deviations add in quadrature to the total:

* **drawn anew at each digitization** (:data:`WHITE_M`, 7.36 mm): the board's precision and the
  operator's placement of each joint centre on each frame. White noise, independent frame to
  frame and between two digitizations of the same film. Its size is calibrated on the
  redigitizing study: two independent draws differ, per axis, by a normal error of standard
  deviation sqrt(2) WHITE_M, so the distance between them has a Rayleigh distribution of mean
  sqrt(pi) WHITE_M (:func:`white_from_redigitizing`): 13.05 / sqrt(pi) = 7.36 mm, of which the
  board's 2.59 mm is a part (the operator's, sqrt(7.36^2 - 2.59^2) = 6.89 mm). The same
  distribution then predicts the study's s: sqrt(4/pi - 1) x 1.305 = 0.682 cm, against the
  0.659 printed.
* **fixed on the film** (:func:`slow_part`, sqrt(8.75^2 - 7.36^2) = 4.73 mm): what a second
  digitization of the same film repeats (marker drift on skin and clothing, lens and
  film-plane distortion, the joint centre's offset from the outline): white noise low-passed
  by the zero-phase 2nd-order Butterworth filter of :func:`vaultlib.smoothing.butterworth`
  with cut-off ``SLOW_CUTOFF_HZ`` and rescaled to that standard deviation. Its cut-off, 3 Hz,
  is below the lowest smoothing cut-off the thesis tried (4 Hz): the systematic error that
  smoothing cannot remove.

Until the redigitizing study was taken in, the white part was the board's precision alone
(:data:`PRECISION_M`): two digitizations would then differ by 0.46 cm on average, a third of
what the thesis measured (:mod:`vaultlib.synthetic.redigitize` simulates the study).
:func:`calibrate_slow_cutoff` checks the slow part's cut-off against the thesis's residual sign
changes of trial 2's x1 (37, 67, 77 at 4, 6, 8 Hz); :func:`sign_changes_against_noise` draws
the counts against the size of a white error added to the truth, and
:func:`white_noise_sign_changes` gives their ceiling, the counts of noise alone (chapter 3
shows both).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vaultlib.smoothing import butterworth
from vaultlib.smoothing.cutoff import sign_change_count

PRECISION_M = 0.00259  # the digitizing board's precision (m), thesis ch. IV.A
TOTAL_M = 0.00875  # total digitizing error per point (m), thesis ch. IV.A (known distances)
REDIGITIZED_FRAMES = 7  # frames digitized twice, thesis ch. IV.A
REDIGITIZING_MEAN_M = 0.01305  # mean distance between the two digitizations (m), thesis ch. IV.A
REDIGITIZING_SD_M = 0.00659  # its standard deviation (m), thesis ch. IV.A


def white_from_redigitizing(mean_distance: float) -> float:
    """Per-axis standard deviation (m) of an error drawn anew at each digitization, from the
    mean distance (m) between two digitizations of the same points.

    Two independent draws differ per axis by N(0, 2 s^2); the distance between them is Rayleigh
    with mean s sqrt(2) sqrt(pi / 2) = s sqrt(pi).

    >>> round(1000 * white_from_redigitizing(0.01305), 2)
    7.36
    """
    if not mean_distance > 0:
        raise ValueError(f"mean_distance must be > 0 (m), got {mean_distance}")
    return float(mean_distance / np.sqrt(np.pi))


WHITE_M = white_from_redigitizing(REDIGITIZING_MEAN_M)  # drawn anew at each digitization (m)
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


def slow_part(
    n: int,
    rng: np.random.Generator,
    *,
    fs: float = 100.0,
    white: float = WHITE_M,
    total: float = TOTAL_M,
    slow_cutoff: float = SLOW_CUTOFF_HZ,
) -> np.ndarray:
    """The part of the digitizing error fixed on the film, for ``n`` frames.

    Parameters
    ----------
    n : int
        Frames.
    rng : numpy.random.Generator
        Source of the random draws.
    fs, white, total, slow_cutoff : float, keyword-only
        As :func:`digitize`.

    Returns
    -------
    ndarray, shape (n, 6, 2)
        Low-passed white noise (m) of standard deviation sqrt(total^2 - white^2).
    """
    raw = rng.normal(0.0, 1.0, size=(n + 2 * _PAD, 6, 2))
    slow = _lowpass(raw, slow_cutoff, fs)[_PAD : _PAD + n] / slow_gain(slow_cutoff, fs)
    return np.sqrt(total**2 - white**2) * slow


def digitize(
    truth_joints,
    rng: np.random.Generator,
    *,
    fs: float = 100.0,
    white: float = WHITE_M,
    total: float = TOTAL_M,
    slow_cutoff: float = SLOW_CUTOFF_HZ,
    film_error=None,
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
    white, total : float, keyword-only
        Standard deviations (m) of the part drawn anew at each digitization and of the whole
        error; total >= white.
    slow_cutoff : float, keyword-only
        Cut-off (Hz) of the part fixed on the film, below fs / 2.
    film_error : array_like, shape (n, 6, 2), optional, keyword-only
        The part fixed on the film (m), from :func:`slow_part`, to digitize the same film
        again; default: drawn here, after the white part.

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
    if not 0 <= white <= total:
        raise ValueError(f"need 0 <= white <= total, got white={white}, total={total}")
    if not 0 < slow_cutoff < fs / 2:
        raise ValueError(f"slow_cutoff must be in (0, fs/2) = (0, {fs / 2}) Hz, got {slow_cutoff}")
    drawn = rng.normal(0.0, white, size=x.shape)
    if film_error is None:
        film_error = slow_part(len(x), rng, fs=fs, white=white, total=total,
                               slow_cutoff=slow_cutoff)  # fmt: skip
    film_error = np.asarray(film_error, dtype=float)
    if film_error.shape != x.shape:
        raise ValueError(f"film_error must have shape {x.shape}, got {film_error.shape}")
    return x + drawn + film_error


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


def white_noise_sign_changes(n: int, /, fs: float, cutoffs=(4.0, 6.0, 8.0)) -> np.ndarray:
    """Expected residual sign changes of ``n`` samples of white noise, for the thesis's filters.

    Parameters
    ----------
    n : int
        Samples in the record (>= 2).
    fs : float
        Sampling rate (Hz).
    cutoffs : sequence of float
        Cut-offs (Hz) of the dual-pass 2nd-order Butterworth filter.

    Returns
    -------
    ndarray, shape (len(cutoffs),)
        ``(n - 1) arccos(rho) / pi``, rho the lag-one autocorrelation of the residual.

    Notes
    -----
    Two consecutive samples of a stationary Gaussian sequence with lag-one autocorrelation
    :math:`\\rho` differ in sign with probability :math:`\\arccos(\\rho)/\\pi` (1/2 for white
    noise). The residual x - smooth(x) of white noise is white noise through the impulse
    response :math:`r = \\delta - h`, h that of the zero-phase dual pass, so
    :math:`\\rho = \\sum_j r_j r_{j+1} / \\sum_j r_j^2 < 0`: the residual changes sign *more*
    often than (n - 1)/2, and the more the higher the cut-off. It is the ceiling that noise,
    however large, gives a record of n points; the ends of a short record lower it by about one
    change (the filter's edge extension).

    Examples
    --------
    >>> np.round(white_noise_sign_changes(124, 100.0), 1)
    array([66.2, 68.6, 71.1])
    """
    if int(n) != n or n < 2:
        raise ValueError(f"n must be an integer >= 2, got {n}")
    impulse = np.zeros(4 * _PAD + 1)
    impulse[2 * _PAD] = 1.0
    out = []
    for c in cutoffs:
        r = impulse - butterworth(impulse, fs, c)
        rho = float(np.dot(r[:-1], r[1:]) / np.dot(r, r))
        out.append((n - 1) * np.arccos(rho) / np.pi)
    return np.array(out)


@dataclass(frozen=True)
class SignChangeCurve:
    """Residual sign changes of a true record plus white noise, against the noise level.

    Attributes
    ----------
    levels : ndarray, shape (m,)
        Standard deviations of the white noise (m), increasing from 0 (the truth alone).
    cutoffs : ndarray, shape (k,)
        Cut-offs (Hz) of the dual-pass 2nd-order Butterworth filter.
    mean, sd : ndarray, shape (m, k)
        Mean and standard deviation of the counts over the noise realisations.
    noise_alone, noise_alone_sd : ndarray, shape (k,)
        Mean and standard deviation of the counts of the realisations' noise without the
        truth: the limit of large levels (a count does not depend on the scale of its record).
    truth_residual_rms : ndarray, shape (k,)
        RMS (m) of the truth's own residual, truth - smooth(truth): its motion above each
        cut-off, which the filter removes.
    n_points : int
        Samples in the record.
    """

    levels: np.ndarray
    cutoffs: np.ndarray
    mean: np.ndarray
    sd: np.ndarray
    noise_alone: np.ndarray
    noise_alone_sd: np.ndarray
    truth_residual_rms: np.ndarray
    n_points: int

    def level_for(self, counts) -> np.ndarray:
        """The noise level (m) whose mean count equals ``counts``, one per cut-off.

        Linear interpolation between the two levels of the grid whose mean counts bracket
        the target first; NaN where the mean count never reaches it on the grid (for a target
        above :attr:`noise_alone`, at no level at all).

        Parameters
        ----------
        counts : array_like, shape (k,)
            Target counts, one per cut-off.

        Returns
        -------
        ndarray, shape (k,)
        """
        target = np.asarray(counts, dtype=float)
        if target.shape != self.cutoffs.shape:
            raise ValueError(f"counts must have shape {self.cutoffs.shape}, got {target.shape}")
        out = np.full(len(target), np.nan)
        for j, c in enumerate(target):
            m = self.mean[:, j]
            reached = np.flatnonzero(m >= c)
            if len(reached) == 0:
                continue
            i = int(reached[0])
            if i == 0:
                out[j] = self.levels[0]
            else:
                f = (c - m[i - 1]) / (m[i] - m[i - 1])
                out[j] = self.levels[i - 1] + f * (self.levels[i] - self.levels[i - 1])
        return out


def sign_changes_against_noise(
    truth_x, /, fs: float, levels, *, cutoffs=(4.0, 6.0, 8.0), seeds=range(30)
) -> SignChangeCurve:
    """Residual sign-change counts of a true record plus white noise of increasing level.

    Realisation ``s`` draws unit white noise with ``numpy.random.default_rng(s)``; every level
    scales the same draws (common random numbers), so the curve is smooth in the level and
    tends to the counts of the noise alone.

    Parameters
    ----------
    truth_x : array_like, shape (n,)
        The noise-free record (m), e.g. the true wrist x of a trial; n >= 10.
    fs : float
        Sampling rate (Hz).
    levels : array_like, shape (m,)
        Standard deviations (m) of the white noise, increasing, the first 0 (the truth alone).
    cutoffs : sequence of float, keyword-only
        Cut-offs (Hz) of :func:`residual_sign_changes`.
    seeds : iterable of int, keyword-only
        Seeds of the realisations (at least 2).

    Returns
    -------
    SignChangeCurve

    Examples
    --------
    >>> t = np.arange(124) / 100.0
    >>> curve = sign_changes_against_noise(np.sin(2 * np.pi * t), 100.0, [0.0, 0.01, 1.0])
    >>> bool(curve.mean[0, 1] < curve.mean[1, 1] < curve.mean[2, 1])
    True
    """
    x = np.asarray(truth_x, dtype=float)
    if x.ndim != 1 or len(x) < 10 or not np.all(np.isfinite(x)):
        raise ValueError(f"truth_x must be a finite 1-D record of >= 10 samples, got {x.shape}")
    lv = np.asarray(levels, dtype=float)
    if lv.ndim != 1 or len(lv) < 2 or lv[0] != 0 or np.any(np.diff(lv) <= 0):
        raise ValueError("levels must be a strictly increasing 1-D sequence starting at 0 (m)")
    seeds = [int(s) for s in seeds]
    if len(seeds) < 2:
        raise ValueError(f"seeds: need at least 2 realisations, got {len(seeds)}")
    fc = np.asarray(cutoffs, dtype=float)
    unit = np.column_stack([np.random.default_rng(s).standard_normal(len(x)) for s in seeds])

    def counts(raw):  # (k, S) counts of an (n, S) record
        return np.array([sign_change_count(raw, butterworth(raw, fs, c)) for c in fc])

    runs = np.array([counts(x[:, None] + level * unit) for level in lv])  # (m, k, S)
    alone = counts(unit)
    residual = np.array([x - butterworth(x, fs, c) for c in fc])
    return SignChangeCurve(
        levels=lv,
        cutoffs=fc,
        mean=runs.mean(axis=2),
        sd=runs.std(axis=2),
        noise_alone=alone.mean(axis=1),
        noise_alone_sd=alone.std(axis=1),
        truth_residual_rms=np.sqrt(np.mean(residual**2, axis=1)),
        n_points=len(x),
    )
