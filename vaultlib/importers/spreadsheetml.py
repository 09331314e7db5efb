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
are empty. Parsing goes through :mod:`defusedxml`: a document declaring entities (an "entity
bomb") or referring to external resources is refused; no entity is ever expanded.
"""

from __future__ import annotations

import re
import unicodedata
import xml.sax
from pathlib import Path

import numpy as np

from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.formats import Tracks, number
from vaultlib.importers.kinovea import _timecode
from vaultlib.importers.unit_names import canonical_units

__all__ = ["read_kinovea_xml", "is_spreadsheetml", "worksheet_rows"]

SS = "urn:schemas-microsoft-com:office:spreadsheet"
# titles of Kinovea's tables that are not trajectories (English and French exports)
_TABLES = ("key images", "key image", "images cles", "image cle", "points", "lines", "lignes",
           "angles", "stopwatches", "chronometres", "chronos")  # fmt: skip
_TIME = ("t", "time", "temps")


def is_spreadsheetml(head: bytes) -> bool:
    """True when the first bytes of a file are an Excel 2003 XML workbook."""
    text = head.decode("utf-8", "ignore")
    return text.lstrip("\ufeff \r\n\t").startswith("<?xml") and (
        "Excel.Sheet" in text or SS in text
    )


class _Rows(xml.sax.ContentHandler):
    """Collects (line, [cell texts]) of the first worksheet's rows."""

    def __init__(self):
        super().__init__()
        self.rows: list[tuple[int, list[str]]] = []
        self.sheets = 0
        self._row = None
        self._cell = None
        self._text: list[str] | None = None
        self._has_data = False

    def startElementNS(self, name, qname, attrs):  # noqa: N802 (SAX API)
        uri, local = name
        if uri != SS:
            return
        if local == "Worksheet":
            self.sheets += 1
        if self.sheets != 1:
            return
        line = self._locator.getLineNumber()
        if local == "Row":
            self._row = (line, [])
        elif local == "Cell" and self._row is not None:
            index = attrs.get((SS, "Index"))
            cells = self._row[1]
            if index is not None:
                k = int(index) - 1
                if k < len(cells):
                    raise TrialFormatError(f"line {line}: ss:Index={index} goes back")
                cells.extend([""] * (k - len(cells)))
            self._cell = int(attrs.get((SS, "MergeAcross"), 0) or 0)
            self._has_data = False
        elif local == "Data" and self._cell is not None:
            self._text = []

    def characters(self, content):
        if self._text is not None:
            self._text.append(content)

    def endElementNS(self, name, qname):  # noqa: N802 (SAX API)
        uri, local = name
        if uri != SS or self.sheets != 1:
            return
        if local == "Data" and self._text is not None:
            self._row[1].append("".join(self._text).strip())
            self._text = None
            self._has_data = True
        elif local == "Cell" and self._row is not None:
            cells = self._row[1]
            if not self._has_data:
                cells.append("")  # an empty <Cell/>
            cells.extend([""] * (self._cell or 0))  # a merged cell spans the next ones
            self._cell = None
        elif local == "Row" and self._row is not None:
            self.rows.append(self._row)
            self._row = None


def worksheet_rows(path) -> tuple[list[tuple[int, list[str]]], str]:
    """((line, cell texts) of each row of the first worksheet, source); entities refused."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"export file not found: {path}")
    source = str(path)
    try:
        import defusedxml
        import defusedxml.sax
    except ImportError:  # never fall back to an XML parser that expands entities
        raise ImportError(
            f"{source}: reading Kinovea's XML workbook needs defusedxml: pip install defusedxml"
        ) from None
    handler = _Rows()
    parser = defusedxml.sax.make_parser()
    parser.setFeature(xml.sax.handler.feature_namespaces, True)
    parser.setContentHandler(handler)
    try:
        parser.parse(source)
    except defusedxml.DefusedXmlException as err:
        raise TrialFormatError(
            f"{source}: the XML declares entities or external references ({err}); they are "
            "never expanded: export the workbook again from Kinovea"
        ) from None
    except xml.sax.SAXParseException as err:
        raise TrialFormatError(
            f"{source}: line {err.getLineNumber()}: not well-formed XML ({err.getMessage()})"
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
    for line, cells in rows:
        filled = [c for c in cells if c]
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
        cells = cells[: max(k for k, c in enumerate(cells) if c) + 1]
        if len(cells) != 3 or not all(cells):
            raise TrialFormatError(f"{source}: line {line}: expected 3 cells (time, x, y), got "
                                   f"{cells}")  # fmt: skip
        it, ix, iy = current["cols"]
        where = f"line {line}"
        if time_unit == "frames":
            t = number(cells[it], source=source, where=where)
        else:
            t = _timecode(cells[it], source=source, where=where)
            t = t / 1000.0 if time_unit == "ms" else t
        x = number(cells[ix], source=source, where=where)
        y = number(cells[iy], source=source, where=where)
        current["rows"].append((line, t, x, y))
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
    return bool(re.fullmatch(r"[-+]?[\d.,:eE+-]+", text.strip()))


def _placed(blocks, fps, time_unit, units, source, notes) -> Tracks:
    starts, tracks = [], []
    for b in blocks:
        t = np.array([r[1] for r in b["rows"]])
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
        tracks.append(np.array([[r[2], r[3]] for r in b["rows"]]))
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
