"""Film trials: the :class:`Trial` object and the public file format "vaultbook-trial/1".

Every chapter starts here. :mod:`~vaultlib.film.trial` holds the :class:`Trial` (SI units, time
along axis 0) and :func:`body_for`; :mod:`~vaultlib.film.io` reads and writes the CSV + JSON
pair (:func:`load_trial`, :func:`save_trial`, the trial directory of :func:`data_dir`);
:mod:`~vaultlib.film.csv_table` parses the CSV table, :mod:`~vaultlib.film.units` converts
coordinates to metres (:func:`~vaultlib.film.units.to_metres`, the one SI conversion) and
:mod:`~vaultlib.film.checks` holds the checks and the :class:`TrialFormatError` every reader
raises. The importers of tool exports (:mod:`vaultlib.importers`) build on these.
"""

from vaultlib.film.checks import FORMAT, TrialFormatError
from vaultlib.film.csv_table import COLUMNS
from vaultlib.film.io import (
    ENV_VAR,
    LOADER_KEYS,
    data_dir,
    load_trial,
    load_trials,
    load_truths,
    save_trial,
)
from vaultlib.film.trial import Trial, body_for, film_segment_lengths

__all__ = [
    "FORMAT", "COLUMNS", "ENV_VAR", "LOADER_KEYS", "Trial", "TrialFormatError", "load_trial",
    "load_trials", "save_trial", "data_dir", "body_for", "film_segment_lengths", "load_truths",
]  # fmt: skip
