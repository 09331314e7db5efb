"""Headers for readers: the words, units and labels of :mod:`vaultlib.views.report`'s tables.

:func:`check_headers` refuses a header that reads as code (:data:`IDENTIFIER`), :func:`reader_units`
writes powers as superscripts, :func:`with_units` relabels Table III.1's variables ``"symbol
(unit)"`` (``DELTA_HVH`` as ``ΔHVH (m/s)``); ``_label`` prints a label and ``_corner`` moves the
index's names into the header row's corner, for :func:`vaultlib.views.report.table`.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Mapping
from types import MappingProxyType

import numpy as np
import pandas as pd

from vaultlib import thesis

#: A header that reads as code rather than words: ``snake_case`` or ``ALL_CAPS_WITH_UNDERSCORE``.
IDENTIFIER = re.compile(r"^(?:[a-z0-9]+(?:_[a-z0-9]+)+|[A-Z0-9]+(?:_[A-Z0-9]+)+)$")

_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


@functools.cache
def _variable_labels() -> Mapping[str, str]:
    iii1 = thesis.table("III.1")
    return MappingProxyType({v: f"{r.symbol} ({r.unit})" for v, r in iii1.iterrows()})


def variable_labels() -> Mapping[str, str]:
    """Table III.1's variables as a reader's row labels: name -> ``"symbol (unit)"``, e.g.
    ``"DELTA_HVH"`` -> ``"ΔHVH (m/s)"`` (:func:`~vaultlib.views.report.table` prints ``m^2`` as
    ``m²``)."""
    return _variable_labels()


def with_units(data, *, level=None):
    """``data`` (a DataFrame or Series) with its row labels that are Table III.1 variables
    relabelled ``"symbol (unit)"`` (:func:`variable_labels`), on every level or on ``level``;
    other labels unchanged. For display: look values up by the variable names before."""
    return data.rename(index=dict(variable_labels()), level=level)


def reader_units(text: str) -> str:
    """Powers written as a reader reads them: ``reader_units("kg m^2/s")`` is ``"kg m²/s"``."""
    return re.sub(r"\^(-?\d+)", lambda m: m.group(1).translate(_SUPERSCRIPT), text)


def _label(value) -> str:
    """A header or row label as printed: units with superscripts, floats without pandas's
    trailing zeros (``0.17``, not ``0.170000``), integers as integers."""
    if isinstance(value, float | np.floating):
        v = float(value)
        return f"{v:.6g}" if np.isfinite(v) else "–" if np.isnan(v) else "∞" if v > 0 else "−∞"
    if isinstance(value, int | np.integer):
        return f"{int(value):d}"
    return reader_units(str(value))


def check_headers(frame: pd.DataFrame) -> None:
    """Refuse a table whose headers read as code.

    Raises
    ------
    ValueError
        If a column label, a row label or an index or column name is an identifier
        (:data:`IDENTIFIER`: ``mass_fraction``, ``DELTA_HVH``): rename it in reader words
        (``{"mass_fraction": "mass fraction"}``), with its unit.
    """
    labels = [*frame.columns.names, *frame.index.names]
    for axis in (frame.columns, frame.index):
        for level in range(axis.nlevels):
            labels.extend(axis.get_level_values(level).unique())
    bad = sorted({str(v) for v in labels if isinstance(v, str) and IDENTIFIER.match(v)})
    if bad:
        raise ValueError(
            f"table headers must be words, not identifiers: {bad} (rename them in reader "
            "words with their unit, e.g. {'mass_fraction': 'mass fraction'})"
        )


def _corner(frame: pd.DataFrame) -> pd.DataFrame:
    """The index's names moved to the columns' last name, which the Styler prints in the
    corner of the last header row, instead of in a header row of their own (of blanks)."""
    names = [reader_units(str(n)) for n in frame.index.names if n is not None]
    if not names or frame.columns.names[-1] is not None:
        return frame
    frame = frame.copy()
    frame.columns = frame.columns.set_names([*frame.columns.names[:-1], " / ".join(names)])
    frame.index = frame.index.set_names([None] * frame.index.nlevels)
    return frame
