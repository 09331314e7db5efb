"""Decisions that become words, taken with a margin so that round-off never takes them.

A chapter turns numbers into words: *more* or *less*, which reading comes *nearest*, which
variables lie *beyond 2 standard deviations*, which trial is *best*. Between two machines the
last digits of a computed number differ (other SIMD kernels, another BLAS): a decision between
two values that round-off could swap would give one sentence here and another there. Every
such decision goes through one of these functions, which takes it only when the values are
further apart than :data:`MARGIN` (relative) and otherwise raises :class:`TooClose`, naming
the decision and the two values: the chapter must then say "about the same" or compare
something else, never print a word that round-off chose.

The margin, 1e-6 of the larger magnitude, is three orders of magnitude above the largest
difference the same computation shows between two kinds of arithmetic for the results of
fits and searches (``views.report.TOLERANCES["search"]`` is the same number), and ten orders
above closed-form round-off.

Examples
--------
>>> above(2.0, 1.0, what="HVTO against VVTO")
True
>>> argmax({"trial 1": 3.2, "trial 2": 4.1}, what="the best-judged trial")
'trial 2'
>>> above(1.0, 1.0 + 1e-12, what="a tie")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
vaultlib.views.decide.TooClose: a tie: 1.0 and 1.000000000001 differ by 1e-12, within ...
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

__all__ = ["MARGIN", "TooClose", "above", "sign", "beyond", "argmax", "argmin", "ranked"]

MARGIN = 1e-6  # relative: far above the arithmetic's effect on fitted and searched values


class TooClose(AssertionError):
    """Two values a decision compares are within its margin: round-off could decide it."""


def _gap(a: float, b: float, *, rtol: float, atol: float) -> float:
    """How far apart a and b must be for a decision between them (same units)."""
    return atol + rtol * max(abs(a), abs(b))


def _check(a: float, b: float, *, what: str, rtol: float, atol: float) -> None:
    if not (np.isfinite(a) and np.isfinite(b)):
        raise TooClose(f"{what}: cannot compare {a!r} and {b!r} (not finite)")
    if abs(a - b) <= _gap(a, b, rtol=rtol, atol=atol):
        raise TooClose(
            f"{what}: {a!r} and {b!r} differ by {abs(a - b):.3g}, within the margin "
            f"{rtol:g} (relative){f' + {atol:g}' if atol else ''} that round-off must never cross"
        )


def above(a: float, b: float, *, what: str, rtol: float = MARGIN, atol: float = 0.0) -> bool:
    """``a > b``, decided only when a and b are further apart than the margin.

    Parameters
    ----------
    a, b : float
        The two values (same units).
    what : str, keyword-only
        The decision in words, for the error message.
    rtol : float, keyword-only
        Relative margin (of the larger magnitude).
    atol : float, keyword-only
        Absolute margin in the values' unit (for values that may be zero).

    Returns
    -------
    bool

    Raises
    ------
    TooClose
        When ``|a - b| <= atol + rtol * max(|a|, |b|)``, or either is not finite.
    """
    a, b = float(a), float(b)
    _check(a, b, what=what, rtol=rtol, atol=atol)
    return a > b


def sign(x: float, *, what: str, atol: float) -> int:
    """The sign of x (+1 or -1), decided only when ``|x| > atol`` (x's unit).

    A sign of a difference or a bias ("lowers", "raises") needs an absolute margin: its
    value may be near zero, where a relative margin means nothing.
    """
    return 1 if above(x, 0.0, what=what, rtol=0.0, atol=atol) else -1


def beyond(values, limit: float, *, what: str, rtol: float = MARGIN, atol: float = 0.0):
    """``values > limit`` element-wise, each decided with the margin (NaN: False, no check).

    Parameters
    ----------
    values : array_like or pandas.Series
        E.g. the |z| of every variable of every trial.
    limit : float
        E.g. 2 (standard deviations).
    what, rtol, atol : keyword-only
        As for :func:`above`; the message names the first value too close to the limit.

    Returns
    -------
    ndarray or pandas.Series of bool
        Same shape (and index) as ``values``.
    """
    series = values if isinstance(values, pd.Series) else None
    v = np.asarray(values, dtype=float)
    finite = np.isfinite(v)
    close = finite & (np.abs(v - limit) <= atol + rtol * np.maximum(np.abs(v), abs(limit)))
    if close.any():
        k = np.flatnonzero(close.ravel())[0]
        label = f" ({series.index[k]!r})" if series is not None else ""
        _check(float(v.ravel()[k]), float(limit), what=f"{what}{label}", rtol=rtol, atol=atol)
    out = finite & (v > limit)
    return pd.Series(out, index=series.index) if series is not None else out


def _series(values) -> pd.Series:
    if isinstance(values, pd.Series):
        return values.astype(float)
    if isinstance(values, Mapping):
        return pd.Series(dict(values), dtype=float)
    return pd.Series(np.asarray(values, dtype=float))


def ranked(values, *, what: str, top: int | None = None, ascending: bool = False,
           rtol: float = MARGIN, atol: float = 0.0) -> list:  # fmt: skip
    """Labels of ``values`` from the largest (``ascending=False``) down, NaN left out.

    Only the order that is put into words is decided: each of the first ``top`` places
    (all, by default) must be separated from the next value by the margin; ties further down
    are not checked.

    Parameters
    ----------
    values : pandas.Series, mapping or array_like
        Labels (index or keys; positions for an array) to values.
    what, rtol, atol : keyword-only
        As for :func:`above`.
    top : int, optional, keyword-only
        How many places are stated.
    ascending : bool, keyword-only
        Smallest first.

    Returns
    -------
    list
        The labels, in order.
    """
    s = _series(values).dropna().sort_values(ascending=ascending, kind="stable")
    places = len(s) - 1 if top is None else min(int(top), len(s) - 1)
    for k in range(places):
        _check(float(s.iloc[k]), float(s.iloc[k + 1]),
               what=f"{what} ({s.index[k]!r} against {s.index[k + 1]!r})", rtol=rtol,
               atol=atol)  # fmt: skip
    return list(s.index)


def argmax(values, *, what: str, rtol: float = MARGIN, atol: float = 0.0):
    """The label of the largest value, decided only when it leads the next by the margin."""
    order = ranked(values, what=what, top=1, rtol=rtol, atol=atol)
    if not order:
        raise TooClose(f"{what}: no finite value to choose from")
    return order[0]


def argmin(values, *, what: str, rtol: float = MARGIN, atol: float = 0.0):
    """The label of the smallest value, decided only when it leads the next by the margin."""
    order = ranked(values, what=what, top=1, ascending=True, rtol=rtol, atol=atol)
    if not order:
        raise TooClose(f"{what}: no finite value to choose from")
    return order[0]
