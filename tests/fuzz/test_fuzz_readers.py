"""Seeded, bounded fuzz tests of the readers the other fuzzers do not reach (issue 29, item 7).

``test_fuzz_exports.py`` corrupts the synthetic Kinovea CSV and text, Tracker, DLTdv and
DeepLabCut analysis-CSV exports (through ``import_trial``) and ``test_fuzz_trial_files.py`` the
public format (``load_trial``). Here every other reader is fuzzed at its boundary,
:func:`vaultlib.importers.import_trial.read_tracks`: TRC (synthetic and a real OpenSim file),
Kinovea's SpreadsheetML workbook (synthetic and real), Kinovea's ``.kva`` (real), Kinovea's own
text export (real), DeepLabCut's labelled-data CSVs (real: image paths in three columns or one)
and analysis CSV (real) and C3D (written by the ``c3d`` package). DeepLabCut's ``.h5`` is not
fuzzed byte by byte: PyTables (HDF5's C library) may crash the process on a corrupted file,
which no Python test can catch.

Each case is one mutation, drawn by ``numpy.random.default_rng((SEED, format, case))`` (the
same bytes on every run, named by the test id): bytes flipped, the file cut short, lines
duplicated, deleted or swapped, a number replaced by a huge, tiny or non-finite one, a nasty
byte inserted (binary C3D: header and parameter words set to extremes, blocks zeroed or
repeated). A read must give tracks or a :class:`~vaultlib.film.checks.TrialFormatError` naming
the file, never another exception, within a time guard, and leave its input unchanged.

A seeded fuzz of the writers follows: trials of random length, first frame, rate, place and
gaps written by :mod:`vaultlib.importers.writers` (TRC, CSV, ``.mot``), and trials of random
length, first frame, place, description and decimals (or a NaN, refused) written by
:func:`vaultlib.film.save_trial`, read back to the same numbers.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest
from exports import ENGLISH, FRENCH, kinovea_xml, timecode, write_c3d, write_trc
from signals import FPS, vault_motion
from trial_files import make_trial

from vaultlib import film
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers import writers
from vaultlib.importers.import_trial import read_tracks
from vaultlib.importers.trc import read_trc

SEED = 29  # the number; every case draws from default_rng((SEED, format, case))
CASES = 60  # mutations per format
TIME_GUARD_S = 5.0  # a guard against runaway work on a file of a few kB, not a timing
REAL = Path(__file__).resolve().parents[1] / "data" / "real"
HUGE = [
    "1e308", "-1e308", "1e400", "-1e400", "1e-400", "9" * 30, "-" + "9" * 30, "nan", "inf",
    "-inf", "2147483648", "4294967296", "18446744073709551616", "-0", "0", "1e20", "",
]  # fmt: skip
NASTY = [b"\x00", b"\xff", b"\xe9", b"\r", b"\n", b'"', b"<", b">", b"&", b"\t", b";", b","]
NUMBER = re.compile(rb"-?\d+(?:[.,]\d+)?(?:[eE][-+]?\d+)?")


def _synthetic_files(directory: Path) -> dict[str, Path]:
    t, joints, _ = vault_motion()
    xyz = np.zeros((len(t), 6, 3))
    xyz[..., 0], xyz[..., 1] = joints[..., 0] * 1000.0, joints[..., 1] * 1000.0
    trc = write_trc(directory / "vault.trc", t, xyz, list(ENGLISH))
    tracks = [
        (name, [(timecode(r / FPS), *(joints[r, k] * 100.0)) for r in range(len(t))])
        for k, name in enumerate(FRENCH)
    ]
    xml = directory / "vault.xml"
    xml.write_text(kinovea_xml(tracks), encoding="utf-8")
    out = {"trc": trc, "kinovea-xml": xml}
    try:
        import c3d  # noqa: F401 - the formats extra
    except ImportError:
        return out
    lab = np.zeros_like(xyz)  # X forward, Z up, mm
    lab[..., 0], lab[..., 2], lab[..., 1] = xyz[..., 0], xyz[..., 1], 250.0
    out["c3d"] = write_c3d(directory / "vault.c3d", lab, list(ENGLISH), rate=FPS)
    return out


# name -> (the valid file, the file name, read_tracks options, binary)
SOURCES = {
    "trc": ("vault.trc", dict(plane="XY"), False),
    "trc-real": (REAL / "trc" / "opensim_gait2392_subject01_walk1.trc", dict(plane="XY"), False),
    "kinovea-xml": ("vault.xml", dict(fps=FPS), False),
    "kinovea-xml-real": (REAL / "kinovea" / "kinovea_sample_complete.xml", dict(fps=59.94),
                         False),
    "kinovea-kva-real": (REAL / "kinovea" / "kinovea_sample_complete.kva", dict(fps=59.94),
                         False),
    "kinovea-text-real": (REAL / "kinovea" / "kinovea_sample_complete.txt", dict(fps=59.94),
                          False),
    "deeplabcut-labelled-real": (REAL / "deeplabcut" / "CollectedData_dlc_team.csv", {}, False),
    "c3d": ("vault.c3d", dict(plane="XZ"), True),
    "deeplabcut-labelled-path-real": (REAL / "deeplabcut" / "CollectedData_Mackenzie.csv", {},
                                      False),
    "deeplabcut-analysis-real": (REAL / "deeplabcut" /
                                 "reachingvideo1shortDLC_resnet50_TESTNov4shuffle1_10.csv", {},
                                 False),
}  # fmt: skip
NEEDS = {"kinovea-xml": "defusedxml", "kinovea-xml-real": "defusedxml",
         "kinovea-kva-real": "defusedxml", "c3d": "c3d"}  # fmt: skip
# real bugs this fuzzer finds: (format, case) -> (the exception that escapes, why), strict
# xfail until the reader is fixed. The first three it found (an unknown XML encoding, cut
# DeepLabCut rows) are fixed and pass as ordinary cases.
KNOWN: dict = {}


@pytest.fixture(scope="module")
def valid(tmp_path_factory) -> dict[str, tuple[bytes, str]]:
    """name -> (bytes of the valid file, its file name)."""
    made = _synthetic_files(tmp_path_factory.mktemp("valid"))
    out = {}
    for name, (source, _, _) in SOURCES.items():
        path = made.get(name) if isinstance(source, str) else source
        if path is not None:
            out[name] = (path.read_bytes(), path.name)
    return out


def _lines(data: bytes, rng, kind: str) -> bytes:
    lines = data.split(b"\n")
    if len(lines) < 3:
        return data[: len(data) // 2]
    i, j = (int(v) for v in rng.integers(0, len(lines), 2))
    if kind == "duplicate":
        lines[i:i] = [lines[i]] * int(rng.choice([1, 2, 50]))
    elif kind == "delete":
        del lines[i : i + int(rng.integers(1, 4))]
    else:
        lines[i], lines[j] = lines[j], lines[i]
    return b"\n".join(lines)


def _number(data: bytes, rng) -> bytes:
    found = list(NUMBER.finditer(data))
    if not found:
        return data + HUGE[0].encode()
    out = data
    picked = rng.choice(len(found), size=min(len(found), int(rng.integers(1, 4))), replace=False)
    for k in sorted(picked.tolist(), reverse=True):  # from the end: earlier offsets stay valid
        m = found[k]
        out = out[: m.start()] + HUGE[int(rng.integers(len(HUGE)))].encode() + out[m.end() :]
    return out


def _flip(data: bytes, rng) -> bytes:
    raw = bytearray(data)
    for pos in rng.integers(0, len(raw), int(rng.integers(1, 9))):
        raw[pos] ^= int(rng.integers(1, 256))
    return bytes(raw)


def _words(data: bytes, rng) -> bytes:
    """C3D: a 16-bit word of the header or parameter blocks set to an extreme value."""
    raw = bytearray(data)
    for _ in range(int(rng.integers(1, 4))):
        pos = 2 * int(rng.integers(0, min(len(raw), 1536) // 2))
        value = int(rng.choice([0, 1, 0x7FFF, 0x8000, 0xFFFF, 0x0200, 0x5400]))
        raw[pos : pos + 2] = value.to_bytes(2, "little")
    return bytes(raw)


def _blocks(data: bytes, rng) -> bytes:
    """C3D: one 512-byte block zeroed, repeated or removed."""
    n = max(1, len(data) // 512)
    k = int(rng.integers(0, n))
    block = data[512 * k : 512 * (k + 1)]
    kind = ["zero", "repeat", "remove"][int(rng.integers(3))]
    new = {"zero": bytes(len(block)), "repeat": block * 2, "remove": b""}[kind]
    return data[: 512 * k] + new + data[512 * (k + 1) :]


TEXT_KINDS = ("flip", "truncate", "duplicate", "delete", "swap", "number", "insert", "number")
BINARY_KINDS = ("flip", "truncate", "words", "blocks", "words", "flip")


def mutate(data: bytes, name: str, case: int) -> tuple[str, bytes]:
    """(kind, bytes) of case ``case`` of format ``name``: the same on every run."""
    rng = np.random.default_rng((SEED, list(SOURCES).index(name), case))
    kinds = BINARY_KINDS if SOURCES[name][2] else TEXT_KINDS
    kind = kinds[case % len(kinds)]
    if kind == "flip":
        return kind, _flip(data, rng)
    if kind == "truncate":
        return kind, data[: int(rng.integers(0, len(data)))]
    if kind in ("duplicate", "delete", "swap"):
        return kind, _lines(data, rng, kind)
    if kind == "number":
        return kind, _number(data, rng)
    if kind == "insert":
        pos = int(rng.integers(0, len(data) + 1))
        return kind, data[:pos] + NASTY[int(rng.integers(len(NASTY)))] + data[pos:]
    if kind == "words":
        return kind, _words(data, rng)
    return kind, _blocks(data, rng)


def read_bounded(path: Path, options: dict):
    """The tracks or the TrialFormatError of one read, after the checks of the contract."""
    before = path.read_bytes()
    start = time.perf_counter()
    try:
        outcome = read_tracks(path, **options)
    except TrialFormatError as err:  # the only error allowed (subclasses: not found)
        outcome = err
    elapsed = time.perf_counter() - start
    assert path.read_bytes() == before, "the reader changed its input"
    assert elapsed < TIME_GUARD_S, f"{elapsed:.1f} s"
    if isinstance(outcome, TrialFormatError):
        assert path.name in str(outcome), f"the message does not name the file: {outcome}"
    else:
        assert outcome.xy.shape == (len(outcome.frames), len(outcome.names), 2)
        assert outcome.time is None or len(outcome.time) == len(outcome.frames)
    return outcome


def _cases():
    for name in SOURCES:
        for case in range(CASES):
            known = KNOWN.get((name, case))
            marks = [] if known is None else [
                pytest.mark.xfail(strict=True, raises=known[0], reason=known[1])
            ]  # fmt: skip
            yield pytest.param(name, case, id=f"{name}-{case}", marks=marks)


@pytest.mark.parametrize("name", list(SOURCES))
def test_every_valid_source_reads(valid, tmp_path, name):
    if name in NEEDS:
        pytest.importorskip(NEEDS[name])
    data, file_name = valid[name]
    (tmp_path / file_name).write_bytes(data)
    assert not isinstance(read_bounded(tmp_path / file_name, SOURCES[name][1]), Exception)


@pytest.mark.parametrize(("name", "case"), list(_cases()))
def test_a_mutated_file_reads_or_is_refused(valid, tmp_path, name, case):
    if name in NEEDS:
        pytest.importorskip(NEEDS[name])
    data, file_name = valid[name]
    _, bad = mutate(data, name, case)
    (tmp_path / file_name).write_bytes(bad)
    read_bounded(tmp_path / file_name, SOURCES[name][1])


def test_deeplabcut_h5_is_not_fuzzed_byte_by_byte():
    pytest.skip(
        "DeepLabCut .h5: PyTables (HDF5's C library) can crash the process natively on a "
        "corrupted file; its bounds are tested on whole files in tests/importers/test_h5_bounds.py"
    )


# --- the writers: random trials written and read back ---------------------------------------

WRITER_CASES = 12


def random_trial(case: int) -> film.Trial:
    """A valid trial changed at random: length, first frame, rate, position, a gap of NaN."""
    rng = np.random.default_rng((SEED, 100, case))
    n = int(rng.integers(40, 400))
    base = make_trial(n)
    fps = float(rng.choice([25.0, 59.94, 99.95, 100.0, 119.88, 240.0, 1000.0]))
    first = int(rng.choice([0, 1, 100, 10**6]))
    joints = base.joints + rng.uniform(-50, 50, size=2)  # the whole body moved
    if case % 3 == 0:  # a joint unseen for a few frames (a gap the writers must keep)
        a = int(rng.integers(1, n - 6))
        joints[a : a + 5, int(rng.integers(6))] = np.nan
    time_s = first / fps + np.arange(n) / fps
    frames = np.arange(n) + first
    return film.Trial("vault", time_s, joints, frames, base.events, fps, dict(base.meta))


@pytest.mark.parametrize("case", range(WRITER_CASES))
def test_a_random_trial_written_as_trc_csv_and_mot_reads_back(tmp_path, case):
    trial = random_trial(case)
    trc = writers.write_trc(trial, tmp_path / "vault.trc")
    back = read_trc(trc, plane="XY")
    assert back.units == "mm" and len(back.names) == 6
    np.testing.assert_array_equal(back.frames, trial.frames)
    np.testing.assert_allclose(back.xy / 1000.0, trial.joints, rtol=1e-12, atol=1e-12)
    table = np.genfromtxt(writers.write_csv(trial, tmp_path / "vault.csv"), delimiter=",",
                          skip_header=1)  # fmt: skip
    np.testing.assert_array_equal(table[:, 0], trial.frames)
    np.testing.assert_array_equal(table[:, 2:].reshape(-1, 6, 2), trial.joints)
    mot = writers.write_mot(trial, tmp_path / "vault.mot")
    rows = np.loadtxt(mot, skiprows=7)
    assert rows.shape == (trial.n_frames, 8)
    np.testing.assert_array_equal(rows[:, 0], trial.time)
    angles = rows[:, 3:]
    known = np.isfinite(angles).all(axis=1)
    steps = np.abs(np.diff(angles[known], axis=0))
    assert (steps < 180.0).all(), "an angle jumps by about 360 degrees"
    for writer in (writers.write_trc, writers.write_csv, writers.write_mot):
        with pytest.raises(FileExistsError, match="nothing is overwritten"):
            writer(trial, tmp_path / f"vault.{writer.__name__[6:]}")


def random_film_trial(case: int) -> tuple[film.Trial, int, bool]:
    """(trial, decimals, valid): a trial save_trial must write, or one with a NaN it refuses.

    The test trial's free flight is filmed at 100 frames/s: its length, first frame, place,
    description and the decimals written change, not the rate (g would then be wrong)."""
    rng = np.random.default_rng((SEED, 200, case))
    base = make_trial(int(rng.integers(56, 76)))  # landing at row 50; later, below the floor
    joints = base.joints + np.array([rng.uniform(-1.5, 0.3), 0.0])  # hands on the horse
    valid = case % 4 != 3
    if not valid:
        joints[int(rng.integers(base.n_frames)), int(rng.integers(6)), int(rng.integers(2))] = (
            np.nan
        )
    first = int(rng.choice([0, 1, 7, 10**6]))
    words = "".join(chr(int(c)) for c in rng.integers(32, 0x2FF, 12))  # accents, quotes, \\
    meta = dict(base.meta, description=f"SYNTHETIC RECONSTRUCTION fuzz {case}: {words}")
    trial = film.Trial(base.name, base.time + first / 100.0, joints, np.arange(base.n_frames)
                       + first, base.events, base.fps, meta)  # fmt: skip
    return trial, int(rng.integers(4, 11)), valid


@pytest.mark.parametrize("case", range(WRITER_CASES))
def test_a_random_trial_saves_and_loads_back_or_is_refused_writing_nothing(tmp_path, case):
    trial, decimals, valid = random_film_trial(case)
    out = tmp_path / "out"
    if not valid:
        with pytest.raises(TrialFormatError, match="non-finite joint coordinate"):
            film.save_trial(trial, out, decimals=decimals)
        assert not out.exists() or not any(out.iterdir()), "a refused trial left a file"
        return
    csv_path, json_path = film.save_trial(trial, out, decimals=decimals)
    assert sorted(p.name for p in out.iterdir()) == ["trialx.csv", "trialx.json"]
    back = film.load_trial(json_path)
    np.testing.assert_array_equal(back.frames, trial.frames)
    np.testing.assert_allclose(back.joints, trial.joints, atol=0.5 * 10.0**-decimals + 1e-12)
    assert back.fps == trial.fps and back.events == trial.events
    assert back.meta["description"] == trial.meta["description"]
    again = tmp_path / "again"  # the same trial gives the same bytes
    film.save_trial(back, again, decimals=decimals)
    assert (again / "trialx.csv").read_bytes() == csv_path.read_bytes()


def test_a_trial_whose_events_are_past_its_end_is_refused(tmp_path):
    base = make_trial(34)  # the events of make_trial are rows 10, 30, 50
    with pytest.raises(TrialFormatError):
        film.save_trial(base, tmp_path / "out")
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
