"""TRC marker files (OpenSim, Motion Analysis, Sports2D, OpenCap) and the choice of the plane.

A TRC file is tab-separated text:

* line 1: ``PathFileType  4  (X/Y/Z)  <file name>``;
* line 2: the names of the header values, ``DataRate CameraRate NumFrames NumMarkers Units
  OrigDataRate OrigDataStartFrame OrigNumFrames``; line 3: their values;
* line 4: ``Frame#  Time  <marker 1>  <blank>  <blank>  <marker 2> ...`` (a name above its X);
* line 5: ``X1 Y1 Z1 X2 Y2 Z2 ...`` below the markers;
* then (after an optional blank line) one row a frame: frame number, time (s), X Y Z per
  marker; an empty cell (or ``NaN``) where a marker is missing.

The film is planar: :func:`parse_plane` says which of the file's axes points forward (along the
run-up) and which points up, e.g. ``"XY"`` (OpenSim's convention: X forward, Y up) or ``"-ZY"``;
the third axis is dropped. Nothing is assumed: a 3-D file without ``plane`` is refused.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from vaultlib.film import checks, limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.formats import Tracks, number, read_text
from vaultlib.importers.unit_names import canonical_units

__all__ = ["parse_plane", "project", "read_trc"]

_PLANE = re.compile(r"(-?)([XYZ])(-?)([XYZ])")
_HEADER_LINES = 5
_CHUNK_BYTES = 2**20  # bytes read at a time when the lines are counted
# a row of only digits, signs, decimal points, exponents, tabs and spaces: parsed with numpy,
# _BATCH_ROWS at a time (each cell of any other row is read by formats.number, which names it)
_PLAIN = re.compile(r"[0-9eE.+\- \t]*")
_EMPTY = re.compile(r"(?:^|(?<=\t)) *(?=\t|$)")  # an empty cell
_BATCH_ROWS = 10_000


def parse_plane(plane, *, source: str = "plane") -> tuple[tuple[int, float], tuple[int, float]]:
    """((forward axis, sign), (up axis, sign)) of a plane such as ``"XY"`` or ``"-ZY"``.

    Parameters
    ----------
    plane : str
        Two of X, Y, Z: the file's axis pointing forward, then the one pointing up, each
        optionally preceded by ``-`` when the gymnast runs (or up points) towards its minus side.
    source : str, keyword-only
        The file, for the message.

    Examples
    --------
    >>> parse_plane("-ZY")
    ((2, -1.0), (1, 1.0))
    """
    m = _PLANE.fullmatch(str(plane).strip().upper()) if plane is not None else None
    if m is None or m.group(2) == m.group(4):
        raise TrialFormatError(
            f"{source}: plane must name the file's forward axis then its up axis, two different "
            f"letters of X, Y, Z each optionally preceded by '-' (e.g. 'XY', '-ZY'), got "
            f"{plane!r}; nothing is assumed (command line: --plane)"
        )
    fwd = ("XYZ".index(m.group(2)), -1.0 if m.group(1) else 1.0)
    up = ("XYZ".index(m.group(4)), -1.0 if m.group(3) else 1.0)
    return fwd, up


def project(xyz: np.ndarray, plane, *, source: str) -> np.ndarray:
    """The sagittal (forward, up) coordinates, shape (n, p, 2), of points xyz (n, p, 3)."""
    (f, sf), (u, su) = parse_plane(plane, source=source)
    return np.stack([sf * xyz[..., f], su * xyz[..., u]], axis=-1)


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.rstrip("\r\n").split("\t")]


def _written_precision(cells) -> float:
    """Half a unit of the last decimal the time cells are written with (s)."""
    decimals = max((len(c.strip().split(".")[1]) if "." in c else 0 for c in cells), default=0)
    return 0.5 * 10.0**-decimals


def _count_lines(path: Path, *, stop: int) -> int:
    """Lines of ``path`` (LF, CRLF or CR), counted in chunks without decoding; counting ends
    once more than ``stop`` are seen (so a huge file costs what ``stop`` lines cost)."""
    lf = cr = 0
    with path.open("rb") as f:
        while chunk := f.read(_CHUNK_BYTES):
            lf, cr = lf + chunk.count(b"\n"), cr + chunk.count(b"\r")
            if max(lf, cr) > stop:
                break
    return max(lf, cr)


def _rows_bounded(path, source: str) -> None:
    """Refuse a file larger than MAX_FILE_BYTES or with more lines than MAX_FRAMES rows need,
    before its text is read."""
    path = Path(path)
    if not path.is_file() or path.stat().st_size > limits.MAX_FILE_BYTES:
        limits.read_bytes(path, what="export file")  # raises: not found, or too large
    stop = limits.MAX_FRAMES + _HEADER_LINES + 1  # the header, a blank line, the rows
    if _count_lines(path, stop=stop) > stop:
        raise TrialFormatError(
            f"{source}: more than {stop} lines, so more than the {limits.MAX_FRAMES} rows "
            "(frames) a reader accepts (vaultlib.film.limits.MAX_FRAMES); cut the film to the "
            "vault before exporting it"
        )


def _count(cell: str, *, source: str, key: str, top: int) -> int:
    """A header's count (NumMarkers, NumFrames): an integer from 1 to ``top``."""
    value = number(cell, source=source, where=f"line 3, {key!r}")
    if not (np.isfinite(value) and value == int(value) and 1 <= value <= top):
        raise TrialFormatError(
            f"{source}: line 3: {key} = {limits.quote(cell, 40)} must be a whole number from 1 "
            f"to {top}; fix the header (or export the file again)"
        )
    return int(value)


def _read_cells(values, r, cells, data, names, source) -> None:
    """Row ``r``'s cells, one at a time (so "1,5", "-", "NA" are read): a bad cell is named by
    line and column."""
    for c, cell in enumerate(cells[: values.shape[1]]):  # beyond: empty (trailing tabs)
        what = ("Frame#", "Time")[c] if c < 2 else f"{names[(c - 2) // 3]} {'XYZ'[(c - 2) % 3]}"
        values[r, c] = number(cell, source=source, where=f"line {data[r][0]}, {what}")


def _read_batch(values, batch, rows, data, names, source) -> None:
    """The plain rows of ``batch`` at once (numpy parses the text); if one is not numbers after
    all ("1.2.3"), each of them is read cell by cell, naming the bad one. Empties the batch."""
    if not batch:
        return
    try:
        flat = np.array("\t".join(batch).split("\t"), dtype=float)
        values[rows] = flat.reshape(len(rows), values.shape[1])
    except ValueError:
        for r in rows:
            _read_cells(values, r, data[r][1].split("\t"), data, names, source)
    batch.clear()
    rows.clear()


def _parse_rows(data, width: int, names, source: str) -> np.ndarray:
    """(n, width) floats of the data rows (NaN where empty), each row checked for its width
    and every cell for a number; a bad cell is named by line and column."""
    values = np.full((len(data), width), np.nan)
    batch, rows = [], []  # plain rows (their text, empty cells as "nan"), their indices
    for r, (line_no, line) in enumerate(data):
        n = line.count("\t") + 1
        if n > width:
            cells = line.split("\t")
            while len(cells) > width and not cells[-1].strip():
                cells.pop()  # trailing tabs
            line, n = "\t".join(cells), len(cells)
        if n > width or n < 2:
            extra = (n - 2) / 3
            markers = f" ({extra:g} markers)" if extra == int(extra) and extra >= 0 else ""
            raise TrialFormatError(
                f"{source}: line {line_no} has {n} cells{markers}, the header {width} "
                f"(NumMarkers = {(width - 2) // 3} on line 3: Frame#, Time and X, Y, Z of each); "
                "the header's marker count and the rows disagree: export the file again"
            )
        if _PLAIN.fullmatch(line):  # the common row: read with the others at once, below
            if "\t\t" in line or line[-1] == "\t" or line[0] == "\t" or " " in line:
                line = _EMPTY.sub("nan", line)  # missing markers
            batch.append(line + "\tnan" * (width - n))
            rows.append(r)
            if len(batch) == _BATCH_ROWS:
                _read_batch(values, batch, rows, data, names, source)
            continue
        _read_cells(values, r, line.split("\t"), data, names, source)
    _read_batch(values, batch, rows, data, names, source)
    huge = np.argwhere(np.isinf(values))  # "1e999": a number, but beyond a float
    if huge.size:
        r, c = (int(v) for v in huge[0])
        raise TrialFormatError(
            f"{source}: line {data[r][0]}, column {c + 1}: "
            f"{limits.quote(data[r][1].split(chr(9))[c], 40)} is not finite"
        )
    return values


def read_trc(path, *, plane=None) -> Tracks:
    """A TRC file's markers in the sagittal plane ``plane`` (see :func:`parse_plane`).

    The header's ``DataRate`` is the frame rate: each row's time is checked against its frame
    number at that rate (within half a frame interval plus the precision the times are written
    to), and the times returned are the frames' times at ``DataRate``, so the rate a trial gets
    is the file's. ``NumMarkers`` and ``NumFrames`` must match the rows. The rows are counted
    (without reading the text) against :data:`vaultlib.film.limits.MAX_FRAMES` first.

    Returns
    -------
    Tracks
        Marker names, (forward, up) coordinates in the file's units, the Frame# column as
        frames, the frames' times at DataRate (s) and the unit of the header's ``Units``; y up.

    Raises
    ------
    TrialFormatError
        For any malformed file, naming the file, the line (and cell) and what to do.
    """
    _rows_bounded(path, str(path))
    text, source = read_text(path)
    lines = text.splitlines()
    if not lines[0].startswith("PathFileType"):
        raise TrialFormatError(f"{source}: line 1: a TRC file starts with 'PathFileType'")
    if len(lines) < _HEADER_LINES:
        raise TrialFormatError(f"{source}: a TRC header has 5 lines, the file {len(lines)}")
    keys, values = _cells(lines[1]), _cells(lines[2])
    header = dict(zip(keys, values, strict=False))
    for key in ("DataRate", "NumMarkers", "Units"):
        if not header.get(key):
            raise TrialFormatError(f"{source}: lines 2-3: no {key!r} value in the header")
    units = canonical_units(header["Units"], source=f"{source}: line 3: 'Units'")
    rate = number(header["DataRate"], source=source, where="line 3, 'DataRate'")
    rate = checks.check_positive_number(rate, source=f"{source}: line 3", key="DataRate",
                                        unit="frames/s")  # fmt: skip
    n_declared = None
    if header.get("NumFrames"):
        n_declared = _count(header["NumFrames"], source=source, key="NumFrames",
                            top=limits.MAX_FRAMES)  # fmt: skip
    names_row = _cells(lines[3])
    if names_row[:2] != ["Frame#", "Time"]:
        raise TrialFormatError(f"{source}: line 4 must start with 'Frame#', 'Time', got "
                               f"{names_row[:2]}")  # fmt: skip
    names = [c for c in names_row[2:] if c]
    n_markers = _count(header["NumMarkers"], source=source, key="NumMarkers",
                       top=max(1, len(names_row)))  # fmt: skip
    if len(names) != n_markers:
        raise TrialFormatError(
            f"{source}: line 4 names {len(names)} markers, line 3 says NumMarkers = {n_markers}"
        )
    for k, name in enumerate(names):
        col = 2 + 3 * k
        if len(names_row) <= col or names_row[col] != name:
            raise TrialFormatError(
                f"{source}: line 4: marker {name!r} must head columns {col + 1}-{col + 3} "
                "(its X, Y, Z)"
            )
    axes = _cells(lines[4])
    for k in range(n_markers):
        want = [f"{a}{k + 1}" for a in "XYZ"]
        got = axes[2 + 3 * k : 5 + 3 * k]
        if got != want:
            raise TrialFormatError(f"{source}: line 5: columns of {names[k]!r} must be {want}, "
                                   f"got {got}")  # fmt: skip
    data = [(i + 1, ln) for i, ln in enumerate(lines) if i >= _HEADER_LINES and ln.strip()]
    del lines, text
    if not data:
        raise TrialFormatError(f"{source}: a header and no data rows")
    values = _parse_rows(data, 2 + 3 * n_markers, names, source)
    frames, time = _frames_and_time(values[:, 0], values[:, 1], data, rate, source)
    span = int(frames.max() - frames.min()) + 1
    if n_declared is not None and n_declared not in (len(data), span):
        # rows missing inside the declared frames are a gap, reported frame by frame on import
        raise TrialFormatError(
            f"{source}: line 3 says NumFrames = {n_declared}, the file has {len(data)} data rows "
            f"(lines {data[0][0]}-{data[-1][0]}, frames {int(frames.min())}-{int(frames.max())})"
            "; rows are missing at the end, or the header is wrong: export the file again"
        )
    xy = project(values[:, 2:].reshape(len(data), n_markers, 3), plane, source=source)
    return Tracks(tuple(names), xy, frames, time, units, False, "trc", source, rate=rate)


def _frames_and_time(f, time, data, rate: float, source: str):
    """Frame numbers (int) and the frames' times at ``rate`` (s), after checking the Frame# and
    Time columns: integers within MAX_FRAME_NUMBER, times present and agreeing with the rate."""
    bad = np.flatnonzero(~(np.isfinite(f) & (f == np.round(f))))
    if bad.size:
        i = int(bad[0])
        cell = limits.quote(data[i][1].split("\t")[0], 40)
        raise TrialFormatError(f"{source}: line {data[i][0]}: Frame# {cell} is not an integer; "
                               "each row starts with its frame number")  # fmt: skip
    big = np.flatnonzero(np.abs(f) > limits.MAX_FRAME_NUMBER)
    if big.size:
        i = int(big[0])
        raise TrialFormatError(
            f"{source}: line {data[i][0]}: Frame# {f[i]:g} is beyond +-"
            f"{limits.MAX_FRAME_NUMBER:g}, the largest frame number read; the Frame# column is "
            "corrupt"
        )
    frames = f.astype(np.int64)
    missing = np.flatnonzero(~np.isfinite(time))
    if missing.size:
        raise TrialFormatError(f"{source}: line {data[int(missing[0])][0]}: no time")
    # each row's time against its frame number at DataRate: within half a frame interval plus
    # the precision the times are written to (OpenSim and the markerless pipelines write 3
    # decimals: 0.017 s for frame 2 at 60 Hz), so rounding passes and a dropped frame does not;
    # over n frames this bounds the time column's rate to DataRate within ~0.5/n, relative
    written = _written_precision([line.split("\t")[1] for _, line in data])
    tolerance = 0.5 / rate + written
    expected = time[0] + (frames - frames[0]) / rate
    off = np.flatnonzero(np.abs(time - expected) > tolerance)
    if off.size:
        i = int(off[0])
        span = time[-1] - time[0]
        seen = (
            f"; the time column's own rate is {(frames[-1] - frames[0]) / span:.6g} frames/s"
            if span > 0 and frames[-1] != frames[0] else ""
        )  # fmt: skip
        raise TrialFormatError(
            f"{source}: line {data[i][0]}: time {time[i]:g} s and frame {frames[i]} disagree "
            f"with DataRate = {rate:g} frames/s (line 3): the frame's time is {expected[i]:.6g} s"
            f" (tolerance {tolerance:.3g} s: half a frame interval plus the {written:g} s the "
            f"times are written to){seen}; a frame is missing, or the rate is wrong"
        )
    return frames, expected
