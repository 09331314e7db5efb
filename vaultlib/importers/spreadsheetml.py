"""Kinovea 0.8/0.9 "Export to spreadsheet" as an Excel 2003 XML workbook (SpreadsheetML).

The layout is the one of Kinovea's stylesheet ``kva2msxml-en.xsl`` (github.com/Kinovea/Kinovea,
``Tools/XML/Kva to Spreadsheets/``, GPL-2.0; read to learn the layout, nothing copied), which
Kinovea 0.8 applied to the ``.kva``. The workbook (``<?mso-application progid="Excel.Sheet"?>``,
namespace ``urn:schemas-microsoft-com:office:spreadsheet``) has, in its first ``<Worksheet>``,
one cell a value and one ``<Row>`` a line, tables separated by an empty row:

* tables that are not trajectories, each a title row (``Key Images``, ``Points``, ``Lines``,
  ``Angles``, ``Stopwatches``; French titles too), a header row (``Title``/``Name``, ``Time``,
  ``Length (cm)``, ``Key Image``...) and its rows: skipped, and each listed (title, first line,
  rows) in :attr:`Tracks.notes <vaultlib.importers.formats.Tracks>`;
* one table a track: a row ``Track``, a row ``Label :`` and the track's name, a row stating the
  units (``Coords (x,y:cm; t:time)``), a header ``x``, ``y``, ``t`` (the columns may come in
  any order: Kinovea writes x, y, t), then one row a frame. An older layout, the track's name
  alone and a header ``T X Y`` (``Time``/``Temps``), is read too. The time is a timecode
  ``h:mm:ss:cc`` (hundredths, so it repeats above 100 frames/s), seconds, or frames.

Rows are placed by their index in the block and the frame rate, as in the text export: a block
with missing frames is refused, naming the track and the line. Cells skipped with ``ss:Index``
are empty. Nothing is expanded before it is bounded: the workbook's rows are counted from its
bytes (:data:`MAX_ROWS`) before it is parsed, a cell's ``ss:Index`` and ``ss:MergeAcross`` must
stay within :data:`MAX_COLUMNS` (only cells holding text are kept), and the tracks' frames are
checked against :mod:`vaultlib.film.limits` before the frame grid is allocated. Parsing goes
through :mod:`defusedxml`: a document declaring entities (an "entity bomb") or referring to
external resources is refused; no entity is ever expanded.
"""

from __future__ import annotations

import math
import re
import unicodedata
import xml.parsers.expat
from pathlib import Path

import numpy as np

from vaultlib.film import checks, limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.formats import _NUMBER, Tracks, number
from vaultlib.importers.grid import beyond_frames
from vaultlib.importers.kinovea import _TIMECODE, _check_overlap, _timecode
from vaultlib.importers.unit_names import canonical_units

__all__ = ["MAX_ROWS", "MAX_COLUMNS", "read_kinovea_xml", "is_spreadsheetml", "worksheet_rows"]

SS = "urn:schemas-microsoft-com:office:spreadsheet"
# titles of Kinovea's tables that are not trajectories (English and French exports)
_TABLES = ("key images", "key image", "images cles", "image cle", "points", "lines", "lignes",
           "angles", "stopwatches", "chronometres", "chronos")  # fmt: skip
_TIME = ("t", "time", "temps")
_NUMERIC = re.compile(r"[-+]?[\d.,:eE+-]+")  # a cell that looks like a number or a timecode
# rows of the workbook (one a track and frame, a few a table): a track may not hold more than
# MAX_FRAMES frames, and a worksheet of Excel (2007 and later) holds 1 048 576 rows, so a
# workbook with more is no spreadsheet's; counted from the bytes before any XML is parsed
MAX_ROWS = limits.MAX_FRAMES
# columns of a row (the last a cell's ss:Index and ss:MergeAcross reach): Excel 2003, whose
# format SpreadsheetML is, holds 256 (A to IV); Kinovea's tables use at most 5
MAX_COLUMNS = 256
_WORKSHEET, _ROW, _CELL, _DATA = (f"{SS} {local}" for local in ("Worksheet", "Row", "Cell", "Data"))
_ROW_TAGS = (b"<Row", b"<ss:Row")  # the start of a row (default namespace or ss: prefix)
_CHUNK_BYTES = 2**20  # bytes read at a time when the rows are counted


def is_spreadsheetml(head: bytes) -> bool:
    """True when the first bytes of a file are an Excel 2003 XML workbook."""
    text = head.decode("utf-8", "ignore")
    return text.lstrip("\ufeff \r\n\t").startswith("<?xml") and (
        "Excel.Sheet" in text or SS in text
    )


class _Rows:
    """Collects (line, [(column, text) of each cell holding text]) of the first worksheet's rows
    (columns from 0); empty cells, skipped (``ss:Index``) or merged ones are not stored. Its
    methods are an expat parser's handlers (names ``"<namespace> <local name>"``)."""

    def __init__(self, parser):
        self._parser = parser
        self.rows: list[tuple[int, list[tuple[int, str]]]] = []
        self.sheets = 0
        self._row = None
        self._col = 0  # the column of the next cell
        self._cell = None  # (column, columns merged to its right) of the open cell
        self._collect = False  # inside a <Data> of an open cell: its text is kept
        self._data = ""

    def _attr(self, attrs, key: str, line: int, low: int) -> int | None:
        """A cell's ss:Index or ss:MergeAcross, a whole number >= ``low``; None if absent."""
        text = attrs.get(f"{SS} {key}")
        if text is None:
            return None
        if not re.fullmatch(r"\s*[0-9]{1,9}\s*", text) or int(text) < low:
            raise TrialFormatError(
                f"line {line}: ss:{key}={limits.quote(text, 40)} must be a whole number from "
                f"{low} to {MAX_COLUMNS}; export the workbook again from Kinovea"
            )
        return int(text)

    def start(self, name, attrs):
        if name == _CELL:
            if self._row is not None:
                self._open_cell(attrs)
        elif name == _DATA:
            if self._cell is not None:
                self._collect, self._data = True, ""
        elif name == _ROW:
            if self.sheets == 1:
                self._row, self._col = (self._parser.CurrentLineNumber, []), 0
        elif name == _WORKSHEET:
            self.sheets += 1

    def _open_cell(self, attrs):
        merge = 0
        if attrs:
            line = self._parser.CurrentLineNumber
            index = self._attr(attrs, "Index", line, 1)
            if index is not None:
                if index - 1 < self._col:
                    raise TrialFormatError(f"line {line}: ss:Index={index} goes back")
                self._col = index - 1
            merge = self._attr(attrs, "MergeAcross", line, 0) or 0
            if self._col + merge >= MAX_COLUMNS:
                raise TrialFormatError(
                    f"line {line}: a cell reaches column {self._col + merge + 1} (ss:Index, "
                    f"ss:MergeAcross), beyond the {MAX_COLUMNS} of a worksheet "
                    "(vaultlib.importers.spreadsheetml.MAX_COLUMNS): not a Kinovea export"
                )
        self._cell, self._data = (self._col, merge), ""

    def characters(self, content):
        if self._collect:  # buffer_text: one call a cell, unless a comment or a buffer splits it
            self._data += content

    def end(self, name):
        if name == _DATA:
            if self._collect:
                self._data = self._data.strip()
                self._collect = False
        elif name == _CELL:
            if self._cell is not None:
                col, merge = self._cell
                if self._data:
                    self._row[1].append((col, self._data))
                self._col = col + 1 + merge  # a merged cell spans the next ones
                self._cell = None
        elif name == _ROW and self._row is not None:
            self.rows.append(self._row)
            self._row = None
            if len(self.rows) > MAX_ROWS:
                raise TrialFormatError(f"more than {MAX_ROWS} rows{_TOO_MANY_ROWS}")


_TOO_MANY_ROWS = (
    ", more than any export of a vault's film (vaultlib.importers.spreadsheetml.MAX_ROWS: a "
    "track of at most vaultlib.film.limits.MAX_FRAMES frames); cut the film to the vault in "
    "Kinovea and export again"
)


def _count_rows(path: Path, *, stop: int) -> int:
    """Row elements in the file's bytes, counted in chunks before any XML is parsed; the count
    ends once more than ``stop`` are seen (so a huge file costs what ``stop`` rows cost)."""
    n, last = 0, b""
    with path.open("rb") as f:
        while chunk := f.read(_CHUNK_BYTES):
            for tag in _ROW_TAGS:  # a tag across the boundary: in the join of the chunks' ends
                k = len(tag) - 1
                n += chunk.count(tag) + (last[-k:] + chunk[:k]).count(tag)
            if n > stop:
                break
            last = chunk
    return n


def worksheet_rows(path) -> tuple[list[tuple[int, list[tuple[int, str]]]], str]:
    """((line, [(column, text) of each cell holding text]) of each row of the first
    worksheet, source); entities refused, rows and columns bounded before they are kept."""
    path = Path(path)
    if not path.is_file() or path.stat().st_size > limits.MAX_FILE_BYTES:
        limits.read_bytes(path, what="export file")  # raises: not found, or too large
    source = str(path)
    n_rows = _count_rows(path, stop=MAX_ROWS)
    if n_rows > MAX_ROWS:
        raise TrialFormatError(f"{source}: more than {MAX_ROWS} <Row> elements{_TOO_MANY_ROWS}")
    try:
        import defusedxml
        import defusedxml.expatreader
    except ImportError:  # never fall back to an XML parser that expands entities
        raise ImportError(
            f"{source}: reading Kinovea's XML workbook needs defusedxml: pip install defusedxml"
        ) from None
    # expat itself (SAX's Python layer costs 3 times the parse), with defusedxml's guards: a
    # declared entity or an external reference raises, so no entity is ever expanded
    guard = defusedxml.expatreader.DefusedExpatParser()
    parser = xml.parsers.expat.ParserCreate(namespace_separator=" ")
    parser.EntityDeclHandler = guard.defused_entity_decl
    parser.UnparsedEntityDeclHandler = guard.defused_unparsed_entity_decl
    parser.ExternalEntityRefHandler = guard.defused_external_entity_ref_handler
    handler = _Rows(parser)
    parser.StartElementHandler = handler.start
    parser.EndElementHandler = handler.end
    parser.CharacterDataHandler = handler.characters
    parser.buffer_text = True
    try:
        with path.open("rb") as f:
            parser.ParseFile(f)
    except defusedxml.DefusedXmlException as err:
        raise TrialFormatError(
            f"{source}: the XML declares entities or external references ({err}); they are "
            "never expanded: export the workbook again from Kinovea"
        ) from None
    except xml.parsers.expat.ExpatError as err:
        raise TrialFormatError(
            f"{source}: line {err.lineno}: not well-formed XML "
            f"({xml.parsers.expat.ErrorString(err.code)})"
        ) from None
    except LookupError as err:  # an encoding the XML declaration names and Python lacks
        raise TrialFormatError(
            f"{source}: line 1: the XML declaration names an unknown encoding ({err}); "
            "Kinovea writes UTF-8: export the workbook again"
        ) from None
    except TrialFormatError as err:
        raise TrialFormatError(f"{source}: {err}") from None
    if handler.sheets == 0:
        raise TrialFormatError(f"{source}: no <Worksheet> of the SpreadsheetML namespace {SS}")
    return handler.rows, source


def _plain(text: str) -> str:
    return unicodedata.normalize("NFKD", text).encode("ascii", "ignore").decode().lower().strip()


def read_kinovea_xml(path, *, time_unit: str | None = None, fps: float | None = None) -> Tracks:
    """Kinovea's SpreadsheetML export: tracks, in the file's units, placed by frame index."""
    rows, source = worksheet_rows(path)
    blocks: list[dict] = []
    skipped: dict[str, list] = {}  # a table that is not a track -> [its rows, first line]
    units = None
    current = None
    skipping = None
    # (rows, it, ix, iy) of the track whose data rows come now: its plain rows (a timecode or
    # frame and two decimal numbers, each finite) are appended here, as _data_row would
    fast = None
    timecodes = time_unit != "frames"
    scale = 1000.0 if time_unit == "ms" else 1.0
    for line, row in rows:
        if fast is None and skipping is None and current is not None and current["cols"]:
            fast = (current["rows"], *current["cols"])  # the state only the rows below change
        if fast is not None and len(row) == 3:  # the common row, at once
            (c0, a), (c1, b), (c2, c) = row
            if c0 == 0 and c1 == 1 and c2 == 2:
                cells = (a, b, c)
                tx, xx, yx = cells[fast[1]], cells[fast[2]], cells[fast[3]]
                m = _TIMECODE.fullmatch(tx) if timecodes else _NUMBER.fullmatch(tx)
                if m and _NUMBER.fullmatch(xx) and _NUMBER.fullmatch(yx):
                    x, y = float(xx), float(yx)
                    if timecodes:
                        h, mi, sec, frac = m.groups()
                        t = int(h) * 3600 + int(mi) * 60 + int(sec) + int(frac) / 10 ** len(frac)
                        t = t / scale
                    else:
                        t = float(tx)
                    if math.isfinite(x) and math.isfinite(y) and math.isfinite(t):
                        fast[0].append((line, t, x, y))
                        continue
        if (
            skipping is None
            and current is not None
            and current["cols"] is not None
            and len(row) == 3
            and _NUMERIC.fullmatch(row[0][1])
            and _NUMERIC.fullmatch(row[1][1])
            and _NUMERIC.fullmatch(row[2][1])
        ):
            _data_row(current, line, row, time_unit, source)  # the common row
            continue
        fast = None  # any other row may change the state: read again at the next row
        filled = [text for _, text in row]
        if not filled:
            current, skipping = None, None
            continue
        m = re.search(r"x\s*,\s*y\s*:\s*([^;)\s]+)", " ".join(filled), flags=re.I)
        if m:
            unit = canonical_units(m.group(1), source=f"{source}: line {line}")
            if units is not None and unit != units:
                raise TrialFormatError(f"{source}: line {line}: unit {unit!r}, earlier {units!r}")
            units = unit
            continue
        first = _plain(filled[0])
        if len(filled) == 1 and first in _TABLES:
            current, skipping = None, filled[0]
            skipped.setdefault(skipping, [-1, line])  # its header row is not counted
            continue
        if skipping is not None:
            skipped[skipping][0] += 1  # a key image, point, line, angle or stopwatch
            continue
        if len(filled) == 1 and first == "track":  # Kinovea's block: "Track", "Label :", ...
            current = {"name": None, "rows": [], "cols": None, "line": line}
            blocks.append(current)
            continue
        if first == "label :" or first == "label:":
            if current is None or current["name"] is not None or current["rows"]:
                raise TrialFormatError(f"{source}: line {line}: a 'Label :' row not right "
                                       "below a 'Track' row")  # fmt: skip
            current["name"] = filled[1] if len(filled) > 1 else ""
            continue
        heads = [_plain(c) for c in filled]
        if (len(filled) >= 2 and not any(_looks_numeric(c) for c in filled[:2])
                and (first in _TIME or first[:1] == "x")):  # fmt: skip
            keys = ["t" if h in _TIME else h[:1] for h in heads]
            if len(keys) != 3 or sorted(keys) != ["t", "x", "y"]:
                raise TrialFormatError(f"{source}: line {line}: expected a header of 't', 'x' "
                                       f"and 'y', got {filled}")  # fmt: skip
            if current is None:
                raise TrialFormatError(f"{source}: line {line}: a {'/'.join(filled)} header "
                                       "with no track name above it")  # fmt: skip
            cols = {key: k for k, key in enumerate(keys)}
            current["cols"] = (cols["t"], cols["x"], cols["y"])
            continue
        if len(filled) == 1 and not _looks_numeric(filled[0]):
            if first.startswith("kinovea"):
                continue  # the title
            current = {"name": filled[0], "rows": [], "cols": None, "line": line}
            blocks.append(current)
            continue
        if current is None or current["cols"] is None:
            raise TrialFormatError(
                f"{source}: line {line}: data {filled[:3]} outside a track block (a 'Track' "
                "row and 'Label :', or the track's name, then a header 'x y t' or 'T X Y')"
            )
        _data_row(current, line, row, time_unit, source)
    for k, b in enumerate(blocks):
        if b["name"] is None or not b["name"].strip():
            b["name"] = f"track {k + 1}"
    notes = tuple(
        f"line {first_line}: table {title!r} skipped ({n} rows; not a trajectory)"
        for title, (n, first_line) in skipped.items()
    )
    empty = [b for b in blocks if not b["rows"]]
    if empty:
        raise TrialFormatError(f"{source}: line {empty[0]['line']}: track {empty[0]['name']!r} "
                               "has no rows")  # fmt: skip
    if not blocks:
        raise TrialFormatError(f"{source}: no track blocks in the first worksheet")
    names = [b["name"] for b in blocks]
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise TrialFormatError(f"{source}: two tracks are named {dup!r}; rename one in Kinovea")
    if fps is None and time_unit != "frames":
        raise TrialFormatError(
            f"{source}: Kinovea rounds its timecodes to hundredths, so rows are placed by frame "
            "index: pass fps= (frames/s; command line: --fps)"
        )
    return _placed(blocks, fps, time_unit, units, source, notes)


def _looks_numeric(text: str) -> bool:
    return bool(_NUMERIC.fullmatch(text.strip()))


def _data_row(current, line, row, time_unit, source) -> None:
    """Append (line, time, x, y) of a track's data row (cells in columns 1-3) to its block."""
    if [col for col, _ in row] != [0, 1, 2]:
        got = ", ".join(f"column {col + 1}: {limits.quote(text, 40)}" for col, text in row[:6])
        raise TrialFormatError(f"{source}: line {line}: expected 3 cells (time, x, y) in "
                               f"columns 1-3, got {got}")  # fmt: skip
    cells = [text for _, text in row]
    it, ix, iy = current["cols"]
    where = f"line {line}"
    if time_unit == "frames":
        t = number(cells[it], source=source, where=where)
    else:
        t = _timecode(cells[it], source=source, where=where)
        t = t / 1000.0 if time_unit == "ms" else t
    x = _value(cells[ix], source=source, where=where)
    y = _value(cells[iy], source=source, where=where)
    current["rows"].append((line, t, x, y))


def _value(text: str, *, source: str, where: str) -> float:
    """:func:`~vaultlib.importers.formats.number` of a cell, a plain decimal number at once."""
    if _NUMBER.fullmatch(text):
        value = float(text)
        if math.isfinite(value):
            return value
    return number(text, source=source, where=where)


def _placed(blocks, fps, time_unit, units, source, notes) -> Tracks:
    if time_unit != "frames":
        fps = checks.check_positive_number(fps, source=source, key="fps", unit="frames/s")
    starts, tracks = [], []
    for b in blocks:
        table = np.array(b["rows"], dtype=float)  # (line, time, x, y) a row
        t = table[:, 1]
        scaled = t if time_unit == "frames" else t * fps
        if (k := beyond_frames(scaled)) is not None:
            raise TrialFormatError(
                f"{source}: track {b['name']!r}, line {b['rows'][k][0]}: time {t[k]:g} is frame "
                f"{scaled[k]:g}{'' if time_unit == 'frames' else f' at {fps:g} frames/s'}, "
                f"beyond +-{limits.MAX_FRAME_NUMBER:g}, the largest frame number read; the "
                "timecode is corrupt, or its unit is wrong (time_unit=, --time-unit)"
            )
        if time_unit == "frames":
            start = int(round(t[0]))
            off = np.flatnonzero(t != start + np.arange(len(t)))
            tol_text = ""
        else:
            start = int(round(t[0] * fps))
            # Timecodes in hundredths are exact up to 100 frames/s; above, each row is known to
            # a hundredth only, so a removed frame shows once it shifts a row by more.
            tol = 0.5 / fps if fps <= 100 else 0.01 + 1e-6
            off = np.flatnonzero(np.abs(t - t[0] - np.arange(len(t)) / fps) > tol)
            tol_text = f" at {fps:g} frames/s"
        if off.size:
            k = int(off[0])
            raise TrialFormatError(
                f"{source}: track {b['name']!r}, line {b['rows'][k][0]}: time {t[k]:g} is not "
                f"frame {start + k}{tol_text}; the rows of a track must be consecutive frames "
                "(frames removed? check fps)"
            )
        starts.append(start)
        tracks.append(table[:, 2:4])
    _check_overlap(blocks, starts, tracks, source)  # the span, before the grid is allocated
    firsts = {b["rows"][0][1] for b in blocks}
    if time_unit != "frames" and fps > 100 and len(firsts) > 1:
        raise TrialFormatError(
            f"{source}: the tracks start at different timecodes ({sorted(firsts)}) and at "
            f"{fps:g} frames/s a timecode in hundredths does not say which frame each starts "
            "at: set Kinovea's time format to frames and export again (time_unit='frames')"
        )
    first = min(starts)
    n = max(s + len(tr) for s, tr in zip(starts, tracks, strict=True)) - first
    xy = np.full((n, len(blocks), 2), np.nan)
    for p, (s, tr) in enumerate(zip(starts, tracks, strict=True)):
        xy[s - first : s - first + len(tr), p] = tr
    frames = np.arange(first, first + n, dtype=np.int64)
    names = tuple(b["name"] for b in blocks)
    return Tracks(names, xy, frames, None, units, None, "kinovea-xml", source, notes=notes)
