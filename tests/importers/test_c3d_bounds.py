"""Malformed C3D files, each a valid file with some bytes changed: refused before any frame is
read, with a TrialFormatError naming the file, the field and its number (issue 29)."""

import io
import re
import struct
import warnings

import numpy as np
import pytest
from exports import ENGLISH, write_c3d

from vaultlib.film.checks import TrialFormatError
from vaultlib.film.limits import MAX_FRAMES
from vaultlib.importers.c3d_reader import read_c3d

c3d = pytest.importorskip("c3d")
N = 40  # frames of the valid file


def parameters(data: bytes) -> dict:
    """(group, name) -> (offset of the name, offset of the value) of a little-endian file."""
    pos = (data[0] - 1) * 512 + 4
    groups, found = {}, {}
    while pos < len(data):
        n, gid = struct.unpack("bb", data[pos : pos + 2])
        if n == 0 or gid == 0:
            break
        name = data[pos + 2 : pos + 2 + abs(n)].decode()
        off = pos + 2 + abs(n)
        (step,) = struct.unpack("<h", data[off : off + 2])
        if gid < 0:
            groups[-gid] = name
        else:
            found[(gid, name)] = (pos + 2, off + 4 + data[off + 3])
        pos = off + step
    return {(groups[g], n): v for (g, n), v in found.items()}


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    xyz = np.zeros((N, 6, 3))
    xyz[..., 0] = np.arange(N)[:, None] * 10.0
    xyz[..., 2] = 1000.0 + np.arange(6)
    path = write_c3d(tmp_path_factory.mktemp("c3d") / "good.c3d", xyz, list(ENGLISH))
    return path.read_bytes()


def change(data: bytes, at: int, value: bytes) -> bytes:
    return data[:at] + value + data[at + len(value) :]


def param(data, group, name, value: bytes) -> bytes:
    return change(data, parameters(data)[(group, name)][1], value)


def cases(good: bytes) -> dict:
    """name -> (bytes of the file, regex the message must match after the file's name)."""
    end_field = parameters(good)[("TRIAL", "ACTUAL_END_FIELD")][1]
    labels_name = parameters(good)[("POINT", "LABELS")][0]
    no_points = param(change(good, 2, struct.pack("<H", 0)), "POINT", "USED", b"\0\0")
    seven = param(change(good, 2, struct.pack("<H", 7)), "POINT", "USED", struct.pack("<H", 7))
    seven = change(change(seven, end_field, struct.pack("<HH", 30, 0)), 8, struct.pack("<H", 30))
    zero_rate = change(param(good, "POINT", "RATE", struct.pack("<f", 0.0)), 20, b"\0" * 4)
    return {
        "empty": (b"", r"the file is 0 bytes, shorter than the 512-byte C3D header"),
        "cut header": (good[:300], r"the file is 300 bytes, shorter than the 512-byte"),
        "cut parameters": (
            good[:700],
            r"parameter section .* ends at offset 2560, past the end of the 700-byte file",
        ),
        "parameter pointer": (
            bytes([200]) + good[1:],
            rf"parameter pointer is block 200 \(offset 101888\), outside the {len(good)}-byte file",
        ),
        "data pointer": (
            change(good, 16, struct.pack("<H", 60000)),
            rf"data pointer is block 60000 \(offset 30719488\), outside the {len(good)}-byte file",
        ),
        "processor": (
            change(good, 515, b"\x63"),
            r"processor type 99 .* 84 \(Intel\), 85 \(DEC\), 86 \(MIPS\)",
        ),
        "no labels": (
            change(good, labels_name, b"LABELX"),
            r"no POINT:LABELS parameter: the 6 points have no names",
        ),
        "labels and used disagree": (
            seven,
            r"POINT:LABELS name 6 points, POINT:USED says 7: 1 points have no label",
        ),
        "no points, 4.29e9 frames": (
            change(no_points, end_field, b"\xff" * 4),
            r"no points \(POINT:USED = 0\)",
        ),
        "4.29e9 frames": (
            change(good, end_field, b"\xff" * 4),
            rf"frames 1-4294967295 are 4294967295 frames, more than the {MAX_FRAMES}",
        ),
        "more frames than bytes": (
            change(good, end_field, struct.pack("<HH", 5000, 0)),
            r"truncated: frames 1-5000 \(5000 frames of 96 bytes.* need 480000 bytes",
        ),
        "first after last": (
            param(good, "TRIAL", "ACTUAL_START_FIELD", struct.pack("<HH", 500, 0)),
            rf"the first frame 500 is after the last frame {N}",
        ),
        "zero rate": (zero_rate, r"POINT:RATE = 0\.0 is not a positive rate"),
        "nan rate": (
            change(
                param(good, "POINT", "RATE", struct.pack("<f", np.nan)),
                20,
                struct.pack("<f", np.nan),
            ),
            r"POINT:RATE = nan is not a positive rate",
        ),
        "labels of 5 dimensions": (
            change(good, labels_name + 9, b"\x05"),
            r"not a readable C3D file: its parameter section \(offset 512, \d+ blocks\) is not",
        ),
        "not a C3D": (b"scorer,DLC\n" * 100, r"header byte 2 is 99, a C3D file's is 80"),
    }


NAMES = (
    "empty", "cut header", "cut parameters", "parameter pointer", "data pointer", "processor",
    "no labels", "labels and used disagree", "no points, 4.29e9 frames", "4.29e9 frames",
    "more frames than bytes", "first after last", "zero rate", "nan rate",
    "labels of 5 dimensions", "not a C3D",
)  # fmt: skip


@pytest.mark.parametrize("name", NAMES)
def test_malformed_c3d_is_a_trial_format_error_naming_file_and_number(tmp_path, good, name):
    data, message = cases(good)[name]
    path = tmp_path / f"bad {name}.c3d".replace(",", "")
    path.write_bytes(data)
    with pytest.raises(TrialFormatError) as err:
        read_c3d(path, plane="XZ")
    text = str(err.value)
    assert text.startswith(f"{path}: "), text
    assert re.search(message, text), text
    # vaultlib's own sentence, saying what to do: never the c3d package's words
    assert not re.search(r"\w+Error|Exception|!| header != ", text), text
    assert re.search(r"export the file again|is it the right file|cut the capture", text), text


def test_every_case_is_listed(good):
    assert set(cases(good)) == set(NAMES)


def test_point_data_read_at_once_equal_the_c3d_package_frame_by_frame(tmp_path):
    """An integer (scaled) file with analog channels and a hidden marker: the one-piece read of
    the point data gives what the c3d package's frame-by-frame reader gives."""
    writer = c3d.Writer(point_rate=100.0, analog_rate=300.0, point_scale=0.1)
    rng = np.random.default_rng(29)
    frames = []
    for r in range(25):
        pts = np.zeros((3, 5), np.float32)
        pts[:, :3] = np.round(rng.uniform(-500, 500, (3, 3)), 1)
        pts[1, 3] = -1.0 if r == 7 else 0.0
        frames.append((pts, rng.uniform(-5, 5, (2, 3)).astype(np.float32)))
    writer.add_frames(frames)
    writer.set_point_labels(["a", "b", "c"])
    writer.set_analog_labels(["f1", "f2"])
    path = tmp_path / "int.c3d"
    with open(path, "wb") as f, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        writer.write(f)
    tracks = read_c3d(path, plane="XZ")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = [p for _, p, _ in c3d.Reader(io.BytesIO(path.read_bytes())).read_frames()]
    ref = np.stack(ref)
    assert tracks.xy.shape == (25, 3, 2)
    hidden = ref[..., 3] < 0
    assert hidden[7, 1] and hidden.sum() == 1
    assert np.isnan(tracks.xy[7, 1]).all() and not np.isnan(np.delete(tracks.xy, 7, 0)).any()
    np.testing.assert_allclose(tracks.xy[~hidden], ref[..., [0, 2]][~hidden], rtol=1e-6)
    np.testing.assert_array_equal(tracks.frames, np.arange(1, 26))
