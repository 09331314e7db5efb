"""C3D motion-capture files (the lab standard), read with the pure-Python ``c3d`` package.

The points (markers) of the file, their labels (``POINT:LABELS``), rate (``POINT:RATE``) and
unit (``POINT:UNITS``, e.g. ``mm``) come from the POINT group; a marker the cameras did not see
in a frame has a negative residual and becomes a gap. As for TRC files, ``plane`` names the
file's forward and up axes (:func:`vaultlib.importers.trc.parse_plane`). Needs the ``formats``
extra (``pip install vaultlib[formats]``). The ``c3d`` package was chosen over ``ezc3d``: it is
pure Python on NumPy alone, so it installs wherever vaultlib does, and it writes C3D too, which
the tests use to build their files.

Nothing of a file is trusted before it is checked against the file itself: the 512-byte header
and the processor type (Intel, DEC or MIPS) are read here first, with the pointers to the
parameter and data blocks checked to lie inside the file; the ``c3d`` package then parses the
parameters, whose frame range, point count, labels, rate and scale are checked, and the frames
times the bytes a frame compared with the file's size and :data:`~vaultlib.film.limits.MAX_FRAMES`
before the point data are read, in one piece. Every refusal is a
:class:`~vaultlib.film.checks.TrialFormatError` naming the file, the field and its numbers.
"""

from __future__ import annotations

import math
import struct
import warnings
from pathlib import Path

import numpy as np

from vaultlib.film import limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.formats import Tracks
from vaultlib.importers.trc import project
from vaultlib.importers.unit_names import canonical_units

__all__ = ["read_c3d", "PROCESSORS"]

BLOCK = 512  # bytes of a C3D block; the header is the first block
PROCESSORS = {84: "Intel", 85: "DEC", 86: "MIPS"}  # byte 4 of the parameter section
_AGAIN = "export the file again from the capture software"


def _header(handle, size: int, source: str) -> tuple[int, int, int, int]:
    """Check the header's magic, block pointers and processor; return (data start, processor,
    parameter start, parameter blocks).

    Raises TrialFormatError for a file shorter than the header, a pointer outside the file or
    an unknown processor type, before the ``c3d`` package reads anything."""
    if size < BLOCK:
        raise TrialFormatError(
            f"{source}: the file is {size} bytes, shorter than the {BLOCK}-byte C3D header; it is "
            f"empty or cut: {_AGAIN}"
        )
    head = handle.read(BLOCK)
    if head[1] != 80:
        raise TrialFormatError(
            f"{source}: not a readable C3D file: header byte 2 is {head[1]}, a C3D file's is "
            "80; is it the right file?"
        )
    block = head[0]
    start = (block - 1) * BLOCK
    if block < 2 or start + 4 > size:
        raise TrialFormatError(
            f"{source}: the header's parameter pointer is block {block} (offset {start}), outside "
            f"the {size}-byte file (blocks 2-{size // BLOCK}); the file is cut or corrupt: {_AGAIN}"
        )
    handle.seek(start)
    _, _, n_blocks, processor = handle.read(4)
    if processor not in PROCESSORS:
        known = ", ".join(f"{k} ({v})" for k, v in PROCESSORS.items())
        raise TrialFormatError(
            f"{source}: processor type {processor} (at offset {start + 3}) is none of the C3D "
            f"standard's {known}; the file is corrupt: {_AGAIN}"
        )
    end = start + n_blocks * BLOCK
    if n_blocks < 1:
        raise TrialFormatError(
            f"{source}: the parameter section (at offset {start}) says it has {n_blocks} blocks; a "
            f"C3D file has at least 1: the file is corrupt: {_AGAIN}"
        )
    if end > size:
        raise TrialFormatError(
            f"{source}: the parameter section (block {block}, {n_blocks} blocks) ends at offset "
            f"{end}, past the end of the {size}-byte file; the file is cut: {_AGAIN}"
        )
    order = ">" if PROCESSORS[processor] == "MIPS" else "<"
    (data_block,) = struct.unpack(order + "H", head[16:18])
    data = (data_block - 1) * BLOCK
    if data_block < 2 or data >= size:
        raise TrialFormatError(
            f"{source}: the header's data pointer is block {data_block} (offset {data}), outside "
            f"the {size}-byte file (blocks 2-{size // BLOCK}); the file is cut or corrupt: {_AGAIN}"
        )
    return data, processor, start, n_blocks


def _package(source):
    """The ``c3d`` package, or an ImportError saying how to install it."""
    try:
        import c3d
    except ImportError:
        raise ImportError(
            f"{source}: reading C3D needs the c3d package: pip install 'vaultlib[formats]'"
        ) from None
    return c3d


def _reader(c3d, handle, source, start: int, n_blocks: int):
    """The ``c3d`` package's parse of the parameter section, without its header-versus-parameter
    assertions: the parameters rule (as the C3D standard says) and are checked here."""

    class Reader(c3d.Reader):
        def _check_metadata(self):  # its asserts word their own refusals; _layout checks
            pass

    handle.seek(0)
    try:
        return Reader(handle)
    except Exception:  # any failure of the parser on a malformed file is the file's
        raise TrialFormatError(
            f"{source}: not a readable C3D file: its parameter section (offset {start}, "
            f"{n_blocks} blocks) is not a list of C3D groups and parameters; the file is "
            f"corrupt: {_AGAIN}"
        ) from None


def _labels(reader, used: int, source: str) -> list[str]:
    """The first ``used`` labels of POINT:LABELS (then LABELS2, LABELS3... past 255 points, as
    the C3D standard has it), each parameter checked to be a 2-D string parameter. A file may
    list more labels than it uses (c3d.org's sample 2: 75 labels, 36 points); fewer is refused."""
    param = reader.get("POINT:LABELS")
    if param is None:
        raise TrialFormatError(
            f"{source}: no POINT:LABELS parameter: the {used} points have no names; {_AGAIN} "
            "with its marker labels"
        )
    labels, name, k = [], "LABELS", 1
    while param is not None and len(labels) < used:
        dims = list(param.dimensions)
        if len(dims) != 2 or param.bytes_per_element != -1 or len(param.bytes) != dims[0] * dims[1]:
            raise TrialFormatError(
                f"{source}: POINT:{name} is not a list of labels (dimensions {dims}, "
                f"{len(param.bytes)} bytes); {_AGAIN}"
            )
        width, count = dims
        raw = param.bytes
        labels += [_text(raw[i * width : (i + 1) * width]).strip() for i in range(count)]
        k += 1
        name = f"LABELS{k}"
        param = reader.get(f"POINT:{name}")
    if len(labels) < used:
        listed = "POINT:LABELS" + (f" to POINT:LABELS{k - 1}" if k > 2 else "")
        raise TrialFormatError(
            f"{source}: {listed} name {len(labels)} points, POINT:USED says {used}: "
            f"{used - len(labels)} points have no label; the parameters disagree: {_AGAIN}"
        )
    return labels[:used]


def _text(raw: bytes) -> str:
    """A C3D string: UTF-8, else Latin-1 (as the ``c3d`` package decodes them)."""
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def _layout(reader, data: int, size: int, source: str) -> tuple[int, int, int, bool]:
    """(first frame, frame count, values a frame, float data) from the parameters, checked:
    first <= last, count <= MAX_FRAMES, rate and scale finite, data inside the file."""
    fields = {
        "first": ("the first frame (TRIAL:ACTUAL_START_FIELD, else the header)", "first_frame"),
        "last": ("the last frame (TRIAL:ACTUAL_END_FIELD, POINT:FRAMES, else the header)",
                 "last_frame"),
        "used": ("POINT:USED", "point_used"),
        "analog": ("ANALOG:USED", "analog_used"),
        "rate": ("POINT:RATE", "point_rate"),
        "scale": ("POINT:SCALE", "point_scale"),
        "analog_rate": ("ANALOG:RATE", "analog_rate"),
    }  # fmt: skip
    got = {}
    for key, (what, attr) in fields.items():
        try:
            got[key] = float(getattr(reader, attr))
        except Exception:  # a frame or rate parameter of the wrong size or type
            raise TrialFormatError(
                f"{source}: not a readable C3D file: {what} is not a number (a parameter of "
                f"the wrong type or size); {_AGAIN}"
            ) from None
    first, last = int(got["first"]), int(got["last"])
    used, analog = int(got["used"]), int(got["analog"])
    rate, scale = got["rate"], got["scale"]
    per_analog = got["analog_rate"] / rate if rate else 0.0
    if not (math.isfinite(rate) and rate > 0):
        raise TrialFormatError(f"{source}: POINT:RATE = {rate!r} is not a positive rate; {_AGAIN}")
    if not (math.isfinite(scale) and scale != 0):
        raise TrialFormatError(f"{source}: POINT:SCALE = {scale!r} is not a finite, non-zero "
                               f"scale; {_AGAIN}")  # fmt: skip
    if used < 1:
        raise TrialFormatError(f"{source}: the file has no points (POINT:USED = {used}); {_AGAIN}")
    if used > limits.MAX_POINTS:
        raise TrialFormatError(
            f"{source}: POINT:USED = {used} points, more than the {limits.MAX_POINTS} a reader "
            "accepts (vaultlib.film.limits.MAX_POINTS); is it the right file?"
        )
    if first > last:
        raise TrialFormatError(
            f"{source}: the first frame {first} is after the last frame {last} (header and "
            f"TRIAL/POINT parameters); the file has no frames: {_AGAIN}"
        )
    count = last - first + 1
    if count > limits.MAX_FRAMES:
        raise TrialFormatError(
            f"{source}: frames {first}-{last} are {count} frames, more than the "
            f"{limits.MAX_FRAMES} a reader accepts (vaultlib.film.limits.MAX_FRAMES); the frame "
            "count is corrupt, or cut the capture to the vault"
        )
    if not (math.isfinite(per_analog) and 0 <= per_analog <= limits.MAX_COLUMNS):
        raise TrialFormatError(f"{source}: ANALOG:RATE / POINT:RATE = {per_analog!r} analog "
                               f"samples a frame is not a count; {_AGAIN}")  # fmt: skip
    values = 4 * used + analog * int(per_analog)
    word = 4 if scale < 0 else 2
    need = count * values * word
    if data + need > size:
        raise TrialFormatError(
            f"{source}: the point data are truncated: frames {first}-{last} ({count} frames of "
            f"{values * word} bytes: {used} points, {analog} analog channels) need {need} bytes "
            f"from offset {data}, the file has {size - data} there (room for "
            f"{(size - data) // (values * word)} frames): it is cut; {_AGAIN}"
        )
    return first, count, values, scale < 0


def _points(raw: bytes, count: int, values: int, used: int, *, is_float, processor, scale, c3d):
    """(count, used, 3) coordinates of the point data ``raw``, NaN where the residual is < 0."""
    kind = PROCESSORS[processor]
    order = ">" if kind == "MIPS" else "<"
    if is_float and kind == "DEC":
        words = c3d.c3d.DEC_to_IEEE_BYTES(raw)  # the c3d package's conversion
    else:
        words = np.frombuffer(raw, dtype=f"{order}{'f4' if is_float else 'i2'}")
    block = words.reshape(count, values)[:, : 4 * used].reshape(count, used, 4)
    with np.errstate(invalid="ignore", over="ignore"):
        xyz = block[..., :3].astype(float) * (1.0 if is_float else abs(scale))
        hidden = ~(block[..., 3] > -1) | ~np.isfinite(xyz).all(axis=-1)  # residual -1: not seen
    xyz[hidden] = np.nan
    return xyz


def _units(reader, source: str) -> str | None:
    """POINT:UNITS in vaultlib's names; None when the file has none (``units=`` is then asked)."""
    param = reader.get("POINT:UNITS")
    if param is None:
        return None
    try:
        unit = param.string_value.strip()
    except Exception:  # a UNITS parameter that is no string
        raise TrialFormatError(
            f"{source}: POINT:UNITS is not a string (dimensions {list(param.dimensions)}); "
            f"{_AGAIN}, or pass units= (command line: --units) after removing the parameter"
        ) from None
    if not unit:
        return None
    return canonical_units(unit, source=f"{source}: POINT:UNITS")


def read_c3d(path, *, plane=None) -> Tracks:
    """A C3D file's points in the sagittal plane ``plane``, in the POINT group's units.

    Returns
    -------
    Tracks
        Point labels, (forward, up) coordinates, frame numbers from the file's first frame,
        times from ``POINT:RATE`` (s), the unit of ``POINT:UNITS`` (None when the file has no
        POINT:UNITS: the import then asks for ``units=``); y up; ``rate`` is ``POINT:RATE``.

    Raises
    ------
    TrialFormatError
        For a malformed file (header, pointers, processor, parameters, sizes; see the module),
        before any frame is read.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"export file not found: {path}")
    source = str(path)
    size = path.stat().st_size
    if size > limits.MAX_FILE_BYTES:
        raise TrialFormatError(
            f"{source}: the export file is {size / 2**20:.1f} MiB, more than the "
            f"{limits.MAX_FILE_BYTES / 2**20:g} MiB a reader accepts (vaultlib.film.limits); "
            "cut the capture to the vault"
        )
    try:
        handle = path.open("rb")
    except OSError as err:
        raise TrialFormatError(
            f"{source}: cannot read the export file: {err.strerror or err}; check its permissions"
        ) from None
    with handle, warnings.catch_warnings():
        warnings.filterwarnings("ignore", module=r"c3d(\.|$)")  # its checks are redone here
        data, processor, start, n_blocks = _header(handle, size, source)
        c3d = _package(source)
        reader = _reader(c3d, handle, source, start, n_blocks)
        first, count, values, is_float = _layout(reader, data, size, source)
        used = int(reader.point_used)
        labels = _labels(reader, used, source)
        units = _units(reader, source)
        handle.seek(data)
        raw = handle.read(count * values * (4 if is_float else 2))
    if len(set(labels)) != len(labels):
        dup = next(n for n in labels if labels.count(n) > 1)
        where = [k + 1 for k, n in enumerate(labels) if n == dup]
        raise TrialFormatError(
            f"{source}: points {where[0]} and {where[1]} are both labelled {dup!r} "
            "(POINT:LABELS); rename one in the capture software and export the file again"
        )
    xyz = _points(raw, count, values, used, is_float=is_float, processor=processor,
                  scale=float(reader.point_scale), c3d=c3d)  # fmt: skip
    if np.isnan(xyz).all():
        raise TrialFormatError(
            f"{source}: no point was seen in any of its {count} frames: all {used} points have, "
            "in every frame, a negative residual (C3D's mark of a point the cameras did not "
            "see) or no finite coordinates; the file holds no measured point: export the "
            "reconstructed (labelled) trajectories again from the capture software"
        )
    frames = np.arange(first, first + count, dtype=np.int64)
    xy = project(xyz, plane, source=source)
    rate = float(reader.point_rate)
    return Tracks(tuple(labels), xy, frames, frames / rate, units, False, "c3d", source,
                  rate=rate)  # fmt: skip
