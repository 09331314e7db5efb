"""The readers added to the first four (:data:`vaultlib.importers.formats.FORMATS`).

``trc`` (:mod:`~vaultlib.importers.trc`), ``kinovea-xml`` (Kinovea's SpreadsheetML workbook,
:mod:`~vaultlib.importers.spreadsheetml`), ``deeplabcut-h5`` (:mod:`~vaultlib.importers.h5`) and
``c3d`` (:mod:`~vaultlib.importers.c3d_reader`) and ``kinovea-kva`` (Kinovea's own annotation
file, :mod:`~vaultlib.importers.kva`); :func:`detect` recognises them from their first
bytes, before the text formats are tried.
"""

from __future__ import annotations

from pathlib import Path

from vaultlib.importers import c3d_reader, h5, kva, spreadsheetml, trc

__all__ = ["FORMATS", "READERS", "detect"]

FORMATS = ("trc", "kinovea-xml", "kinovea-kva", "deeplabcut-h5", "c3d")
READERS = {
    "trc": (trc.read_trc, ("plane",)),
    "kinovea-xml": (spreadsheetml.read_kinovea_xml, ("time_unit", "fps")),
    "kinovea-kva": (kva.read_kva, ("fps",)),
    "deeplabcut-h5": (h5.read_deeplabcut_h5, ("likelihood",)),
    "c3d": (c3d_reader.read_c3d, ("plane",)),
}


def detect(path) -> str | None:
    """One of :data:`FORMATS` from the file's first bytes, or None (a text format, maybe)."""
    path = Path(path)
    if not path.is_file():
        return None
    with path.open("rb") as f:
        head = f.read(2048)
    if head.startswith(h5.H5_SIGNATURE):
        return "deeplabcut-h5"
    if kva.is_kva(head) or path.suffix.lower() == ".kva":
        return "kinovea-kva"
    if spreadsheetml.is_spreadsheetml(head):
        return "kinovea-xml"
    if head.startswith(b"PathFileType"):
        return "trc"
    if path.suffix.lower() == ".c3d":
        return "c3d"
    return None
