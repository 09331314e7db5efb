"""Files the tools themselves wrote (tests/data/real/, see its PROVENANCE.md), read as a user
would get them: each file of the corpus is one test, its markers, frames and rate checked
against what its own header says; real files edited the way real files break are refused,
naming the line."""

import csv
import re
import struct
import warnings
from pathlib import Path

import numpy as np
import pytest

from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.import_trial import read_tracks

REAL = Path(__file__).resolve().parents[1] / "data" / "real"
TRC = sorted((REAL / "trc").glob("*.trc"))
DLC = sorted((REAL / "deeplabcut").glob("*.csv"))
C3D = sorted((REAL / "c3d").glob("*.c3d"))
C3D_REFUSED = {  # real files that lack what a trial needs: the sentence names what
    "c3dorg_sample16_basketball.c3d": r"no point was seen in any of its 34 frames: all 22 points",
    "ezc3d_optotrak.c3d": r"the point data are truncated: frames 1-1149 .* need 992736 bytes "
    r"from offset 3584, the file has 25056 there \(room for 29 frames\): it is cut",
}
C3D_READ = [p for p in C3D if p.name not in C3D_REFUSED]


def trc_header(path: Path) -> dict:
    lines = path.read_text(encoding="latin-1").splitlines()
    keys, values = lines[1].split("\t"), lines[2].split("\t")
    return {k: v.strip() for k, v in zip(keys, values, strict=False) if k}


def test_the_corpus_is_there_and_every_file_has_its_provenance():
    listed = (REAL / "PROVENANCE.md").read_text()
    files = TRC + DLC + C3D + sorted(REAL.glob("*/*.h5")) + sorted(REAL.glob("mot/*.mot"))
    assert len(TRC) >= 2 and len(DLC) >= 2 and len(C3D_READ) >= 2
    assert set(C3D_REFUSED) <= {p.name for p in C3D}
    for path in files:
        assert f"`{path.relative_to(REAL).as_posix()}`" in listed, f"{path.name}: no provenance"


@pytest.mark.parametrize("path", TRC, ids=lambda p: p.name)
def test_real_trc_files_are_read_as_their_header_says(path):
    head = trc_header(path)
    tracks = read_tracks(path, plane="XY")
    assert tracks.tool == "trc" and tracks.units == head["Units"]
    assert len(tracks.names) == int(head["NumMarkers"])
    assert len(tracks.frames) == int(head["NumFrames"])
    rate = float(head["DataRate"])
    span = (tracks.time[-1] - tracks.time[0]) * rate  # frames, from times written to 1 ms
    assert span == pytest.approx(tracks.frames[-1] - tracks.frames[0], abs=1e-3 * rate)
    assert (np.diff(tracks.frames) == 1).all()


def test_a_real_trc_with_a_dropped_frame_is_refused_at_its_line(tmp_path):
    # OpenSim's Hamner file writes 3-decimal times (0.017 s for frame 2 at 60 Hz): they pass;
    # remove one row and number the frames on, and the time column gives the loss away
    src = REAL / "trc" / "opensim_hamner_subject02_running.trc"
    lines = src.read_text(encoding="latin-1").splitlines()
    first = next(i for i in range(5, len(lines)) if lines[i].strip())
    rows = lines[first:]
    del rows[10]
    renumbered = [f"{k + 1}\t" + r.split("\t", 1)[1] for k, r in enumerate(rows)]
    bad = tmp_path / "dropped.trc"
    bad.write_text("\n".join(lines[:first] + renumbered) + "\n", encoding="latin-1")
    words = rf"dropped\.trc: line {first + 11}: time 0\.183 s and frame 11 disagree with DataRate"
    with pytest.raises(TrialFormatError, match=words + r" = 60.*a frame is missing"):
        read_tracks(bad, plane="XY")


def c3d_header(path: Path) -> dict:
    """What a C3D file's own 512-byte header says, read with struct alone: points, first and
    last frame, frame rate; the processor (byte 4 of the parameter section) sets the byte order
    and, for DEC, the float layout (PDP-11 words swapped, exponent bias 2 higher than IEEE)."""
    data = path.read_bytes()
    processor = data[(data[0] - 1) * 512 + 3]
    order = ">" if processor == 86 else "<"  # MIPS is big-endian; Intel and DEC little
    points, _, first, last = struct.unpack(order + "4H", data[2:10])
    raw = data[20:24]
    if processor == 85:
        rate = struct.unpack("<f", raw[2:4] + raw[0:2])[0] / 4
    else:
        rate = struct.unpack(order + "f", raw)[0]
    (scale,) = struct.unpack("<f", data[12:16][2:4] + data[12:16][0:2]) if processor == 85 else \
        struct.unpack(order + "f", data[12:16])  # fmt: skip
    scale = scale / 4 if processor == 85 else scale
    kind = {84: "Intel", 85: "DEC", 86: "MIPS"}[processor]
    return {"points": points, "first": first, "last": last, "rate": rate, "scale": scale,
            "processor": kind}  # fmt: skip


@pytest.mark.parametrize("path", C3D_READ, ids=lambda p: p.name)
def test_real_c3d_files_are_read_as_their_header_says(path):
    head = c3d_header(path)
    tracks = read_tracks(path, plane="XZ")
    assert tracks.tool == "c3d" and tracks.y_down is False
    assert len(tracks.names) == head["points"]  # POINT:LABELS may list more: the first USED
    assert tracks.frames.tolist() == list(range(head["first"], head["last"] + 1))
    assert tracks.rate == pytest.approx(head["rate"], rel=1e-6)
    np.testing.assert_allclose(np.diff(tracks.time), 1 / head["rate"], rtol=1e-6)
    assert tracks.units in ("mm", "m") and not np.isnan(tracks.xy).all()


def test_real_c3d_points_equal_the_c3d_packages_frame_by_frame_read():
    """vaultlib reads the point block in one piece; the c3d package frame by frame. (Its frame
    reader stops at Kinetics Toolkit's file, on a SCALE parameter of no value: vaultlib does
    not read analog data, so it reads the points of that file too.)"""
    c3d = pytest.importorskip("c3d")
    compared = 0
    for path in C3D_READ:
        tracks = read_tracks(path, plane="XZ")
        with path.open("rb") as f, warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                ref = np.stack([p for _, p, _ in c3d.Reader(f).read_frames()])
            except AssertionError:
                assert path.name.startswith("ktk_"), path.name
                continue
        compared += 1
        seen = ref[..., 3] >= 0
        assert (~np.isnan(tracks.xy).any(axis=-1) == seen).all(), path.name
        np.testing.assert_allclose(tracks.xy[seen], ref[..., [0, 2]][seen], rtol=1e-6)
    assert compared >= 3


def test_one_capture_in_three_processors_reads_the_same():
    """c3d.org's sample 2: one capture written for Intel (float), DEC (float) and SGI/MIPS
    (16-bit integers times POINT:SCALE), read alike to the integers' resolution."""
    kinds = ("pc_real", "dec_real", "sgi_int")
    files = {k: REAL / "c3d" / f"c3dorg_sample02_{k}.c3d" for k in kinds}
    heads = {k: c3d_header(p) for k, p in files.items()}
    assert [h["processor"] for h in heads.values()] == ["Intel", "DEC", "MIPS"]
    assert heads["sgi_int"]["scale"] > 0 and heads["pc_real"]["scale"] < 0  # int, float
    read = {k: read_tracks(p, plane="XZ") for k, p in files.items()}
    ref = read["pc_real"]
    for t in read.values():
        assert t.names == ref.names and t.units == "mm"
        np.testing.assert_array_equal(np.isnan(t.xy), np.isnan(ref.xy))
    np.testing.assert_array_equal(read["dec_real"].xy, ref.xy)
    seen = ~np.isnan(ref.xy)
    step = heads["sgi_int"]["scale"]
    assert np.abs(read["sgi_int"].xy[seen] - ref.xy[seen]).max() <= step * (1 + 1e-6)


@pytest.mark.parametrize("name", sorted(C3D_REFUSED))
def test_real_c3d_files_without_what_a_trial_needs_are_refused_saying_what(name):
    path = REAL / "c3d" / name
    with pytest.raises(TrialFormatError) as err:
        read_tracks(path, plane="XZ")
    text = str(err.value)
    assert text.startswith(f"{path}: ") and re.search(C3D_REFUSED[name], text), text
    assert "export" in text and not re.search(r"\w+Error|!", text), text  # what to do


def test_a_real_c3d_without_point_units_asks_for_them(tmp_path):
    """A C3D file without POINT:UNITS (c3d.org's sample 16 has none) gives no unit: the
    import then asks for units= instead of guessing mm."""
    c3d = pytest.importorskip("c3d")
    data = bytearray((REAL / "c3d" / "c3dorg_sample02_pc_real.c3d").read_bytes())
    group = data.index(b"POINT")  # the group's record: name length, -id, name
    gid = -struct.unpack("b", data[group - 1 : group])[0]
    at = data.index(bytes([5, gid]) + b"UNITS") + 2  # POINT:UNITS, not ANALOG:UNITS
    data[at : at + 5] = b"UNITX"
    path = tmp_path / "no_units.c3d"
    path.write_bytes(bytes(data))
    with path.open("rb") as f, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert c3d.Reader(f).get("POINT:UNITS") is None
    tracks = read_tracks(path, plane="XZ")
    assert tracks.units is None and len(tracks.names) == 36


def dlc_header(path: Path):
    with path.open(newline="") as f:
        rows = [r for r in csv.reader(f) if any(c.strip() for c in r)]
    labels = [r[0] for r in rows[:4]]
    n_head = labels.index("coords") + 1
    coords = rows[n_head - 1]
    n_index = next(k for k in range(1, len(coords)) if coords[k])
    levels = [rows[labels.index(x)][n_index:] for x in ("individuals", "bodyparts") if x in labels]
    keys = list(zip(*levels, strict=True))
    return rows, n_head, n_index, coords, list(dict.fromkeys(keys))


@pytest.mark.parametrize("path", DLC, ids=lambda p: p.name)
def test_real_deeplabcut_files_are_read_as_their_header_says(path):
    rows, n_head, n_index, coords, parts = dlc_header(path)
    data = rows[n_head:]
    tracks = read_tracks(path)
    assert tracks.tool == "deeplabcut" and tracks.units == "pixel" and tracks.y_down
    assert len(tracks.names) == len(parts) and len(tracks.frames) == len(data)
    labelled = "likelihood" not in coords
    if labelled:  # the frame of each image is the number in its name, rows in frame order
        want = sorted(int(re.search(r"img0*(\d+)\.png", r[n_index - 1])[1]) for r in data)
        assert tracks.frames.tolist() == want and not tracks.low_confidence
        # an unlabelled body part is a gap, a label a point
        empty = sum(c.strip() == "" for r in data for c in r[n_index:])
        assert 2 * int(np.isnan(tracks.xy).any(axis=-1).sum()) == empty
    else:
        assert tracks.frames.tolist() == [int(r[0]) for r in data]
        lk = np.array([[float(r[k]) for k, c in enumerate(coords) if c == "likelihood"]
                       for r in data])  # fmt: skip
        assert int(np.isnan(tracks.xy).any(axis=-1).sum()) == int((lk < 0.6).sum())


def test_real_labelled_files_refuse_two_videos_and_a_frame_labelled_twice(tmp_path):
    src = (REAL / "deeplabcut" / "CollectedData_shaokai.csv").read_text().splitlines()
    two = tmp_path / "two.csv"
    two.write_text("\n".join(src[:4] + [src[4].replace("golden_mouse", "other_video", 1)]
                             + src[5:]) + "\n")  # fmt: skip
    with pytest.raises(TrialFormatError, match=r"two\.csv: labelled frames of 2 videos"):
        read_tracks(two)
    twice = tmp_path / "twice.csv"
    twice.write_text("\n".join(src + [src[5]]) + "\n")
    with pytest.raises(TrialFormatError, match=r"twice\.csv: rows 6 and 16 both label frame 393"):
        read_tracks(twice)
    image = tmp_path / "image.csv"
    image.write_text("\n".join(src[:3] + [src[3].replace("img0067.png", "frame_a.png")]
                               + src[4:]) + "\n")  # fmt: skip
    with pytest.raises(TrialFormatError, match=r"image\.csv: row 4: 'frame_a\.png' is neither"):
        read_tracks(image)


KINOVEA = REAL / "kinovea"
KVA = KINOVEA / "kinovea_sample_complete.kva"  # Kinovea 0.8.16's sample, 60 (59.94) frames/s
KVA_FPS = 59.94  # the file states no rate; its UserTime (hundredths) step is 1/60 s


def kva_tracks(path: Path) -> list[dict]:
    """What the .kva itself says of each track, read with the standard library."""
    import xml.etree.ElementTree as ET

    root = ET.parse(path).getroot()
    per_frame = float(root.findtext("AverageTimeStampsPerFrame"))
    out = []
    for track in root.iter("Track"):
        points = track.findall("TrackPointList/TrackPoint")
        out.append({
            "name": track.find("MainLabel").get("Text"),
            "unit": track.find("TrackPointList").get("UserUnitLength"),
            "count": int(track.find("TrackPointList").get("Count")),
            "start": round(float(track.findtext("TimePosition")) / per_frame),
            "xy": [[float(p.get("UserXInvariant")), float(p.get("UserYInvariant"))]
                   for p in points],
        })  # fmt: skip
    keys = len(root.findall("Keyframes/Keyframe"))
    return out, keys


def test_the_kinovea_corpus_is_there_with_its_provenance():
    listed = (REAL / "PROVENANCE.md").read_text()
    files = sorted(KINOVEA.iterdir())
    assert {p.suffix for p in files} == {".kva", ".xml", ".txt"}
    for path in files:
        assert f"`{path.relative_to(REAL).as_posix()}`" in listed, f"{path.name}: no provenance"


def test_a_real_kva_is_read_with_its_tracks_frames_and_units():
    want, keys = kva_tracks(KVA)
    tracks = read_tracks(KVA, fps=KVA_FPS)
    assert tracks.tool == "kinovea-kva" and tracks.names == tuple(t["name"] for t in want)
    assert tracks.units == "pixel" and want[0]["unit"] == "px" and tracks.y_down is False
    for p, t in enumerate(want):
        present = ~np.isnan(tracks.xy[:, p]).any(axis=-1)
        assert present.sum() == t["count"] == len(t["xy"])
        assert tracks.frames[present][0] == t["start"]  # its TimePosition, in frames
        assert (np.diff(tracks.frames[present]) == 1).all()
        np.testing.assert_array_equal(tracks.xy[present, p], t["xy"])
    np.testing.assert_allclose(np.diff(tracks.time), 1 / KVA_FPS)
    # the key images, drawings and stopwatches are not dropped in silence
    assert f"{keys} key images skipped" in tracks.notes
    assert any("3 Angle" in n and "3 Line" in n for n in tracks.notes)
    assert "2 stopwatches skipped" in tracks.notes


def test_kinoveas_own_exports_of_the_real_kva_read_as_the_kva():
    kva = read_tracks(KVA, fps=KVA_FPS)
    xml = read_tracks(KINOVEA / "kinovea_sample_complete.xml", fps=KVA_FPS)
    txt = read_tracks(KINOVEA / "kinovea_sample_complete.txt", fps=KVA_FPS)
    assert xml.tool == "kinovea-xml" and txt.tool == "kinovea"
    assert xml.names == kva.names and xml.units == "pixel"  # 'Label :' and 'Coords (x,y:px...'
    for other in (xml, txt):  # 0.8 exports count each track's time from its first point
        assert len(other.frames) == len(kva.frames) and other.frames[0] == 0
        np.testing.assert_array_equal(other.xy, kva.xy)
    # the workbook's other tables are skipped and named, with their rows
    text = (KINOVEA / "kinovea_sample_complete.xml").read_text(encoding="utf-8")
    for table, rows in (("Key Images", 9), ("Points", 1), ("Lines", 1), ("Angles", 3),
                        ("Stopwatches", 2)):  # fmt: skip
        assert f'String">{table}</Data>' in text
        assert any(f"table {table!r} skipped ({rows} rows" in n for n in xml.notes), table


def test_a_real_kva_without_tracks_and_a_wrong_rate_are_refused():
    simple = KINOVEA / "kinovea_sample_simple.kva"
    words = r"kinovea_sample_simple\.kva: a Kinovea annotation file \(\.kva\) with no trajectory "
    with pytest.raises(TrialFormatError, match=words + r".*found: 1 key images skipped.*1 Angle"):
        read_tracks(simple)
    with pytest.raises(TrialFormatError, match=r"complete\.kva: this \.kva \(Kinovea 0\.8\) states "
                       "no frame rate.*pass fps="):  # fmt: skip
        read_tracks(KVA)
    with pytest.raises(TrialFormatError, match=r"complete\.kva: track 'Traj', point 3: Kinovea "
                       r"wrote the time 0:00:00:03 but at 25 frames/s"):  # fmt: skip
        read_tracks(KVA, fps=25)


def test_real_kva_files_broken_the_way_files_break_are_refused_naming_what(tmp_path):
    text = KVA.read_text(encoding="utf-8-sig")
    cut = tmp_path / "cut.kva"
    cut.write_text(text.replace(">585;361;1502<", ">585;361<"), encoding="utf-8")
    with pytest.raises(TrialFormatError, match=r"cut\.kva: track 'Traj', point 2: expected "
                       r"'x;y;timestamp', got '585;361'"):  # fmt: skip
        read_tracks(cut, fps=KVA_FPS)
    truncated = tmp_path / "truncated.kva"
    truncated.write_text(text[: text.index("<Tracks>") + 200], encoding="utf-8")
    with pytest.raises(TrialFormatError, match=r"truncated\.kva: a Kinovea annotation file "
                       r"\(\.kva\), but not well-formed XML"):  # fmt: skip
        read_tracks(truncated, fps=KVA_FPS)
    stated = tmp_path / "stated.kva"
    stated.write_text(text.replace("<FirstTimeStamp>", "<CaptureFramerate>59.94</CaptureFramerate>"
                                   "<FirstTimeStamp>"), encoding="utf-8")  # fmt: skip
    assert read_tracks(stated).frames.tolist() == read_tracks(KVA, fps=KVA_FPS).frames.tolist()
    with pytest.raises(TrialFormatError, match=r"stated\.kva: fps=25 was passed but the file's "
                       r"<CaptureFramerate> says 59\.94"):  # fmt: skip
        read_tracks(stated, fps=25)
    # as Kinovea 2.1 writes it: pixels only, and a calibration this reader does not apply
    pixels = re.sub(r' User\w+="[^"]*"', "", text).replace(">2.0<", ">2.1<")
    raw = tmp_path / "raw.kva"
    raw.write_text(pixels, encoding="utf-8")
    tracks = read_tracks(raw, fps=KVA_FPS)
    assert tracks.units == "pixel" and tracks.y_down is True
    assert tracks.xy[~np.isnan(tracks.xy[:, 0, 0]), 0][1].tolist() == [585, 361]
    line = ("<Calibration><CalibrationLine><Length>100</Length></CalibrationLine>"
            "<Unit Abbreviation=\"cm\">Centimeters</Unit></Calibration><Keyframes>")  # fmt: skip
    calibrated = tmp_path / "calibrated.kva"
    calibrated.write_text(pixels.replace("<Keyframes>", line, 1), encoding="utf-8")
    words = r"calibrated\.kva: this \.kva is calibrated \(<Calibration> holds <CalibrationLine>\)"
    with pytest.raises(TrialFormatError, match=words + ".*export the trajectories to CSV"):
        read_tracks(calibrated, fps=KVA_FPS)


def test_a_real_kinovea_workbook_with_a_frame_removed_is_refused_at_its_line(tmp_path):
    src = (KINOVEA / "kinovea_sample_complete.xml").read_text(encoding="utf-8")
    rows = re.findall(r"<Row>.*?</Row>", src, flags=re.S)
    victim = next(r for r in rows if ">348.00<" in r)
    bad = tmp_path / "removed.xml"
    bad.write_text(src.replace(victim, "", 1), encoding="utf-8")
    with pytest.raises(TrialFormatError, match=r"removed\.xml: track 'Traj', line \d+: time 0\.05 "
                       r"is not frame 2 at 59\.94 frames/s.*frames removed"):  # fmt: skip
        read_tracks(bad, fps=KVA_FPS)
    with pytest.raises(TrialFormatError, match=r"complete\.xml: Kinovea rounds its timecodes"):
        read_tracks(KINOVEA / "kinovea_sample_complete.xml")
