"""Compare two CSV or JSON files by their numbers, within a stated tolerance.

A file written with a fixed number of decimals changes in its last written digit when the
value it rounds sits within round-off of a rounding boundary (...5 in the next digit): another
CPU, another SIMD kernel of numpy or another BLAS moves the last bits of a computation, and a
value on the boundary then rounds the other way. Such files are compared here number by
number: each within ``atol + rtol * |expected|``, where ``atol`` is one unit of the last
written decimal (1e-6 for ``%.6f``) and ``rtol`` covers the round-off of a value written in
full. Everything that is not a number (header, row count, text cells, JSON keys, strings,
booleans, null, list lengths) must be equal.

:func:`csv_differences` and :func:`json_differences` return one line per difference (empty
when the files agree), so that a test reports every file and column at once.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Collection, Mapping
from pathlib import Path

__all__ = ["csv_differences", "json_differences", "MAX_LINES"]

MAX_LINES = 20  # differences listed per file; the rest are counted
_Path = tuple  # a JSON path: keys and list indices from the root


def _number(cell: str) -> float | None:
    try:
        value = float(cell)
    except ValueError:
        return None
    return value if math.isfinite(value) else None


def _units(deviation: float, atol: float) -> str:
    return f" ({deviation / atol:.3g} units of {atol:g})" if atol > 0 else ""


def _read_csv(path: Path) -> list[list[str]]:
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


def csv_differences(
    actual,
    expected,
    *,
    atol: float = 0.0,
    rtol: float = 1e-9,
    exact: Collection[str] = (),
    column_rtol: float = 0.0,
    name: str | None = None,
) -> list[str]:
    """The differences between two CSV tables with a header line, one line each.

    Parameters
    ----------
    actual, expected : path-like
        The files; ``expected`` is the reference the tolerance is relative to.
    atol : float, keyword-only
        Absolute tolerance of every numeric cell, in the file's units: one unit of the last
        decimal the writer writes (1e-6 for ``%.6f``).
    rtol : float, keyword-only
        Relative tolerance, of ``|expected|``.
    exact : collection of str, keyword-only
        Columns compared as text (integers that are not rounded when written, e.g. frames).
    column_rtol : float, keyword-only
        Tolerance relative to the largest magnitude of each column of ``expected``, added to
        the others: for the results of a search, accurate to a fraction of their scale (a
        joint acceleration that crosses zero is not accurate to a fraction of itself).
    name : str, keyword-only
        The file's name in the report; default the name of ``expected``.

    Returns
    -------
    list of str
        Empty when the header is the same, both have the same number of rows and of cells a
        row, every cell that is a number in both files is within ``atol + rtol * |expected|``
        and every other cell is the same text. Per column, the number of cells out of
        tolerance and the largest deviation (in units of ``atol``) are reported.
    """
    name = Path(expected).name if name is None else name
    got, want = _read_csv(Path(actual)), _read_csv(Path(expected))
    if not want:
        return [f"{name}: the expected file is empty"] if got else []
    if not got or got[0] != want[0]:
        return [f"{name}: header {got[0] if got else None} != {want[0]}"]
    header = want[0]
    if len(got) != len(want):
        return [f"{name}: {len(got) - 1} data rows != {len(want) - 1}"]
    lines, out = [], {}  # out: column -> [count, largest deviation, its line, got, want]
    scale = dict.fromkeys(header, 0.0)
    for ref in want[1:]:
        for column, e in zip(header, ref, strict=False):
            y = _number(e)
            if y is not None:
                scale[column] = max(scale[column], abs(y))
    for line, (row, ref) in enumerate(zip(got[1:], want[1:], strict=True), start=2):
        if len(row) != len(ref):
            lines.append(f"{name}: line {line} has {len(row)} cells != {len(ref)}")
            continue
        for column, a, e in zip(header, row, ref, strict=True):
            x, y = _number(a), _number(e)
            if column in exact or x is None or y is None:
                if a != e:
                    lines.append(f"{name}: line {line}, column {column!r}: {a!r} != {e!r}")
                continue
            deviation = abs(x - y)
            if deviation > atol + rtol * abs(y) + column_rtol * scale[column]:
                record = out.setdefault(column, [0, -1.0, 0, "", ""])
                record[0] += 1
                if deviation > record[1]:
                    record[1:] = [deviation, line, a, e]
    columns = [  # first: they summarise the numbers; then the cells of text, line by line
        f"{name}: column {column!r}: {count} of {len(want) - 1} cells beyond "
        f"{atol:g} + {rtol:g} |x|, the largest {worst:.3g}{_units(worst, atol)} at line "
        f"{line}: {a} != {e}"
        for column, (count, worst, line, a, e) in out.items()
    ]
    return _capped(name, columns + lines)


def _capped(name: str, lines: list[str]) -> list[str]:
    if len(lines) <= MAX_LINES:
        return lines
    return lines[:MAX_LINES] + [f"{name}: ... and {len(lines) - MAX_LINES} more differences"]


def _show(path: _Path) -> str:
    return "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".") or "."


def _kind(value) -> str:
    if value is None or isinstance(value, bool | str):
        return type(value).__name__
    if isinstance(value, int | float):
        return "number"
    return "object" if isinstance(value, dict) else "list"


def _walk(got, want, path: _Path, atol, rtol: float, lines: list) -> None:
    """Append (is a number, line) for each difference below ``path``."""
    where = _show(path)
    if _kind(got) != _kind(want):
        lines.append((False, f"{where}: {_kind(got)} {got!r:.60} != {_kind(want)} {want!r:.60}"))
    elif isinstance(want, dict):
        for key in sorted(set(got) ^ set(want)):
            side = "actual" if key in got else "expected"
            lines.append((False, f"{where}: key {key!r} only in the {side}"))
        for key in want:
            if key in got:
                _walk(got[key], want[key], (*path, key), atol, rtol, lines)
    elif isinstance(want, list):
        if len(got) != len(want):
            lines.append((False, f"{where}: list of {len(got)} != {len(want)}"))
            return
        for k, (a, e) in enumerate(zip(got, want, strict=True)):
            _walk(a, e, (*path, k), atol, rtol, lines)
    elif _kind(want) == "number":
        tol = max((v for p, v in atol.items() if path[: len(p)] == p), default=0.0)
        deviation = abs(got - want)
        if deviation > tol + rtol * abs(want):
            lines.append(
                (
                    True,
                    f"{where}: {got!r} != {want!r}, off by {deviation:.3g}"
                    f"{_units(deviation, tol)} > {tol:g} + {rtol:g} |x|",
                )
            )
    elif got != want:
        lines.append((False, f"{where}: {got!r} != {want!r}"))


def json_differences(
    actual,
    expected,
    *,
    rtol: float = 1e-9,
    atol: Mapping[tuple, float] | None = None,
    name: str | None = None,
) -> list[str]:
    """The differences between two JSON files, compared recursively, one line each.

    Parameters
    ----------
    actual, expected : path-like
        The files; ``expected`` is the reference the tolerance is relative to.
    rtol : float, keyword-only
        Relative tolerance of every number, of ``|expected|`` (JSON numbers written in full,
        as ``json.dumps`` does, round-trip exactly: only round-off of the computation moves).
    atol : mapping of tuple to float, keyword-only
        Absolute tolerances of numbers rounded before they were written, by path from the
        root (keys and list indices): ``{("horse", "end_x_m"): 1e-6}`` for a value rounded to
        6 decimals. A path applies to everything below it too.
    name : str, keyword-only
        The file's name in the report; default the name of ``expected``.

    Returns
    -------
    list of str
        Empty when both hold the same keys, strings, booleans and nulls, lists of the same
        lengths, and numbers within their tolerance; otherwise one line per difference, named
        by its path (``reconstruction.contact_coef[2][0]``), the differences that are not
        numbers (keys, strings, booleans, types, lengths) first.
    """
    name = Path(expected).name if name is None else name
    got = json.loads(Path(actual).read_text(encoding="utf-8"))
    want = json.loads(Path(expected).read_text(encoding="utf-8"))
    lines: list[tuple[bool, str]] = []  # (a number, the line)
    _walk(got, want, (), {tuple(k): v for k, v in (atol or {}).items()}, rtol, lines)
    return _capped(name, [f"{name}: {line}" for _, line in sorted(lines, key=lambda x: x[0])])
