"""Smoothing film coordinates and choosing the cut-off (chapter 3, used from chapter 1 on).

:mod:`~vaultlib.smoothing.filters` holds the dual-pass Butterworth filter (a thin wrapper over
scipy.signal) and the derivatives; :mod:`~vaultlib.smoothing.trial` the one smoothing of a trial
(:func:`smooth_trial`: q unwrapped, filtered and differentiated) that every chapter uses;
:mod:`~vaultlib.smoothing.cutoff` the five cut-off selectors (the thesis's sign changes,
residual analysis, spectrum, GCV, whiteness) behind :func:`select_cutoff`, with the GCV spline
in :mod:`~vaultlib.smoothing.gcv`, and :mod:`~vaultlib.smoothing.columns` all of them on every
column of a record at once (:func:`select_cutoffs`); :mod:`~vaultlib.smoothing.truth` the error
against a known truth and the oracle cut-off; :mod:`~vaultlib.smoothing.explorer_data` the
numbers behind the cut-off explorer; and :mod:`~vaultlib.selector_study` chapter 3's
Monte-Carlo study of the selectors.
"""

from vaultlib.smoothing.columns import select_cutoffs
from vaultlib.smoothing.cutoff import select_cutoff
from vaultlib.smoothing.filters import (
    PADTYPES,
    butterworth,
    butterworth_sos,
    central_difference,
    derivative,
    spline_derivative,
    winter_correction,
)
from vaultlib.smoothing.trial import SmoothedTrial, smooth_trial
from vaultlib.smoothing.truth import (
    TruthError,
    error_against_truth,
    errors_against_truth,
    oracle_cutoff,
)

__all__ = [
    "PADTYPES", "butterworth", "butterworth_sos", "central_difference", "derivative",
    "spline_derivative", "winter_correction", "select_cutoff", "select_cutoffs", "SmoothedTrial",
    "smooth_trial",
    "TruthError", "error_against_truth", "errors_against_truth", "oracle_cutoff",
]  # fmt: skip
