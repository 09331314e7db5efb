"""The CSV half of a "vaultbook-trial/1" trial: reading the frame table and filling its gaps.

``NAME.csv`` has one row a frame, the columns :data:`COLUMNS` (``frame, time`` and the x, y of
wrist, elbow, shoulder, hip, knee, ankle) in any order. :func:`_read_csv` returns the raw numbers
in the file's units with NaN where a cell is empty; :func:`interpolate_gaps` interpolates short
interior gaps when asked to, and refuses them otherwise. Bad input raises a
:class:`~vaultlib.film.checks.TrialFormatError` naming the file and the column, frame and line; the
file is only read. Unit conversion and the checks on the metadata live in :mod:`vaultlib.film`.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from vaultlib.film import checks
from vaultlib.film.checks import TrialFormatError
from vaultlib.segments import JOINT_NAMES

COLUMNS = ("frame", "time") + tuple(f"{j}_{a}" for j in JOINT_NAMES for a in "xy")
_MISSING = ("", "nan", "NaN", "NAN", "NA")  # cells that mean "this point was not digitized"


def _read_header(header: list[str], source: Path) -> list[str]:
    names = [h.strip() for h in header]
    for name in names:
        if names.count(name) > 1:
            raise TrialFormatError(f"{source}: column {name!r} appears more than once")
    missing = [c for c in COLUMNS if c not in names]
    for name in names:
        if name not in COLUMNS:
            raise TrialFormatError(
                f"{source}: unexpected column {name!r}{checks.closest(name, missing)}; "
                f"expected columns {', '.join(COLUMNS)}"
            )
    if missing:
        raise TrialFormatError(f"{source}: missing column(s) {', '.join(map(repr, missing))}")
    return names


def _read_csv(csv_path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """frames (n,), time (n,), raw coordinates (n, 12) with NaN where missing, first line."""
    text = csv_path.read_bytes().decode("utf-8-sig")
    if not text.strip():
        raise TrialFormatError(f"{csv_path}: the data file is empty (no header, no rows)")
    reader = csv.reader(io.StringIO(text))
    names = _read_header(next(reader), csv_path)
    index = [names.index(c) for c in COLUMNS]
    rows, lines = [], []
    for row in reader:
        rows.append(row)
        lines.append(reader.line_num)
    while rows and not any(c.strip() for c in rows[-1]):  # trailing blank lines only
        rows.pop()
        lines.pop()
    if not rows:
        raise TrialFormatError(f"{csv_path}: the data file has a header but no data rows")
    n = len(rows)
    frames, time, raw = np.empty(n, dtype=np.int64), np.empty(n), np.empty((n, 12))
    for i, (row, line) in enumerate(zip(rows, lines, strict=True)):
        if len(row) != len(names):
            raise TrialFormatError(
                f"{csv_path}: line {line} has {len(row)} cells, the header has {len(names)}"
            )
        cells = [row[k].strip() for k in index]
        try:
            frames[i] = int(cells[0])
        except ValueError:
            raise TrialFormatError(
                f"{csv_path}: column 'frame' at line {line} must be an integer, got {cells[0]!r}"
            ) from None
        at = f"frame {frames[i]} (line {line})"
        for k, (col, cell) in enumerate(zip(COLUMNS[1:], cells[1:], strict=True)):
            if cell in _MISSING:
                if k == 0:
                    raise TrialFormatError(f"{csv_path}: column 'time' is empty at {at}")
                raw[i, k - 1] = np.nan
                continue
            try:
                value = float(cell)
            except ValueError:
                value = np.nan
            if not np.isfinite(value):
                raise TrialFormatError(
                    f"{csv_path}: column {col!r} at {at} is not a finite number: {cell!r}"
                )
            if k == 0:
                time[i] = value
            else:
                raw[i, k - 1] = value
    first_line = lines[0]
    if lines != list(range(first_line, first_line + n)):
        i = next(i for i in range(n) if lines[i] != first_line + i)
        raise TrialFormatError(f"{csv_path}: blank or multi-line row before line {lines[i]}")
    return frames, time, raw, first_line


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
