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

import numpy as np

from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.formats import Tracks, number, read_text
from vaultlib.importers.unit_names import canonical_units

__all__ = ["parse_plane", "project", "read_trc"]

_PLANE = re.compile(r"(-?)([XYZ])(-?)([XYZ])")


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


def read_trc(path, *, plane=None) -> Tracks:
    """A TRC file's markers in the sagittal plane ``plane`` (see :func:`parse_plane`).

    Returns
    -------
    Tracks
        Marker names, (forward, up) coordinates in the file's units, the Frame# column as
        frames, the Time column (s) and the unit of the header's ``Units``; y up.
    """
    text, source = read_text(path)
    lines = text.splitlines()
    if not lines[0].startswith("PathFileType"):
        raise TrialFormatError(f"{source}: line 1: a TRC file starts with 'PathFileType'")
    if len(lines) < 5:
        raise TrialFormatError(f"{source}: a TRC header has 5 lines, the file {len(lines)}")
    keys, values = _cells(lines[1]), _cells(lines[2])
    header = dict(zip(keys, values, strict=False))
    for key in ("DataRate", "NumMarkers", "Units"):
        if not header.get(key):
            raise TrialFormatError(f"{source}: lines 2-3: no {key!r} value in the header")
    units = canonical_units(header["Units"], source=f"{source}: line 3: 'Units'")
    rate = number(header["DataRate"], source=source, where="line 3, 'DataRate'")
    names_row = _cells(lines[3])
    if names_row[:2] != ["Frame#", "Time"]:
        raise TrialFormatError(f"{source}: line 4 must start with 'Frame#', 'Time', got "
                               f"{names_row[:2]}")  # fmt: skip
    names = [c for c in names_row[2:] if c]
    n_markers = int(number(header["NumMarkers"], source=source, where="line 3, 'NumMarkers'"))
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
    data = [(i + 1, ln) for i, ln in enumerate(lines) if i > 4 and ln.strip()]
    if not data:
        raise TrialFormatError(f"{source}: a header and no data rows")
    width = 2 + 3 * n_markers
    frames = np.empty(len(data), dtype=np.int64)
    time = np.empty(len(data))
    xyz = np.empty((len(data), n_markers, 3))
    for r, (line_no, line) in enumerate(data):
        cells = _cells(line)
        while len(cells) > width and cells[-1] == "":
            cells.pop()  # trailing tabs
        if len(cells) > width or len(cells) < 2:
            raise TrialFormatError(
                f"{source}: line {line_no} has {len(cells)} cells, the header {width}"
            )
        cells += [""] * (width - len(cells))  # missing markers at the end of a row
        f = number(cells[0], source=source, where=f"line {line_no}, 'Frame#'")
        if not (np.isfinite(f) and f == int(f)):
            raise TrialFormatError(f"{source}: line {line_no}: Frame# {cells[0]!r} is not an "
                                   "integer")  # fmt: skip
        frames[r] = int(f)
        time[r] = number(cells[1], source=source, where=f"line {line_no}, 'Time'")
        if not np.isfinite(time[r]):
            raise TrialFormatError(f"{source}: line {line_no}: no time")
        for k, name in enumerate(names):
            for a in range(3):
                xyz[r, k, a] = number(
                    cells[2 + 3 * k + a], source=source, where=f"line {line_no}, {name} {'XYZ'[a]}"
                )
    # each row's time against its frame number at DataRate: within half a frame interval plus
    # the precision the times are written to (OpenSim and the markerless pipelines write 3
    # decimals: 0.017 s for frame 2 at 60 Hz), so rounding passes and a dropped frame does not
    written = _written_precision([_cells(line)[1] for _, line in data])
    tolerance = 0.5 / rate + written
    expected = time[0] + (frames - frames[0]) / rate
    off = np.flatnonzero(np.abs(time - expected) > tolerance)
    if off.size:
        i = int(off[0])
        raise TrialFormatError(
            f"{source}: line {data[i][0]}: time {time[i]:g} s and frame {frames[i]} disagree "
            f"with DataRate = {rate:g} frames/s: the frame's time is {expected[i]:.6g} s "
            f"(tolerance {tolerance:.3g} s: half a frame interval plus the "
            f"{written:g} s the times are written to); a frame is missing, or the rate is wrong"
        )
    xy = project(xyz, plane, source=source)
    return Tracks(tuple(names), xy, frames, time, units, False, "trc", source)
