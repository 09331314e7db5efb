"""Tables for the book: the thesis's value, ours, and the difference side by side.

:func:`table` is the one formatter of every reader-facing table: units in the column names,
a fixed number of decimals, integers as integers, no ``-0.000``, no pandas truncation,
dtype footers or dict reprs, and a fixed HTML id (the stored outputs are compared by nbval);
its ``counts`` columns are marked so that nbval does not compare them. It refuses headers that
read as code (``mass_fraction``, ``DELTA_HVH``), hides a bare 0..n index, writes the index's
name in the header row's corner (no empty header row) and marks a long table (a sticky header
on a phone) and a table wide on purpose for the book's CSS. :func:`glue` glues a
number for the prose with a tolerance kind of :data:`TOLERANCES`, which nbval
(``tools/nbval_numbers.py``) applies when a new execution prints other last digits.
"""

from __future__ import annotations

import hashlib
from collections.abc import Mapping, Sequence
from types import MappingProxyType

import numpy as np
import pandas as pd

from vaultlib.segments import SEGMENT_NAMES, BodyModel
from vaultlib.views.headers import (  # noqa: F401  (re-exported for the chapters)
    IDENTIFIER,
    _corner,
    _label,
    check_headers,
    reader_units,
    variable_labels,
    with_units,
)

#: How far a glued number may move between two executions before nbval fails its cell: kind ->
#: (rtol, atol), the values a and b agreeing when ``|a - b| <= atol + rtol * max(|a|, |b|)``.
#: "exact": computed the same way every time, only round-off differs; "search": the result of
#: an iterative search, which stops at its own tolerance; "zero": zero up to round-off, so an
#: absolute tolerance; "count": None, never compared (the chapter asserts its range itself);
#: "path": None, never compared either: a number of one search's path (which runs reach the best,
#: the value a budgeted solver stops at), which the processor's last bits change (the chapter
#: asserts its range, and says on the page that it is this build's).
TOLERANCES: Mapping[str, tuple[float, float] | None] = MappingProxyType(
    {"exact": (1e-9, 0.0), "search": (1e-6, 0.0), "zero": (0.0, 1e-6), "count": None,
     "path": None}
)  # fmt: skip

#: The HTML class of a table cell holding a count (:func:`table`'s ``counts``), which nbval does
#: not compare.
COUNT_CLASS = "vaultbook-count"

#: The HTML classes :func:`table` adds: a table of more than :data:`LONG_ROWS` rows (on a phone
#: its header row and first column stay in view while it scrolls, ``book/_css/vaultbook.css``),
#: and a table marked wide on purpose (``wide=True``), which may be wider than the text column.
LONG_CLASS, WIDE_CLASS = "vaultbook-long", "vaultbook-wide"
LONG_ROWS = 15


def body_table(body: BodyModel) -> pd.DataFrame:
    """The body model as a table indexed by segment (SI units in the column names)."""
    return pd.DataFrame(
        {
            "length (m)": body.length,
            "mass (kg)": body.mass,
            "com (m)": body.com,
            "inertia (kg m^2)": body.inertia,  # Table IV.2's names; table() prints kg m²
        },
        index=pd.Index(SEGMENT_NAMES, name="segment"),
    )


def compare(thesis: pd.Series, ours: pd.Series, *, decimals=None) -> pd.DataFrame:
    """Thesis value, our value and their difference, aligned on the index.

    Parameters
    ----------
    thesis, ours : pandas.Series
        Values indexed by the same keys (e.g. variable or segment names).
    decimals : int or pandas.Series, optional, keyword-only
        Digits the thesis printed. When given, a column ``same to printed digits`` says whether
        our value rounds to the thesis's.

    Returns
    -------
    pandas.DataFrame
        Columns ``thesis``, ``ours``, ``difference`` (ours - thesis) and optionally
        ``same to printed digits``.

    Raises
    ------
    ValueError
        If the two series do not hold the same keys.
    """
    missing = set(thesis.index) ^ set(ours.index)
    if missing:
        raise ValueError(f"thesis and ours must hold the same keys; unmatched: {sorted(missing)}")
    ours = ours.reindex(thesis.index).astype(float)
    out = pd.DataFrame({"thesis": thesis.astype(float), "ours": ours})
    out["difference"] = out["ours"] - out["thesis"]
    if decimals is not None:
        dec = pd.Series(decimals, index=thesis.index) if np.isscalar(decimals) else decimals
        dec = dec.reindex(thesis.index).astype(int)
        same = [
            round(o, d) == round(t, d)
            for o, t, d in zip(out["ours"], out["thesis"], dec, strict=True)
        ]
        out["same to printed digits"] = same
    return out


def _text(value) -> str | None:
    """Text of a value that is not a number: None for numbers (formatted by their column)."""
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, Mapping):
        return ", ".join(f"{k} = {_text(v) or f'{v:g}'}" for k, v in value.items())
    if isinstance(value, list | tuple | np.ndarray):
        return ", ".join(_text(v) or f"{v:g}" for v in value)
    if isinstance(value, int | float | np.number) or value is None:
        return None
    return reader_units(str(value))


def _number(value, decimals: int, scale: float | None) -> str:
    """``value`` to ``decimals`` decimals (integers as integers, never ``-0``, NaN as a dash).

    ``scale`` is the largest magnitude of the column: a column whose values all round to zero
    is printed in two significant digits instead of as zeros (None: the value's own magnitude).
    """
    if value is None or (isinstance(value, float | np.floating) and np.isnan(value)):
        return "–"
    if isinstance(value, int | np.integer):
        return f"{int(value):d}"
    v = float(value)
    if not np.isfinite(v):
        return "∞" if v > 0 else "−∞"
    if scale is None:
        scale = abs(v)
    if 0 < scale < 0.5 * 10.0**-decimals:
        return f"{v:.2g}"
    text = f"{v:.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text) == 0 else text


def _counted(column: str, values: pd.Series):
    """The formatter of a ``counts`` column: each whole number in a span nbval skips."""
    numbers = pd.to_numeric(values, errors="coerce")
    finite = numbers[np.isfinite(numbers)]
    if values.dtype.kind not in "iuf" or (finite % 1 != 0).any():
        raise ValueError(f"counts: column {column!r} holds values that are not whole numbers")

    def fmt(v):
        text = _number(v, 0, 1.0)
        return f'<span class="{COUNT_CLASS}">{text}</span>' if text[-1].isdigit() else text

    return fmt


def table(
    data,
    *,
    decimals: int | Mapping[str, int] = 3,
    units=None,
    uuid=None,
    counts: Sequence[str] = (),
    row_decimals: Mapping | None = None,
    wide: bool = False,
):
    """A table for readers: a pandas Styler with every cell formatted once, the same way.

    Headers are reader words with units (:func:`check_headers`, in the browser test), powers
    printed as superscripts (``kg m^2`` as ``kg m²``), float labels without trailing zeros; an
    unnamed 0..n index is hidden, the index's name is written in the header row's corner (no
    header row of its own), a table of more than :data:`LONG_ROWS` rows is marked
    :data:`LONG_CLASS` (its header and first column stay in view on a phone).

    Parameters
    ----------
    data : pandas.DataFrame, pandas.Series or mapping
        A Series becomes a one-column table (its name, or ``value``); a mapping a table of its
        keys and values (e.g. a solver's options).
    decimals : int or mapping of column to int, keyword-only
        Decimals of the float columns; a column of whole numbers (``float`` counts), or a row of
        whole numbers of at least 10 in an all-float table (a transposed table's counts), is
        printed as integers, booleans as yes/no, dicts and lists as ``key = value`` prose.
    units : mapping of column to str, optional, keyword-only
        Appended to the column names: ``{"HVTO": "m/s"}`` gives ``HVTO (m/s)``.
    uuid : str, optional, keyword-only
        Id of the HTML table; by default one derived from the table's content, so the same
        table gives the same HTML on every run.
    counts : sequence of str, keyword-only
        Columns of counts that may differ from one execution to the next (e.g. a search's
        function evaluations): their whole numbers are printed as integers inside
        ``<span class="vaultbook-count">``, which nbval does not compare.
    row_decimals : mapping of row label to int, optional, keyword-only
        Decimals of a row's float cells, for a table whose rows carry different units (a key
        is a row label or, in a multi-level index, a label of its last level); a column named
        in a ``decimals`` mapping, or in ``counts``, keeps its own.
    wide : bool, keyword-only
        The table is wider than the text column on purpose (it cannot be split or transposed
        sensibly): marked :data:`WIDE_CLASS`, which the browser test lets be wider.

    Returns
    -------
    pandas.io.formats.style.Styler
        Renders every row and column (no ``…``), no dtype footer.

    Raises
    ------
    ValueError
        If a column of ``counts`` is not in the table or holds other than whole numbers.

    Notes
    -----
    The chapter words its own headers: the browser test applies :func:`check_headers` to every
    table of the book's build, so none of them reads as code. The table itself does not refuse
    an identifier, because labels also come from the data: a gymnast's trial may be called
    ``lena_first``, and a book on it must show that name as it is.

    Examples
    --------
    >>> html = table(pd.DataFrame({"x": [-0.0001, 3.0], "n": [2.0, 3.0]})).to_html()
    >>> "-0.000" in html, ">0.000<" in html, ">3.000<" in html, ">2<" in html
    (False, True, True, True)
    """
    if isinstance(data, pd.Series):
        frame = data.to_frame(data.name if data.name is not None else "value")
    elif isinstance(data, Mapping):
        frame = pd.Series(dict(data), dtype=object).to_frame("value")
    else:
        frame = pd.DataFrame(data)
    missing = [c for c in counts if c not in frame.columns]
    if missing:
        raise ValueError(f"counts names columns {missing} not in the table")
    if units:
        counts = [f"{c} ({units[c]})" if c in units else c for c in counts]
        frame = frame.rename(columns={c: f"{c} ({u})" for c, u in units.items()})
        if isinstance(decimals, Mapping):
            decimals = {(f"{c} ({units[c]})" if c in units else c): d for c, d in decimals.items()}
    formats, wholes = {}, set()
    for column in frame.columns:
        d = decimals.get(column, 3) if isinstance(decimals, Mapping) else decimals
        values = frame[column]
        numbers = pd.to_numeric(values, errors="coerce")
        finite = numbers[np.isfinite(numbers)]
        whole = values.dtype.kind in "iuf" and len(finite) and (finite % 1 == 0).all()
        scale = float(finite.abs().max()) if len(finite) else 1.0
        wholes |= {column} if whole else set()
        if values.dtype.kind == "O":  # mixed values (options): each number on its own scale
            scale = None

        def fmt(v, d=0 if whole else d, scale=scale):
            return _text(v) or _number(v, d, scale)

        formats[column] = _counted(column, values) if column in counts else fmt
    if uuid is None:
        digest = hashlib.sha1(
            frame.to_json(orient="split", default_handler=str).encode(), usedforsecurity=False
        )
        uuid = "t" + digest.hexdigest()[:10]
    bare = frame.index.name is None and frame.index.equals(pd.RangeIndex(len(frame)))
    frame = _corner(frame)
    styler = frame.style.format(formats).set_uuid(uuid)
    classes = ["dataframe", "vaultbook-table"]  # the theme's look, then the book's
    classes += [LONG_CLASS] if len(frame) > LONG_ROWS else []
    classes += [WIDE_CLASS] if wide else []
    styler = styler.set_table_attributes(f'class="{" ".join(classes)}"')
    text = [c for c in frame.columns if frame[c].dtype.kind not in "iufb"]
    if text and frame.columns.is_unique:  # words read from the left, numbers from the right
        styler = styler.set_properties(subset=text, **{"text-align": "left"})
    floats = all(frame[c].dtype.kind == "f" for c in frame.columns)
    if floats and frame.index.is_unique and frame.columns.is_unique:
        for row, values in frame.iterrows():  # the count rows of a transposed table
            v = values.to_numpy(dtype=float)
            if np.isfinite(v).all() and (v % 1 == 0).all() and (np.abs(v[v != 0]) >= 10).all():
                columns = [c for c in frame.columns if c not in counts] if counts else slice(None)
                whole_row = ([row], columns)
                styler = styler.format(lambda x: _number(x, 0, 1.0), subset=whole_row)
    if row_decimals:
        named = set(decimals) if isinstance(decimals, Mapping) else set()
        own = [c for c in frame.columns if c not in named | set(counts) | wholes]
        own = [c for c in own if frame[c].dtype.kind == "f"]
        for row in frame.index:
            key = row if row in row_decimals else row[-1] if isinstance(row, tuple) else None
            if own and key in row_decimals:
                cells = frame.loc[[row], own].to_numpy(dtype=float)
                finite = np.abs(cells[np.isfinite(cells)])
                scale = float(finite.max()) if finite.size else 1.0
                d = row_decimals[key]
                styler = styler.format(lambda v, d=d, s=scale: _number(v, d, s),
                                       subset=([row], own))  # fmt: skip
    styler = styler.format_index(_label, axis=0).format_index(_label, axis=1)
    if bare:  # a 0..n row number says nothing to a reader
        styler = styler.hide(axis="index")
    return styler


class _Tolerant:
    """A glued value with its tolerance: IPython shows it as the value's repr, with the
    tolerance as the output's metadata (myst-nb's glue adds its own to it)."""

    def __init__(self, value, tolerance: dict):
        self.value = value
        self.tolerance = tolerance

    def _repr_mimebundle_(self, include=None, exclude=None):
        return {"text/plain": repr(self.value)}, {"vaultbook": dict(self.tolerance)}


def glue(name: str, value, *, kind: str = "exact", atol: float | None = None) -> None:
    """Glue a number for the prose (myst-nb), as a plain Python value, without displaying it.

    Parameters
    ----------
    name : str
        The glue key the prose names (``{glue:text}`name:.3f` ``).
    value : object
        Stored as its repr. NumPy scalars are converted to Python scalars first: their repr
        (``np.float64(...)``) cannot be formatted by ``{glue:text}`` roles.
    kind : str, keyword-only
        How far another execution may move the value before nbval fails the cell: a key of
        :data:`TOLERANCES`. The default, "exact", leaves the output as myst-nb's glue makes it;
        the other kinds add ``{"vaultbook": {"kind": ..., "rtol": ..., "atol": ...}}`` to the
        output's metadata.
    atol : float, optional, keyword-only
        Absolute tolerance in the value's own unit, >= 0, in place of the kind's (meant for
        "zero": a value that is zero up to the round-off of terms of that size).

    Raises
    ------
    ValueError
        If ``kind`` is not a key of :data:`TOLERANCES`, or ``atol`` is negative, not finite or
        given for a "count" (which is never compared).
    """
    from myst_nb import glue as _glue

    if kind not in TOLERANCES:
        raise ValueError(f"kind must be one of {list(TOLERANCES)}, not {kind!r}")
    if atol is not None:
        if TOLERANCES[kind] is None:
            raise ValueError(f"a {kind!r} is never compared: it takes no atol")
        atol = float(atol)
        if not (np.isfinite(atol) and atol >= 0):
            raise ValueError(f"atol must be a finite number >= 0, not {atol!r}")
    if isinstance(value, np.generic):
        value = value.item()
    if kind != "exact" or atol is not None:
        rtol, kind_atol = TOLERANCES[kind] or (None, None)
        tolerance = {"kind": kind, "rtol": rtol, "atol": kind_atol if atol is None else atol}
        value = _Tolerant(value, tolerance)
    _glue(name, value, display=False)


def glue_figure(name: str, fig) -> None:
    """Glue a matplotlib figure for a ``{glue:figure}`` (or another page's ``{glue}``) and close
    it, so the cell shows nothing of its own."""
    import matplotlib.pyplot as plt
    from myst_nb import glue as _glue

    _glue(name, fig, display=False)
    plt.close(fig)


def change_words(delta: float, more: str, less: str, *, unit: str, scale: float = 1.0,
                 decimals: int = 2) -> str:  # fmt: skip
    """A signed change in words: ``change_words(0.123, "higher", "lower", unit="cm",
    scale=100, decimals=0)`` is ``"12 cm higher"``; the word follows the sign."""
    return f"{abs(delta) * scale:.{decimals}f} {unit} {more if delta > 0 else less}"


def flag_deviations(
    frame: pd.DataFrame,
    *,
    column: str = "z",
    threshold: float = 2.0,
    highlight=("measured", "z"),
    uuid: str = "table",
    decimals: int = 3,
):
    """A styled table whose rows with ``|frame[column]| > threshold`` are highlighted.

    Returns a pandas Styler with a fixed ``uuid`` so that the HTML is the same on every run
    (the notebooks' stored outputs are compared by nbval).
    """

    def colour(row):
        bad = abs(row[column]) > threshold
        return ["background-color: #fde0dc" if bad and c in highlight else "" for c in row.index]

    return table(frame, decimals=decimals, uuid=uuid).apply(colour, axis=1)


def flag_cells(frame: pd.DataFrame, rules, *, uuid: str = "table",
               decimals: int | Mapping[str, int] = 3, row_decimals: Mapping | None = None,
               wide: bool = False):  # fmt: skip
    """A styled table whose cells are highlighted by several rules, each in its own colour.

    Parameters
    ----------
    frame : pandas.DataFrame
        Numeric columns, formatted with ``decimals`` decimals.
    rules : mapping of str to (boolean Series, sequence of str)
        CSS colour -> (mask, columns): in the rows where the mask is True, those columns get
        that background; a later rule wins a cell two rules share. The mask is a boolean
        Series with the table's index, or an array of its length (NaN counts as False).
    uuid : str, keyword-only
        Fixed id of the HTML table, so that the stored output is the same on every run.
    decimals, row_decimals, wide : keyword-only
        As :func:`table`'s (``wide``: wider than the text column on purpose).

    Returns
    -------
    pandas.io.formats.style.Styler
        :func:`table`'s, with its header rules.
    """
    style = pd.DataFrame("", index=frame.index, columns=frame.columns)
    for colour, (mask, columns) in rules.items():
        if isinstance(mask, pd.Series) and not mask.index.equals(frame.index):
            raise ValueError(f"rule {colour!r}: the mask's index is not the table's")
        rows = pd.Series(np.asarray(mask), index=frame.index).fillna(False).astype(bool)
        missing = [c for c in columns if c not in frame.columns]
        if missing:
            raise ValueError(f"rule {colour!r} names columns {missing} not in the table")
        style.loc[rows, list(columns)] = f"background-color: {colour}"
    styler = table(frame, decimals=decimals, uuid=uuid, row_decimals=row_decimals, wide=wide)
    return styler.apply(lambda _: style.set_axis(styler.data.columns, axis=1), axis=None)
