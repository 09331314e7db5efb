"""How far the cut-off selectors fall from the best cut-off, and what that costs at take-off.

The study of the book's Chapter 3 on a trial with known noise-free truth (the synthetic
reconstruction): digitize the truth again with the error model of
:mod:`vaultlib.synthetic.noise` (seed ``s`` draws realisation ``s``), let each selector of
:mod:`vaultlib.smoothing.cutoff` choose a cut-off for every generalized coordinate x1..x7 from
the raw record alone, and compare the RMS error at that cut-off with the error at the *oracle*
cut-off (the best of a grid, :func:`vaultlib.smoothing.error_against_truth`).
:func:`takeoff_cost` measures the take-off variables (HVTO, VVTO, AMPSF of
:func:`vaultlib.assessment.assess`) with a cut-off per coordinate. The coordinates are those of
:func:`vaultlib.smoothing.smooth_trial` (every angle unwrapped); the filter is the thesis's
(dual-pass second-order Butterworth, :func:`vaultlib.smoothing.butterworth`); derivatives are
central differences. Inputs are never modified.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable, Mapping
from typing import NamedTuple

import numpy as np
import pandas as pd

from vaultlib import assessment, kinematics
from vaultlib.film import Trial, body_for
from vaultlib.smoothing import filters as smoothing
from vaultlib.smoothing import smooth_trial
from vaultlib.smoothing.columns import select_cutoffs
from vaultlib.smoothing.cutoff import GRID_METHODS, METHODS, select_cutoff
from vaultlib.smoothing.explorer_data import COORDINATES, DERIVATIVES, ExplorerData
from vaultlib.smoothing.truth import errors_against_truth
from vaultlib.synthetic.noise import digitize

TAKEOFF = ("HVTO", "VVTO", "AMPSF")  # the take-off state the optimization starts from


def choose_cutoff(x, /, fs: float, method: str, *, grid=None) -> float:
    """A selector's cut-off (Hz) for one raw record, NaN when it finds none below fs/2.

    Parameters
    ----------
    x : array_like, shape (n,)
        Raw record (m or rad), time along axis 0, n >= 10, finite.
    fs : float
        Sampling rate (Hz).
    method : {"sign_changes", "residual", "spectrum", "gcv", "whiteness"}
        Selector of :func:`vaultlib.smoothing.cutoff.select_cutoff`.
    grid : array_like, shape (m,), optional, keyword-only
        Cut-offs (Hz) searched by the grid-based selectors (:data:`GRID_METHODS`); ignored by
        the others. Default: the selector's own grid.

    Returns
    -------
    float
        The cut-off (Hz), or NaN when the selector finds no cut-off (e.g. the sign-change
        count never reaches (n - 1)/2 on the grid) or chooses one at or above fs/2.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    a = np.asarray(x, dtype=float)
    if a.ndim != 1 or len(a) < 10 or not np.all(np.isfinite(a)):
        raise ValueError(f"x must be a finite 1-D record of >= 10 samples, got shape {a.shape}")
    if not np.isfinite(fs) or fs <= 0:
        raise ValueError(f"fs must be a positive sampling rate (Hz), got {fs}")
    options = {"cutoffs": grid} if grid is not None and method in GRID_METHODS else {}
    try:
        f = select_cutoff(a, fs, method, **options)
    except ValueError:  # the selector's criterion is never met on its grid
        return np.nan
    return float(f) if f < fs / 2 else np.nan


class Realisation(NamedTuple):
    """One noisy copy of a truth: the digitized ``trial`` and its raw and true q, (n, 7)."""

    trial: Trial
    raw: np.ndarray
    true: np.ndarray


def realisation(truth: Trial, /, *, seed: int, **noise) -> Realisation:
    """Digitize a noise-free trial with the error model, drawing with ``default_rng(seed)``.

    Parameters
    ----------
    truth : Trial
        Noise-free trial (joints in m).
    seed : int, keyword-only
        Seed of the generator; the same seed gives the same realisation.
    **noise
        Options of :func:`vaultlib.synthetic.noise.digitize` (``precision``, ``total``, ...).

    Returns
    -------
    Realisation
        The noisy trial (same name, events and frames), its raw coordinates x1..x7 (m, rad;
        angles unwrapped) and the true ones aligned to them (:class:`ExplorerData`), (n, 7).
    """
    if not isinstance(truth, Trial):
        raise ValueError(f"truth must be a vaultlib.film.Trial, got {type(truth).__name__}")
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    joints = digitize(truth.joints, np.random.default_rng(int(seed)), fs=truth.fps, **noise)
    noisy = dataclasses.replace(truth, joints=joints)
    data = ExplorerData([noisy], {truth.name: truth})
    return Realisation(noisy, data.raw_q(truth.name), data.true_q(truth.name))


def rms_errors(raw, truth, /, fs: float, cutoff: float) -> np.ndarray:
    """RMS errors of position, velocity and acceleration of ``raw`` smoothed at ``cutoff``.

    Parameters
    ----------
    raw, truth : array_like, shape (n,) or (n, k)
        Noisy and noise-free records at rate ``fs`` (Hz), time along axis 0.
    fs : float
        Sampling rate (Hz).
    cutoff : float
        Butterworth cut-off (Hz) in (0, fs/2); NaN (a selector that found none) gives NaN.

    Returns
    -------
    ndarray, shape (3,) or (3, k)
        Over the whole record, in the unit of ``raw`` per s**0, s**1, s**2. Derivatives are
        central differences, which are linear, so the error is differentiated directly; the
        values equal :func:`vaultlib.smoothing.error_against_truth` at that cut-off.
    """
    r, tr = np.asarray(raw, dtype=float), np.asarray(truth, dtype=float)
    if r.shape != tr.shape or r.ndim not in (1, 2):
        raise ValueError(f"truth must have the shape of raw, (n,) or (n, k); got {tr.shape}")
    if np.isnan(cutoff):
        return np.full((3, *r.shape[1:]), np.nan)
    if not 0 < cutoff < fs / 2:
        raise ValueError(f"cutoff must be in (0, fs/2) = (0, {fs / 2:g}) Hz, got {cutoff}")
    e = smoothing.butterworth(r, fs, cutoff) - tr
    diffs = (e, smoothing.derivative(e, fs, n=1), smoothing.derivative(e, fs, n=2))
    return np.array([np.sqrt(np.mean(d**2, axis=0)) for d in diffs])


@dataclasses.dataclass(frozen=True)
class SelectorStudy:
    """Result of :func:`selector_study`.

    Attributes
    ----------
    ratios : pandas.DataFrame
        Tidy, one row per seed, coordinate and derivative: ``seed``, ``coordinate`` (x1..x7),
        ``derivative`` (position, velocity, acceleration), ``oracle`` (Hz) and one column per
        choice (the selectors, then the fixed cut-offs as ``"6 Hz"``) holding its error ratio,
        RMS error at the chosen cut-off / RMS error at the oracle's (>= 1 on the grid).
    chosen : pandas.DataFrame
        Cut-offs (Hz, NaN where a selector found none) indexed by (seed, method), columns
        x1..x7.
    """

    ratios: pd.DataFrame
    chosen: pd.DataFrame

    def chosen_for(self, method: str, seed: int) -> np.ndarray:
        """The cut-offs (7,) Hz that ``method`` chose on realisation ``seed``."""
        return self.chosen.loc[(seed, method)].to_numpy(dtype=float)

    def oracle(self) -> pd.DataFrame:
        """Median oracle cut-off (Hz) over the seeds: coordinates x derivatives."""
        table = self.ratios.pivot_table(
            index="coordinate", columns="derivative", values="oracle", aggfunc="median"
        )
        return table.reindex(index=list(COORDINATES), columns=list(DERIVATIVES))

    def picked(self) -> pd.DataFrame:
        """Median cut-off (Hz) each selector chose over the seeds: coordinates x methods."""
        table = self.chosen.groupby(level="method", sort=False).median().T
        return table.rename_axis(index="coordinate", columns=None)


def selector_study(
    truth: Trial,
    /,
    seeds: Iterable[int],
    *,
    oracle_grid,
    grid=None,
    methods: Iterable[str] = METHODS,
    fixed: Iterable[float] = (6.0,),
    noise: Mapping | None = None,
) -> SelectorStudy:
    """Error ratios of cut-off selectors against the oracle over noise realisations.

    Parameters
    ----------
    truth : Trial
        Noise-free trial; realisation ``s`` is :func:`realisation` ``(truth, seed=s)``.
    seeds : iterable of int
        Seeds of the realisations (may be empty: empty tables).
    oracle_grid : array_like, shape (m,), keyword-only
        Cut-offs (Hz) among which the oracle is the one of least RMS error, per coordinate and
        derivative.
    grid : array_like, optional, keyword-only
        Grid (Hz) searched by the grid-based selectors (see :func:`choose_cutoff`).
    methods : iterable of str, keyword-only
        Selectors of :data:`vaultlib.smoothing.cutoff.METHODS`.
    fixed : iterable of float, keyword-only
        Single cut-offs (Hz) applied to every coordinate, labelled ``f"{f:g} Hz"``.
    noise : mapping, optional, keyword-only
        Options of :func:`vaultlib.synthetic.noise.digitize`.

    Returns
    -------
    SelectorStudy
    """
    methods, fixed = tuple(methods), tuple(float(f) for f in fixed)
    for m in methods:
        if m not in METHODS:
            raise ValueError(f"methods must be among {METHODS}, got {m!r}")
    labels = [*methods, *(f"{f:g} Hz" for f in fixed)]
    rows, chosen = [], {}
    for seed in seeds:
        _, raw, true = realisation(truth, seed=seed, **(noise or {}))
        fs = truth.fps
        best = errors_against_truth(raw, true, fs, oracle_grid, derivatives=range(3))
        picked = select_cutoffs(raw, fs, methods, cutoffs=grid)  # choose_cutoff per column
        for m in methods:
            chosen[(seed, m)] = [f if f < fs / 2 else np.nan for f in picked[m].tolist()]
        picks = [chosen[(seed, m)] for m in methods] + [[f] * len(COORDINATES) for f in fixed]
        for k, coord in enumerate(COORDINATES):
            at = np.array([rms_errors(raw[:, k], true[:, k], fs, p[k]) for p in picks])  # (c, 3)
            for n, e in enumerate(best):
                ratio = at[:, n] / e.rms[:, k].min()
                rows.append([seed, coord, DERIVATIVES[n], float(e.oracle[k]), *ratio])
    ratios = pd.DataFrame(rows, columns=["seed", "coordinate", "derivative", "oracle", *labels])
    index = pd.MultiIndex.from_tuples(list(chosen), names=["seed", "method"])
    table = pd.DataFrame(list(chosen.values()), index=index, columns=list(COORDINATES))
    return SelectorStudy(ratios, table.astype(float))


def takeoff(trial: Trial, /, cutoffs) -> pd.Series:
    """HVTO, VVTO (m/s) and AMPSF (kg m^2/s) with coordinate k smoothed at ``cutoffs[k]`` Hz.

    Parameters
    ----------
    trial : Trial
    cutoffs : array_like, shape (7,)
        Cut-off (Hz) of each generalized coordinate x1..x7; any NaN gives NaN values.

    Returns
    -------
    pandas.Series
        Indexed by :data:`TAKEOFF`, measured as :func:`vaultlib.assessment.assess` does:
        the coordinates are smoothed (:func:`vaultlib.smoothing.smooth_trial`, angles
        unwrapped), the joints rebuilt from them with the trial's body model, and assessed
        without further smoothing. With one cut-off for all coordinates it equals
        ``assess(trial, cutoff=f)`` up to the rounding of the rebuilt joints.
    """
    fc = np.asarray(cutoffs, dtype=float)
    if fc.shape != (len(COORDINATES),):
        raise ValueError(f"cutoffs must have shape ({len(COORDINATES)},), got {fc.shape}")
    if not np.all(np.isfinite(fc)):
        return pd.Series(np.nan, index=list(TAKEOFF), name=trial.name)
    q = smooth_trial(trial, cutoff=fc).q
    rebuilt = dataclasses.replace(trial, joints=kinematics.q_to_joints(q, body_for(trial)))
    return assessment.assess(rebuilt, cutoff=None)[list(TAKEOFF)]


def takeoff_cost(
    truth: Trial,
    /,
    strategies: Mapping[str, Callable[[int], np.ndarray] | np.ndarray],
    seeds: Iterable[int],
    *,
    noise: Mapping | None = None,
) -> pd.DataFrame:
    """Errors of the take-off variables against the truth, per strategy and realisation.

    Parameters
    ----------
    truth : Trial
        Noise-free trial; its unsmoothed take-off values are the reference.
    strategies : mapping name -> cut-offs (7,) Hz, or callable seed -> cut-offs (7,)
        How each coordinate is smoothed on each realisation.
    seeds : iterable of int
        Realisations, as in :func:`realisation`.
    noise : mapping, optional, keyword-only
        Options of :func:`vaultlib.synthetic.noise.digitize`.

    Returns
    -------
    pandas.DataFrame
        Tidy: ``strategy``, ``seed`` and the error (measured - true) of each of
        :data:`TAKEOFF`, one row per strategy and seed, strategies in the given order.
    """
    true_state = assessment.assess(truth, cutoff=None)[list(TAKEOFF)]
    trials = {s: realisation(truth, seed=s, **(noise or {})).trial for s in seeds}
    rows = []
    for name, rule in strategies.items():
        for seed, noisy in trials.items():
            fc = rule(seed) if callable(rule) else rule
            rows.append(
                {"strategy": name, "seed": seed} | (takeoff(noisy, fc) - true_state).to_dict()
            )
    return pd.DataFrame(rows, columns=["strategy", "seed", *TAKEOFF])


def bias_rms(errors: pd.DataFrame) -> pd.DataFrame:
    """Mean (bias) and RMS of each variable's error per strategy, columns (variable, stat)."""
    missing = {"strategy", *TAKEOFF} - set(errors.columns)
    if missing:
        raise ValueError(f"errors lacks the columns {sorted(missing)}")
    groups = errors.groupby("strategy", sort=False)[list(TAKEOFF)]
    bias, rms = groups.mean(), np.sqrt(groups.agg(lambda e: np.mean(e**2)))
    return pd.concat({"bias": bias, "RMS": rms}, axis=1).swaplevel(axis=1)[list(TAKEOFF)]
