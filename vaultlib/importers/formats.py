"""Readers for the exports of common digitizing tools: point trajectories, before calibration.

Each reader returns :class:`Tracks`: the tool's point names, their x, y per row in the file's
units (NaN where a point is missing), the frame numbers or times of the rows, and what the
file itself says about units and axes. Mapping to the six joints, calibration to metres, gap
handling and events are done by :func:`vaultlib.importers.import_trial`.

Layouts read (as documented by each tool; see ``book/own-film.md``):

Kinovea's two layouts are read by :mod:`vaultlib.importers.kinovea`:

* **Kinovea**, current CSV export (``ExporterCSV``): one header row ``"Time",
  "<object>/<point>/X", "<object>/<point>/Y", ...``, every field quoted, ``,`` (or the locale's
  list separator, e.g. ``;``) between fields, the locale's decimal separator (``"1,5"``), empty
  cells where a point has no position; the time is in s, ms or frames.
* **Kinovea**, text export of the 0.8/0.9 "Export to spreadsheet" menu (Gnuplot ``.txt``):
  ``#Kinovea Trajectory data export``, ``#T X Y``, then one block a track (``# name`` line,
  rows ``time x y``, blank line between blocks); the time may be a timecode ``h:mm:ss:cc``.
* **Tracker** (Open Source Physics) data export: optional ``#multi:`` line, a row of track
  names (each above its first column), a row ``t, x, y, ...``; any delimiter.
* **DLTdv** ``*xypts.csv``: ``pt1_cam1_X, pt1_cam1_Y, ...``, one row a frame, ``NaN`` missing.
* **DeepLabCut** CSV: header rows ``scorer``, (``individuals``,) ``bodyparts``, ``coords``
  with ``x, y, likelihood`` per body part (predictions, one row a frame) or ``x, y`` (the
  labelled frames of ``CollectedData_*.csv``, one row an extracted image); pixels, y down.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vaultlib.film import limits
from vaultlib.film.checks import TrialFormatError

FORMATS = ("kinovea", "tracker", "dltdv", "deeplabcut")
DLC_PCUTOFF = 0.6  # DeepLabCut's default p-cutoff (config.yaml "pcutoff")
# lines of an export: Kinovea's text export has one a point and frame, ~10 points at most
MAX_EXPORT_LINES = 10 * limits.MAX_FRAMES
# longest line of an export (characters): a row of ~50 points; also below the csv module's
# field limit (131 072), so no cell can exceed it
MAX_LINE_CHARS = 100_000
_MISSING = ("", "nan", "NaN", "NAN", "NA", "na", "-")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")  # ASCII digits
_DELIMITERS = (",", ";", "\t")


@dataclass(frozen=True, eq=False)
class Tracks:
    """Point trajectories as a tool exported them.

    Attributes
    ----------
    names : tuple of str
        The tool's point names, p of them.
    xy : ndarray, shape (n, p, 2)
        x, y of each point in the file's units; NaN where missing.
    frames : ndarray of int, shape (n,), or None
        Frame numbers of the rows, when the file gives them (else None).
    time : ndarray, shape (n,), or None
        Time of the rows (s), when the file gives it.
    units : str or None
        Units the file states (``"pixel"`` for image coordinates), or None when it is silent.
    y_down : bool or None
        True when the format's y axis points down (image rows), None when the file does not say.
    tool : str
        One of :data:`FORMATS`.
    source : str
        The file read.
    low_confidence : dict
        Point name -> frame numbers (or row indices) blanked for a low likelihood (DeepLabCut).
    notes : tuple of str
        What the file holds besides trajectories and the reader skipped (Kinovea's key images,
        lengths, angles, stopwatches...), one sentence each; recorded in the imported trial's
        ``meta["import"]["skipped"]``.
    rate : float or None
        The frame rate the file declares (frames/s; TRC's ``DataRate``, checked against its
        time column), which the import takes as the trial's; None when it declares none.
    """

    names: tuple
    xy: np.ndarray
    frames: np.ndarray | None
    time: np.ndarray | None
    units: str | None
    y_down: bool | None
    tool: str
    source: str
    low_confidence: dict = field(default_factory=dict)
    notes: tuple = ()
    rate: float | None = None


def number(cell: str, *, source: str, where: str) -> float:
    """A numeric cell: decimal point or comma, scientific notation; NaN for an empty cell."""
    text = cell.strip().strip('"').strip()
    if text in _MISSING:
        return np.nan
    if "," in text:
        if "." in text:
            raise TrialFormatError(
                f"{source}: {where}: {cell!r} has both ',' and '.'; thousands separators are "
                "not read: export the numbers without them"
            )
        text = text.replace(",", ".")
    if not _NUMBER.fullmatch(text):
        raise TrialFormatError(f"{source}: {where}: {limits.quote(cell, 40)} is not a number")
    value = float(text)
    if not np.isfinite(value):
        raise TrialFormatError(f"{source}: {where}: {limits.quote(cell, 40)} is not finite")
    return value


def read_text(path) -> tuple[str, str]:
    """(text, source) of an export, its line endings made ``\\n`` (CR-only and CRLF read).

    UTF-8 (a byte-order mark allowed), UTF-16 with its byte-order mark, else ISO-8859-1
    (Kinovea 0.8 wrote it). Raises
    TrialFileNotFoundError (a FileNotFoundError) if the file is missing, TrialFormatError if
    it is empty, larger than :data:`vaultlib.film.limits.MAX_FILE_BYTES`, has more than
    :data:`MAX_EXPORT_LINES` lines or a line longer than :data:`MAX_LINE_CHARS`: all checked
    before any line is split.
    """
    path = Path(path)
    raw = limits.read_bytes(path, what="export file")
    try:
        if raw.startswith((b"\xff\xfe", b"\xfe\xff")):  # a spreadsheet's "Unicode text"
            text = raw.decode("utf-16")
        else:
            text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")  # Kinovea 0.8 wrote ISO-8859-1
    del raw
    if not text.strip():
        raise TrialFormatError(f"{path}: the file is empty")
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    if text.count("\n") > MAX_EXPORT_LINES:
        raise TrialFormatError(
            f"{path}: more than {MAX_EXPORT_LINES} lines, more than any export of a vault "
            "(vaultlib.importers.formats.MAX_EXPORT_LINES); is it the right file?"
        )
    lengths = [len(line) for line in text.split("\n")]
    if max(lengths) > MAX_LINE_CHARS:
        i = next(i for i, n in enumerate(lengths) if n > MAX_LINE_CHARS)
        raise TrialFormatError(
            f"{path}: line {i + 1} is {lengths[i]} characters long, more than the "
            f"{MAX_LINE_CHARS} of any export's row: not an export of point tracks"
        )
    return text, str(path)


def split(line: str, delimiter: str | None) -> list[str]:
    """Cells of one line (quotes honoured); ``None`` splits on runs of whitespace."""
    if delimiter is None:
        return line.split()
    return next(csv.reader([line], delimiter=delimiter))


def sniff(line: str, candidates=_DELIMITERS) -> str | None:
    """The delimiter among ``candidates`` that splits ``line`` into most cells (None: spaces)."""
    best, count = None, len(line.split())
    for d in candidates:
        n = len(split(line, d))
        if n > 1 and n >= count and (best is None or n > count):
            best, count = d, n
    return best


def detect(path, *, formats=FORMATS) -> str:
    """The tool that wrote ``path``, from its first lines (one of :data:`FORMATS`).

    ``formats`` are the formats an error names as the ones to pass (all that the caller reads).
    """
    text, source = read_text(path)
    lines = [ln for ln in text.splitlines() if ln.strip()][:4]
    first = lines[0].strip()
    if first.startswith("#Kinovea"):
        return "kinovea"
    if first.lower().startswith("#multi"):
        return "tracker"
    cells = [c.strip() for c in split(first, sniff(first))]
    if cells and cells[0].lower() == "time" and any(re.search(r"/[XY]$", c) for c in cells):
        return "kinovea"
    if cells and all(re.fullmatch(r"pt\d+_cam\d+_[XY]", c) for c in cells):
        return "dltdv"
    if cells and cells[0].lower() == "scorer":
        return "deeplabcut"
    for ln in lines[1:3]:
        c = [x.strip().lower() for x in split(ln, sniff(ln, _DELIMITERS))]
        if c and c[0] == "t" and "x" in c:
            return "tracker"
    raise TrialFormatError(
        f"{source}: cannot tell which tool wrote this file (first line {first[:60]!r}); pass "
        f"format= one of {tuple(formats)} (command line: --format)"
    )


def read_tracker(path) -> Tracks:
    """Tracker (OSP) data export: ``#multi:``, track names, ``t x y ...`` header, data."""
    text, source = read_text(path)
    lines = text.splitlines()
    head = next((i for i, ln in enumerate(lines) if _is_tracker_header(ln)), None)
    if head is None:
        raise TrialFormatError(f"{source}: no header row starting with 't' (t, x, y, ...)")
    delimiter = sniff(lines[head], (",", ";", "\t"))
    header = [c.strip() for c in split(lines[head], delimiter)]
    above = lines[head - 1] if head > 0 else ""
    if above.strip().lower().startswith("#multi") or not above.strip():
        raise TrialFormatError(f"{source}: line {head}: expected the row of track names")
    labels = [c.strip() for c in split(above, delimiter)]
    if len([c for c in labels if c]) == 1 and not labels[0].lower().startswith("#"):
        labels = [c for c in labels if c] * len(header)  # one track: its name above the table
    labels += [""] * (len(header) - len(labels))
    owner, current = [], ""
    for c in labels[: len(header)]:
        current = c or current
        owner.append(current)
    names, cols = [], {}
    for k, h in enumerate(header):
        if h.lower() in ("x", "y"):
            if not owner[k]:
                raise TrialFormatError(f"{source}: line {head}: column {k + 1} has no track name")
            if owner[k] not in cols:
                names.append(owner[k])
                cols[owner[k]] = [None, None]
            a = "xy".index(h.lower())
            if cols[owner[k]][a] is not None:
                raise TrialFormatError(f"{source}: track {owner[k]!r} has two {h!r} columns")
            cols[owner[k]][a] = k
    if not names or any(None in v for v in cols.values()):
        raise TrialFormatError(f"{source}: line {head + 1}: every track needs an x and a y column")
    data = [(i + 1, ln) for i, ln in enumerate(lines) if i > head and ln.strip()]
    if not data:
        raise TrialFormatError(f"{source}: a header and no data rows")
    limits.check_row_count(len(data), source=source)
    t = np.empty(len(data))
    xy = np.empty((len(data), len(names), 2))
    for r, (line_no, line) in enumerate(data):
        cells = split(line, delimiter)
        cells += [""] * (len(header) - len(cells))
        t[r] = number(cells[0], source=source, where=f"line {line_no}, column 't'")
        for p, name in enumerate(names):
            for a in range(2):
                k = cols[name][a]
                xy[r, p, a] = number(
                    cells[k], source=source, where=f"line {line_no}, {name} {'xy'[a]}"
                )
    if np.isnan(t).any():
        raise TrialFormatError(f"{source}: line {data[int(np.argmax(np.isnan(t)))][0]}: empty t")
    return Tracks(tuple(names), xy, None, t, None, None, "tracker", source)


def _is_tracker_header(line: str) -> bool:
    cells = [c.strip().lower() for c in split(line, sniff(line, (",", ";", "\t")))]
    return len(cells) >= 3 and cells[0] == "t" and "x" in cells and "y" in cells


def read_dltdv(path, *, camera: int = 1) -> Tracks:
    """DLTdv ``xypts.csv``: ``ptN_camC_X, ptN_camC_Y`` columns, frame = row number (from 1)."""
    text, source = read_text(path)
    lines = [ln for ln in text.splitlines() if ln.strip()]
    header = [c.strip() for c in split(lines[0], ",")]
    found = {}
    for k, h in enumerate(header):
        m = re.fullmatch(r"pt(\d+)_cam(\d+)_([XY])", h)
        if not m:
            raise TrialFormatError(f"{source}: line 1: column {h!r} is not 'ptN_camC_X' or '_Y'")
        if int(m.group(2)) == camera:
            found.setdefault(int(m.group(1)), [None, None])["XY".index(m.group(3))] = k
    if not found:
        cams = sorted({re.fullmatch(r"pt\d+_cam(\d+)_[XY]", h).group(1) for h in header})
        raise TrialFormatError(f"{source}: no columns of camera {camera}; cameras: {cams}")
    order = sorted(found)
    if len(lines) < 2:
        raise TrialFormatError(f"{source}: a header and no data rows")
    limits.check_row_count(len(lines) - 1, source=source)
    xy = np.empty((len(lines) - 1, len(order), 2))
    for r, line in enumerate(lines[1:]):
        cells = split(line, ",")
        if len(cells) != len(header):
            raise TrialFormatError(
                f"{source}: line {r + 2} has {len(cells)} cells, not {len(header)}"
            )
        for p, pt in enumerate(order):
            for a in range(2):
                k = found[pt][a]
                xy[r, p, a] = number(cells[k], source=source, where=f"line {r + 2}, {header[k]!r}")
    names = tuple(f"pt{pt}" for pt in order)
    frames = np.arange(1, len(xy) + 1, dtype=np.int64)
    return Tracks(names, xy, frames, None, "pixel", None, "dltdv", source)
