"""Limits on what a reader accepts, checked before it builds any array from a file.

A file of a few hundred bytes must never cost gigabytes: every reader (the public format's
:func:`~vaultlib.film.load_trial` and the importers of tool exports) checks the file's size
before reading it, the number of rows before allocating them, and the span of frame numbers
before laying rows out on a frame grid. Each limit is far beyond any film of a vault, so a
real file never meets one; a file that does is refused with a
:class:`~vaultlib.film.checks.TrialFormatError` naming it (and the row, for a jump).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vaultlib.film.checks import TrialFileNotFoundError, TrialFormatError

# rows (frames) of one trial or export: 100 s at 10 000 frames/s, where a vault film has a few
# hundred; loading a trial this long peaks at ~0.25 GB (benchmarks/loading.py)
MAX_FRAMES = 1_000_000
# size (bytes) of a trial CSV or a tool export; 1e6 frames in the public format take ~125 MB
MAX_FILE_BYTES = 512 * 2**20
# size (bytes) of a trial's metadata; the largest shipped (a synthetic truth) takes ~4 kB
MAX_JSON_BYTES = 4 * 2**20
# largest |frame number| (27 h at 10 000 frames/s): beyond, the frame or time column is corrupt
MAX_FRAME_NUMBER = 10**9
# largest step of the frame number between consecutive rows of an export (frames missing between
# them); gaps are reported frame by frame, so a longer one is a corrupt column or another film
MAX_FRAME_JUMP = 1_000
# longest piece of a file (a cell, a header, a first line) quoted in a message (characters)
MAX_TEXT_CHARS = 200

__all__ = [
    "MAX_FRAMES", "MAX_FILE_BYTES", "MAX_JSON_BYTES", "MAX_FRAME_NUMBER", "MAX_FRAME_JUMP",
    "MAX_TEXT_CHARS", "read_bytes", "decode_text", "quote", "check_row_count",
    "check_frame_span", "MAX_POINTS", "MAX_COLUMNS", "MAX_VALUES", "MAX_INFLATION",
]  # fmt: skip


def quote(text, limit: int = MAX_TEXT_CHARS) -> str:
    """``repr`` of a piece of a file, cut to ``limit`` characters (with ``...`` and its length)."""
    text = str(text)
    if len(text) <= limit:
        return repr(text)
    return f"{text[:limit]!r}... ({len(text)} characters)"


def read_bytes(path, *, limit: int | None = None, what: str = "file") -> bytes:
    """The bytes of ``path``, refusing a file larger than ``limit`` (default
    :data:`MAX_FILE_BYTES`) before reading it.

    Raises
    ------
    TrialFileNotFoundError
        If ``path`` is not an existing file (the message names it and ``what`` it is); also a
        ``FileNotFoundError``.
    TrialFormatError
        If the file is larger than ``limit`` bytes, or cannot be read (permissions).
    """
    path = Path(path)
    limit = MAX_FILE_BYTES if limit is None else limit
    if not path.is_file():
        raise TrialFileNotFoundError(f"{what} not found: {path}")
    try:
        size = path.stat().st_size
        if size <= limit:
            return path.read_bytes()
    except OSError as err:
        raise TrialFormatError(
            f"{path}: cannot read the {what}: {err.strerror or err}; check its permissions"
        ) from None
    raise TrialFormatError(
        f"{path}: the {what} is {size / 2**20:.1f} MiB, more than the {limit / 2**20:g} MiB "
        "a reader accepts (vaultlib.film.limits); is it the right file?"
    )


def decode_text(raw: bytes, *, source, what: str = "file") -> str:
    """UTF-8 text (a byte-order mark allowed) of ``raw``; else a TrialFormatError naming the
    line of the first byte that is not UTF-8, with what to do."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        head = raw[: err.start]
        line = head.count(b"\n") + head.count(b"\r") - head.count(b"\r\n") + 1
        raise TrialFormatError(
            f"{source}: line {line}: the {what} is not UTF-8 text (byte 0x{raw[err.start]:02x} at "
            f"offset {err.start}); save it as UTF-8 (a spreadsheet's 'CSV UTF-8'), or, for a "
            "tool's export, export it again"
        ) from None


def check_row_count(n: int, *, source: str) -> None:
    """Refuse more than :data:`MAX_FRAMES` rows."""
    if n > MAX_FRAMES:
        raise TrialFormatError(
            f"{source}: more than {MAX_FRAMES} rows (frames), the most a reader accepts "
            "(vaultlib.film.limits.MAX_FRAMES); cut the film to the vault"
        )


def check_frame_span(frames, *, source: str, row_offset: int = 1, what: str = "row") -> None:
    """Refuse frame numbers that are too large or jump too far, before a frame grid is built.

    Parameters
    ----------
    frames : ndarray of int, shape (n,)
        Frame numbers of the rows, in file order (already checked to be integers).
    source : str
        The file, for the message.
    row_offset : int, keyword-only
        Number of the first row in the message (1: rows counted from 1; a line number).
    what : str, keyword-only
        What the row numbers count (``"row"`` or ``"line"``).
    """
    frames = np.asarray(frames)
    if frames.size == 0:
        return
    big = np.flatnonzero(np.abs(frames) > MAX_FRAME_NUMBER)
    if big.size:
        i = int(big[0])
        raise TrialFormatError(
            f"{source}: {what} {row_offset + i}: frame {int(frames[i])} is beyond "
            f"+-{MAX_FRAME_NUMBER:g}, the largest frame number read; the frame or time column "
            "is corrupt, or its unit is wrong"
        )
    step = np.diff(frames)
    jump = np.flatnonzero(step > MAX_FRAME_JUMP)
    if jump.size:
        i = int(jump[0]) + 1
        raise TrialFormatError(
            f"{source}: {what} {row_offset + i}: frame {int(frames[i])} follows frame "
            f"{int(frames[i - 1])}, a jump of {int(step[i - 1])} frames (more than "
            f"{MAX_FRAME_JUMP}); the rows must be frames of one film: check the frame or time "
            "column (and fps)"
        )
    span = int(frames.max()) - int(frames.min()) + 1
    if span > MAX_FRAMES:
        raise TrialFormatError(
            f"{source}: the frames span {span} frames ({int(frames.min())} to "
            f"{int(frames.max())}), more than the {MAX_FRAMES} a reader accepts; cut the film"
        )


# points (markers, body parts) of one export: a vault needs 6, a full-body marker set ~100; a
# C3D file's POINT:USED beyond this is corrupt (its 16 bits allow 65 535)
MAX_POINTS = 1_000
# values a row (frame) of one export holds (columns): MAX_POINTS points of up to 4 numbers
# (x, y, z, residual; DeepLabCut's x, y, likelihood), checked before a table is read
MAX_COLUMNS = 4 * MAX_POINTS
# numbers (cells) of one export's table, all rows and columns (counted): at 8 bytes each as much
# memory as the largest file a reader accepts (MAX_FILE_BYTES), so a file whose table declares
# more (e.g. a compressed .h5 of a few MB) is refused before its data are read
MAX_VALUES = MAX_FILE_BYTES // 8
# times its file's size (bytes of values declared / bytes on disk, the file counted as at least
# 1 MiB) a table in a compressed container (.h5) may declare: DeepLabCut writes its tables
# uncompressed, and tracks of floats compress 1-3 times; a table declaring more is mostly
# unwritten chunks or one repeated value, a few kB on disk that would cost GB to read
MAX_INFLATION = 16
