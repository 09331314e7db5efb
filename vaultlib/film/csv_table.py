"""The CSV half of a "vaultbook-trial/1" trial: reading the frame table and filling its gaps.

``NAME.csv`` has one row a frame, the columns :data:`COLUMNS` (``frame, time`` and the x, y of
wrist, elbow, shoulder, hip, knee, ankle) in any order, separated by commas, numbers with a
decimal point. :func:`read_csv` returns the raw numbers in the file's units with NaN where a
cell is empty; :func:`interpolate_gaps` interpolates short interior gaps when asked to, and
refuses them otherwise. Bad input raises a :class:`~vaultlib.film.checks.TrialFormatError`
naming the file and the column, frame and line; the file is only read.

A clean file (every cell a number, one row a line) is parsed by numpy's C reader
(:func:`numpy.loadtxt`); anything else (gaps, blank lines, quotes across lines, line endings
other than LF or CRLF, a cell that is not a number) is read again, line by line, by the exact
parser, which accepts or refuses with the line and column at fault. Both give the same arrays
for every file the first accepts. Unit conversion and the checks on the metadata live
elsewhere in :mod:`vaultlib.film`.
"""

from __future__ import annotations

import csv
import io
import re
import warnings
from pathlib import Path

import numpy as np

from vaultlib.film import checks, limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.segments import JOINT_NAMES

COLUMNS = ("frame", "time") + tuple(f"{j}_{a}" for j in JOINT_NAMES for a in "xy")
_MISSING = ("", "nan", "NaN", "NAN", "NA")  # cells that mean "this point was not digitized"
_INTEGER = re.compile(r"[+-]?[0-9]+")  # a frame number: ASCII digits, no decimal point
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")  # a decimal number
_MIN_ROW_BYTES = len(COLUMNS)  # a data row has at least 13 separators and a line break
MAX_HEADER_CHARS = 2_000  # the header of COLUMNS takes 153 characters; a longer one is another file

__all__ = ["COLUMNS", "read_csv", "interpolate_gaps"]


def _separator_hint(text: str) -> str:
    for sep, name in ((";", "semicolons"), ("\t", "tabs")):
        if sep in text:
            return (
                f"; the cells look separated by {name}: the format separates them by commas and "
                "writes numbers with a decimal point (export the CSV again with ',' as the list "
                "separator)"
            )
    return ""


def _read_header(header: list[str], source: Path) -> list[str]:
    names = [h.strip() for h in header]
    for name in names:
        if names.count(name) > 1:
            raise TrialFormatError(f"{source}: column {limits.quote(name)} appears more than once")
    missing = [c for c in COLUMNS if c not in names]
    for name in names:
        if name not in COLUMNS:
            hint = checks.closest(name, missing) or _separator_hint(name)
            raise TrialFormatError(
                f"{source}: line 1: unexpected column {limits.quote(name, 60)}{hint}; expected "
                f"columns {', '.join(COLUMNS)}"
            )
    if missing:
        raise TrialFormatError(f"{source}: missing column(s) {', '.join(map(repr, missing))}")
    return names


def _header(raw: bytes, source: Path) -> tuple[list[str], int]:
    """The column names of the first line, and the byte offset where that line ends."""
    ends = [i for i in (raw.find(b"\n"), raw.find(b"\r")) if i >= 0]
    end = min(ends) if ends else len(raw)
    if end > MAX_HEADER_CHARS:
        raise TrialFormatError(
            f"{source}: line 1 is {end} bytes long; the header of a trial is one line of the "
            f"column names ({', '.join(COLUMNS)})"
        )
    line = limits.decode_text(raw[:end], source=source, what="data file")
    try:
        header = next(csv.reader([line]))
    except (csv.Error, StopIteration) as err:
        raise TrialFormatError(f"{source}: line 1: not a CSV header: {err}") from None
    return _read_header(header, source), end


def read_csv(
    csv_path: Path, *, raw: bytes | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Frames (n,), time (n,), raw coordinates (n, 12) with NaN where missing, first data line.

    ``raw``, keyword-only: the file's bytes, already read (:func:`vaultlib.film.pair.read_pair`,
    which checks them against the metadata's hash); default: read ``csv_path``.

    Raises
    ------
    TrialFormatError
        For any file that is not a table of :data:`COLUMNS`, naming the line and column (or
        a file over :data:`~vaultlib.film.limits.MAX_FILE_BYTES` or with over
        :data:`~vaultlib.film.limits.MAX_FRAMES` rows, before reading its numbers).
    """
    csv_path = Path(csv_path)
    if raw is None:
        raw = limits.read_bytes(csv_path, what="data file")
    if not raw or raw.isspace():
        raise TrialFormatError(f"{csv_path}: the data file is empty (no header, no rows)")
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    end = len(raw)
    while raw[end - 1 : end] in (b" ", b"\t", b"\r", b"\n"):
        end -= 1
    if end != len(raw) - 1 or not raw.endswith(b"\n"):
        raw = raw[:end] + b"\n"  # trailing blank lines are allowed: dropped here
    names, _ = _header(raw, csv_path)
    crlf = b"\r" in raw
    lines = raw.count(b"\n") + (raw.count(b"\r") - raw.count(b"\r\n") if crlf else 0)
    limits.check_row_count(lines - 1, source=str(csv_path))
    fast = (
        None if crlf and raw.count(b"\r") != raw.count(b"\r\n") else _read_clean(raw, names, lines)
    )
    if fast is not None:
        return fast
    return _read_exact(raw, names, csv_path, lines)


def _read_clean(raw: bytes, names: list[str], lines: int):
    """numpy's C reader on a clean file, or None when the file needs the exact parser.

    The table is read as one record a row; in the usual column order its 13 numbers after the
    frame are adjacent in memory, and are returned as a strided view, without a copy.
    """
    if lines < 2:
        return None
    dtype = np.dtype([(c, np.int64 if c == "frame" else np.float64) for c in names])
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # numpy's notes on empty lines: counted below
            table = np.loadtxt(io.BytesIO(raw), delimiter=",", skiprows=1, dtype=dtype,
                               comments=None, quotechar='"', ndmin=1, encoding="utf-8",
                               max_rows=lines)  # fmt: skip
    except (ValueError, UnicodeDecodeError):
        return None
    if len(table) != lines - 1:  # a blank line skipped, a quoted line break...
        return None
    frames = np.ascontiguousarray(table["frame"])
    if tuple(names) == COLUMNS:
        values = table.view(np.float64).reshape(len(table), len(COLUMNS))[:, 1:]
    else:
        values = np.empty((len(table), len(COLUMNS) - 1))
        for k, c in enumerate(COLUMNS[1:]):
            values[:, k] = table[c]
    del table
    if not np.isfinite(values.min()) or not np.isfinite(values.max()):  # NaN, inf: exact parser
        return None
    if max(-frames.min(), frames.max()) > limits.MAX_FRAME_NUMBER:
        return None
    return frames, np.ascontiguousarray(values[:, 0]), values[:, 1:], 2


def _read_exact(raw: bytes, names: list[str], csv_path: Path, lines: int):
    """The line-by-line parser: accepts what the format allows, else names line and column."""
    text = limits.decode_text(raw, source=csv_path, what="data file")
    reader = csv.reader(io.StringIO(text, newline=""))
    index = [names.index(c) for c in COLUMNS]
    rows = min(lines, len(raw) // _MIN_ROW_BYTES + 1)  # never more than the bytes can hold
    frames, values = np.empty(rows, dtype=np.int64), np.empty((rows, 13))
    n, first = 0, None
    try:
        next(reader)
        previous = reader.line_num  # 1 unless the header has a quoted line break
        for row in reader:
            line = reader.line_num
            if not any(c.strip() for c in row):  # a data row follows: trailing ones are gone
                raise TrialFormatError(
                    f"{csv_path}: line {line} is blank, between data rows; remove it (one row "
                    "a line, no blank lines)"
                )
            if line != previous + 1:
                raise TrialFormatError(
                    f"{csv_path}: the row ending at line {line} spans several lines (a quoted "
                    "line break?); one row a line"
                )
            previous = line
            if len(row) != len(names):
                hint = _separator_hint(",".join(row)) if len(row) == 1 else ""
                if len(row) > len(names) and any(_INTEGER.fullmatch(c.strip()) for c in row):
                    hint = "; decimal commas? the format writes numbers with a decimal point"
                raise TrialFormatError(
                    f"{csv_path}: line {line} has {len(row)} cells, the header has "
                    f"{len(names)}{hint}"
                )
            _parse_row([row[k].strip() for k in index], n, frames, values, csv_path, line)
            first = line if first is None else first
            n += 1
    except csv.Error as err:
        raise TrialFormatError(
            f"{csv_path}: line {reader.line_num}: not readable as CSV: {err}"
        ) from None
    if not n:
        raise TrialFormatError(f"{csv_path}: the data file has a header but no data rows")
    return frames[:n].copy(), values[:n, 0].copy(), values[:n, 1:].copy(), first


def _parse_row(cells, i, frames, values, csv_path, line) -> None:
    if not _INTEGER.fullmatch(cells[0]):
        raise TrialFormatError(
            f"{csv_path}: column 'frame' at line {line} must be an integer, got "
            f"{limits.quote(cells[0], 40)}"
        )
    frame = int(cells[0]) if len(cells[0]) < 20 else limits.MAX_FRAME_NUMBER + 1
    if abs(frame) > limits.MAX_FRAME_NUMBER:
        raise TrialFormatError(
            f"{csv_path}: column 'frame' at line {line} is {limits.quote(cells[0], 40)}, beyond "
            f"+-{limits.MAX_FRAME_NUMBER:g}, the largest frame number read"
        )
    frames[i] = frame
    at = f"frame {frame} (line {line})"
    for k, (col, cell) in enumerate(zip(COLUMNS[1:], cells[1:], strict=True)):
        if cell in _MISSING:
            if k == 0:
                raise TrialFormatError(f"{csv_path}: column 'time' is empty at {at}")
            values[i, k] = np.nan
            continue
        value = float(cell) if _NUMBER.fullmatch(cell) else np.nan
        if not np.isfinite(value):
            raise TrialFormatError(
                f"{csv_path}: column {col!r} at {at} is not a finite number: "
                f"{limits.quote(cell, 40)}" + ("; use a decimal point" if "," in cell else "")
            )
        values[i, k] = value


def interpolate_gaps(raw, frames, time, max_gap, *, source, first_line) -> tuple[np.ndarray, list]:
    """Cubic-spline interpolation of interior gaps of <= max_gap frames, column by column."""
    missing = np.isnan(raw)
    if not missing.any():
        return raw, []
    i, k = np.argwhere(missing)[0]
    where = checks.where(frames, int(i), first_line)
    if max_gap is None:
        raise TrialFormatError(
            f"{source}: column {COLUMNS[2 + k]!r} is empty (missing marker) at {where}; "
            f"{int(missing.sum())} empty cells in all. Nothing is guessed: pass fill_gaps=N to "
            "interpolate gaps of up to N frames (reported in meta['gaps_filled'])"
        )
    if isinstance(max_gap, bool) or not isinstance(max_gap, int) or max_gap < 1:
        raise ValueError(f"fill_gaps must be a positive number of frames, got {max_gap!r}")
    from scipy.interpolate import CubicSpline  # only for gaps: `vaultbook check` stays light

    out = raw.copy()
    filled: dict[str, set] = {}
    for k in np.flatnonzero(missing.any(axis=0)):
        col, gap = COLUMNS[2 + k], missing[:, k]
        edges = np.flatnonzero(np.diff(np.r_[0, gap.astype(int), 0]))
        for start, stop in zip(edges[::2], edges[1::2], strict=True):
            at = checks.where(frames, int(start), first_line)
            if start == 0 or stop == len(gap):
                raise TrialFormatError(
                    f"{source}: column {col!r} is empty at the edge of the data from {at}; "
                    "gaps are interpolated only between digitized frames"
                )
            if stop - start > max_gap:
                raise TrialFormatError(
                    f"{source}: column {col!r} has a gap of {stop - start} frames from {at}, "
                    f"longer than fill_gaps = {max_gap}"
                )
        spline = CubicSpline(time[~gap], raw[~gap, k])
        out[gap, k] = spline(time[gap])
        filled.setdefault(JOINT_NAMES[k // 2], set()).update(int(f) for f in frames[gap])
    report = [{"joint": j, "frames": sorted(filled[j])} for j in JOINT_NAMES if j in filled]
    return out, report
