"""The cut-off explorer's numpy core: raw, smoothed and true coordinates as the cut-off moves.

:class:`ExplorerData`, built once from a list of trials (and optionally their noise-free
truth), returns for any trial, coordinate x1..x7, derivative and cut-off the curves of the
thesis's Figs IV.1-IV.2 (raw central differences against the smoothed ones) and the residual
sign-change count (Hamming's criterion, which the thesis used). It draws nothing and imports
no plotting or widget library; the views on it (the live widget and the static HTML page) are
in :mod:`vaultlib.views.explore`, which re-exports every name here.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import numpy as np

from vaultlib.smoothing.cutoff import sign_change_count
from vaultlib.smoothing.filters import central_difference
from vaultlib.smoothing.trial import SmoothedTrial, smooth_trial

COORDINATES = ("x1", "x2", "x3", "x4", "x5", "x6", "x7")
NAMES = ("wrist x", "wrist y", "forearm angle", "elbow", "shoulder", "hip", "knee")
UNITS = ("m", "m", "rad", "rad", "rad", "rad", "rad")
DERIVATIVES = ("position", "velocity", "acceleration")
_CACHE_SIZE = 256  # smoothed trials kept (trial, cut-off): a static page's frames and limits


class Curves(NamedTuple):
    """What the explorer draws for one trial, coordinate, derivative and cut-off.

    ``time`` (n,) s; ``raw`` (n,) the central differences of the raw coordinate (the raw
    coordinate itself for ``"position"``); ``smoothed`` (n,) the same derivative of the
    dual-pass Butterworth output; ``truth`` (n,) or None the same derivative of the noise-free
    coordinate; units m or rad per s**k. ``sign_changes`` counts the sign changes of the
    *position* residual raw - smoothed (it does not depend on the derivative shown).
    """

    time: np.ndarray
    raw: np.ndarray
    smoothed: np.ndarray
    truth: np.ndarray | None
    sign_changes: int


def check_choice(value, options, name: str) -> str:
    if value not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, options))}; got {value!r}")
    return value


class ExplorerData:
    """Raw and true generalized coordinates of some trials, and the explorer's curves.

    Parameters
    ----------
    trials : sequence of vaultlib.film.Trial
        The trials, with distinct names.
    truths : sequence of Trial or mapping name -> Trial, optional
        Noise-free versions, matched to ``trials`` by name (same frames); truths matching no
        trial are ignored.
    order, correct, padtype, padlen : keyword-only
        Passed to :func:`vaultlib.smoothing.butterworth` (defaults: the thesis's filter).

    Notes
    -----
    Raw and smoothed q and their derivatives are those of
    :func:`vaultlib.smoothing.smooth_trial` (every angle unwrapped along time; ``cutoff=None``
    for the raw ones); each true angle is moved by the multiple of 2 pi that puts its first
    sample nearest the raw one, then differentiated in the same way (central differences at
    the trial's ``fps``).
    """

    def __init__(self, trials, truths=None, *, order=2, correct=False, padtype="odd", padlen=None):
        trials = list(trials)
        if not trials:
            raise ValueError("trials must hold at least one trial")
        names = [t.name for t in trials]
        if len(set(names)) != len(names):
            raise ValueError(f"trials must have distinct names, got {names}")
        if truths is None:
            truths = {}
        elif not isinstance(truths, Mapping):
            truths = {t.name: t for t in truths}
        self.names = tuple(names)
        self._filter = dict(order=order, correct=correct, padtype=padtype, padlen=padlen)
        self._trials = {t.name: t for t in trials}
        self._raw, self._true = {}, {}
        for t in trials:
            raw = _read_only(smooth_trial(t, cutoff=None))
            self._raw[t.name] = raw
            if t.name in truths:
                self._true[t.name] = _aligned_truth(raw.q, t, truths[t.name])
        self._smoothed: dict[tuple[str, float], SmoothedTrial] = {}

    def _trial(self, trial: str):
        return self._trials[check_choice(trial, self.names, "trial")]

    def time(self, trial: str) -> np.ndarray:
        """Frame times (s), shape (n,)."""
        return self._trial(trial).time

    def fs(self, trial: str) -> float:
        """Sampling rate (Hz)."""
        return self._trial(trial).fps

    def events(self, trial: str) -> dict:
        """Row indices of ``hand_contact``, ``takeoff`` and ``landing``."""
        return dict(self._trial(trial).events)

    def raw_q(self, trial: str) -> np.ndarray:
        """Raw generalized coordinates x1..x7 (m, rad), shape (n, 7), read-only."""
        self._trial(trial)
        return self._raw[trial].q

    def true_q(self, trial: str) -> np.ndarray | None:
        """Noise-free coordinates (n, 7), read-only, or None when no truth was given."""
        self._trial(trial)
        true = self._true.get(trial)
        return None if true is None else true[0]

    def _smooth(self, trial: str, cutoff: float) -> SmoothedTrial:
        key = (trial, cutoff)
        if key not in self._smoothed:
            if len(self._smoothed) >= _CACHE_SIZE:
                self._smoothed.pop(next(iter(self._smoothed)))  # the oldest
            s = smooth_trial(self._trials[trial], cutoff=cutoff, **self._filter)
            self._smoothed[key] = _read_only(s)
        return self._smoothed[key]

    def curves(self, trial: str, coordinate: str, derivative: str, cutoff: float) -> Curves:
        """Raw, smoothed and true curves of one coordinate at one cut-off (Hz).

        ``derivative`` is ``"position"``, ``"velocity"`` or ``"acceleration"``; ``cutoff``
        must lie in (0, fs/2). Raises ValueError naming the parameter otherwise.
        """
        t = self._trial(trial)
        k = COORDINATES.index(check_choice(coordinate, COORDINATES, "coordinate"))
        n = DERIVATIVES.index(check_choice(derivative, DERIVATIVES, "derivative"))
        cutoff = float(cutoff)
        if not (0.0 < cutoff < t.fps / 2.0):  # also refuses NaN
            raise ValueError(
                f"cutoff must be in (0, fs/2) = (0, {t.fps / 2:g}) Hz for trial {trial!r}, "
                f"got {cutoff:g}"
            )
        raw, smooth = self._raw[trial], self._smooth(trial, cutoff)
        true = self._true.get(trial)
        count = sign_change_count(raw.q[:, k], smooth.q[:, k])
        return Curves(
            t.time,
            _derivatives(raw)[n][:, k],
            _derivatives(smooth)[n][:, k],
            None if true is None else true[n][:, k],
            count,
        )

    def limits(self, trial: str, coordinate: str, derivative: str, cutoffs) -> tuple:
        """y-limits that hold the smoothed curves at every cut-off of ``cutoffs`` and the truth.

        The raw derivatives (mostly noise for accelerations) may leave these limits.
        """
        curves = [self.curves(trial, coordinate, derivative, f) for f in cutoffs]
        parts = [c.smoothed for c in curves] + [c.truth for c in curves[:1] if c.truth is not None]
        lo, hi = float(np.min([p.min() for p in parts])), float(np.max([p.max() for p in parts]))
        pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi), 1.0) * 0.1
        return lo - pad, hi + pad

    def expected_sign_changes(self, trial: str) -> tuple[float, float]:
        """Mean (n - 1)/2 and sd sqrt(n - 1)/2 of the count for white residuals (Hamming)."""
        n = self._trial(trial).n_frames
        return (n - 1) / 2.0, np.sqrt(n - 1) / 2.0


def _derivatives(s: SmoothedTrial) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return s.q, s.qdot, s.qddot


def _read_only(s: SmoothedTrial) -> SmoothedTrial:
    for a in _derivatives(s):
        a.flags.writeable = False
    return s


def _aligned_truth(raw: np.ndarray, trial, truth) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The truth's q (shifted by 2 pi k to the raw q's first frame), qdot and qddot, read-only."""
    if truth.n_frames != trial.n_frames or not np.allclose(truth.time, trial.time, atol=1e-9):
        raise ValueError(
            f"truths: truth trial {truth.name!r} has {truth.n_frames} frames, or times unlike "
            f"the {trial.n_frames} of trial {trial.name!r}"
        )
    q = smooth_trial(truth, cutoff=None).q
    q[:, 2:] -= 2 * np.pi * np.round((q[0, 2:] - raw[0, 2:]) / (2 * np.pi))
    dt = 1.0 / trial.fps
    out = (q, central_difference(q, dt), central_difference(q, dt, order=2))
    for a in out:
        a.flags.writeable = False
    return out


def axis_label(coordinate: str, derivative: str) -> str:
    """E.g. ``"x2 (wrist y) velocity (m/s)"``."""
    k = COORDINATES.index(check_choice(coordinate, COORDINATES, "coordinate"))
    n = DERIVATIVES.index(check_choice(derivative, DERIVATIVES, "derivative"))
    unit = UNITS[k] + ("", "/s", "/s²")[n]
    return f"{coordinate} ({NAMES[k]}) {derivative} ({unit})"
