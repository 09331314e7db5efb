"""The text readers (TRC, Kinovea's SpreadsheetML) bounded before they build anything, one error
type naming file and line for every malformed file, DataRate as the rate, .mot angles unwrapped.

Each bad case is a real file written here; a row limit is tested with the limit made small
(monkeypatch), never with millions of rows.
"""

import numpy as np
import pytest
from exports import kinovea_xml, timecode, trc_header
from signals import VAULT_BODY, vault_motion

from vaultlib import film, importers, kinematics
from vaultlib.film import limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers import spreadsheetml, trc
from vaultlib.importers.spreadsheetml import read_kinovea_xml
from vaultlib.importers.trc import read_trc
from vaultlib.importers.writers import write_mot, write_trc

# ---------------------------------------------------------------------------------------- TRC


def _trc(path, rows, *, markers=6, frames=None, rate="100", names=None):
    """A TRC file: the five header lines (NumFrames = ``frames``, default the rows), a blank
    line, then ``rows`` (each a list of cells) from line 7."""
    names = names or [f"M{k}" for k in range(markers)]
    declared = len(rows) if frames is None else frames
    lines = trc_header(path.name, names, rate=rate, frames=declared, markers=markers)
    lines += ["\t".join(str(c) for c in row) for row in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


def _rows(n=20, *, fps=100.0, markers=6):
    return [[i + 1, f"{i / fps:.5f}"] + ["1.0"] * (3 * markers) for i in range(n)]


def _edit(rows, r, c, value):
    rows[r][c] = value
    return rows


TRC_CASES = {  # name -> (file from tmp_path, message after the file's name)
    "frame_abc": (
        lambda d: _trc(d / "frame_abc.trc", _edit(_rows(), 3, 0, "abc")),
        r"line 10, Frame#: 'abc' is not a number",
    ),
    "value_abc": (
        lambda d: _trc(d / "value_abc.trc", _edit(_rows(), 3, 4, "abc")),
        r"line 10, M0 Z: 'abc' is not a number",
    ),
    "value_two_points": (  # plain characters, but not a number: read cell by cell, named
        lambda d: _trc(d / "value_two_points.trc", _edit(_rows(), 3, 7, "1.2.3")),
        r"line 10, M1 Z: '1.2.3' is not a number",
    ),
    "value_dash": (  # '-' is a missing cell: the row is read, the NumFrames lie refused
        lambda d: _trc(d / "value_dash.trc", _edit(_rows(), 3, 7, "-"), frames=21),
        r"line 3 says NumFrames = 21, the file has 20 data rows",
    ),
    "value_huge": (
        lambda d: _trc(d / "value_huge.trc", _edit(_rows(), 3, 4, "1e999")),
        r"line 10, column 5: '1e999' is not finite",
    ),
    "frame_1e20": (
        lambda d: _trc(d / "frame_1e20.trc", _edit(_rows(), 3, 0, "1e20")),
        r"line 10: Frame# 1e\+20 is beyond \+-1e\+09",
    ),
    "frame_fraction": (
        lambda d: _trc(d / "frame_fraction.trc", _edit(_rows(), 3, 0, "4.5")),
        r"line 10: Frame# '4.5' is not an integer",
    ),
    "nine_markers_in_rows": (
        lambda d: _trc(d / "nine_markers_in_rows.trc", _rows(markers=9)),
        r"line 7 has 29 cells \(9 markers\), the header 20 \(NumMarkers = 6 on line 3",
    ),
    "numframes_more": (
        lambda d: _trc(d / "numframes_more.trc", _rows(), frames=50),
        r"line 3 says NumFrames = 50, the file has 20 data rows \(lines 7-26",
    ),
    "numframes_huge": (
        lambda d: _trc(d / "numframes_huge.trc", _rows(), frames=10**20),
        r"line 3: NumFrames = '100000000000000000000' must be a whole number from 1 to 1000000",
    ),
    "nummarkers_abc": (
        lambda d: _trc(d / "nummarkers_abc.trc", _rows(), markers="abc", names=["M0"]),
        r"line 3, 'NumMarkers': 'abc' is not a number",
    ),
    "datarate_zero": (
        lambda d: _trc(d / "datarate_zero.trc", _rows(), rate="0"),
        r"line 3: 'DataRate' must be positive \(frames/s\), got 0.0",
    ),
    "datarate_disagrees": (  # times at 100 frames/s, the header says 120
        lambda d: _trc(d / "datarate_disagrees.trc", _rows(), rate="120"),
        r"line 10: time 0.03 s and frame 4 disagree with DataRate = 120 frames/s \(line 3\).*"
        r"the time column's own rate is 100 frames/s",
    ),
}


def test_missing_cells_trailing_tabs_and_a_bad_cell_among_plain_rows(tmp_path):
    rows = _rows()
    rows[2][2:5] = ["", "", ""]  # M0 missing: read at once, as NaN
    rows[3][5:8] = ["-", "NaN", "NA"]  # M1 missing, other words: read cell by cell
    rows[4] = rows[4] + ["", "", ""]  # trailing tabs
    tracks = read_trc(_trc(tmp_path / "gaps.trc", rows), plane="XY")
    assert np.isnan(tracks.xy[2, 0]).all() and np.isnan(tracks.xy[3, 1]).all()
    assert np.isfinite(np.delete(tracks.xy, [2, 3], axis=0)).all()
    rows[4][9] = "1.2.3"  # plain characters in a row with trailing tabs: named when read again
    with pytest.raises(TrialFormatError, match=r"gaps2\.trc: line 11, M2 Y: '1\.2\.3' is not"):
        read_trc(_trc(tmp_path / "gaps2.trc", rows), plane="XY")


def test_trc_rows_are_counted_before_the_text_is_read(tmp_path, monkeypatch):
    path = _trc(tmp_path / "long.trc", _rows(20))
    monkeypatch.setattr(limits, "MAX_FRAMES", 10)

    def never(*args, **kwargs):
        raise AssertionError("the text was read before the rows were counted")

    monkeypatch.setattr(trc, "read_text", never)
    with pytest.raises(TrialFormatError, match=r"long\.trc: more than 16 lines, so more than "
                       r"the 10 rows \(frames\)"):  # fmt: skip
        read_trc(path, plane="XY")


def test_a_declared_numframes_above_the_limit_is_refused(tmp_path, monkeypatch):
    path = _trc(tmp_path / "declared.trc", _rows(5), frames=20)
    monkeypatch.setattr(limits, "MAX_FRAMES", 10)
    with pytest.raises(TrialFormatError, match=r"declared\.trc: line 3: NumFrames = '20' must "
                       r"be a whole number from 1 to 10"):  # fmt: skip
        read_trc(path, plane="XY")


def _vault_trial(fps):
    t, joints, ev = vault_motion(fps=fps)
    meta = {"name": "v", "subject_mass_kg": 60.0, "events": ev}
    return film.Trial("v", t, joints, np.arange(len(t)) + 1, ev, fps, meta), ev


@pytest.mark.parametrize("fps", [99.95, 119.88, 59.94])
def test_datarate_is_the_rate_read_back(tmp_path, fps):
    trial, _ = _vault_trial(fps)
    path = write_trc(trial, tmp_path / "v.trc")
    assert path.read_text().splitlines()[2].split("\t")[0] == repr(fps)
    tracks = read_trc(path, plane="XY")
    np.testing.assert_allclose(np.diff(tracks.time), 1.0 / fps, rtol=1e-12)
    np.testing.assert_allclose(tracks.time, (tracks.frames - 1) / fps, rtol=0, atol=1e-12)


def test_datarate_119_88_is_the_imported_trials_rate(tmp_path):
    trial, ev = _vault_trial(119.88)
    path = write_trc(trial, tmp_path / "v.trc")
    back = importers.import_trial(path, plane="XY", events=[ev[k] + 1 for k in ev], mass=60.0)
    assert back.fps == pytest.approx(119.88, rel=1e-12)


def test_datarate_99_95_is_the_imported_trials_rate(tmp_path):
    trial, ev = _vault_trial(99.95)
    path = write_trc(trial, tmp_path / "v.trc")
    back = importers.import_trial(path, plane="XY", events=[ev[k] + 1 for k in ev], mass=60.0)
    assert back.fps == pytest.approx(99.95, rel=1e-12)


# ------------------------------------------------------------------------------- SpreadsheetML


def _xml(path, *, edit=None, tracks=None):
    tracks = tracks or [("wrist", [(timecode(i / 25), float(i), 2.0) for i in range(10)])]
    text = kinovea_xml(tracks)
    path.write_text(edit(text) if edit else text)
    return path


def _header_cell(attrs):
    """An edit putting ``attrs`` on the first cell of the first 'T X Y' header row."""
    head = '<Row><Cell><Data ss:Type="String">T<'
    return lambda s: s.replace(head, f'<Row><Cell {attrs}><Data ss:Type="String">T<', 1)


XML_CASES = {  # name -> (file from tmp_path, fps, message after the file's name)
    "index_1e9": (
        lambda d: _xml(d / "index_1e9.xml", edit=_header_cell('ss:Index="1000000000"')),
        r"line 16: ss:Index='1000000000' must be a whole number from 1 to 256",
    ),
    "index_abc": (
        lambda d: _xml(d / "index_abc.xml", edit=_header_cell('ss:Index="abc"')),
        r"line 16: ss:Index='abc' must be a whole number from 1 to 256",
    ),
    "index_back": (
        lambda d: _xml(
            d / "index_back.xml",
            edit=lambda s: s.replace(
                '<Cell><Data ss:Type="String">X<', '<Cell ss:Index="1"><Data ss:Type="String">X<', 1
            ),  # fmt: skip
        ),
        r"line 16: ss:Index=1 goes back",
    ),
    "merge_1e9": (
        lambda d: _xml(d / "merge_1e9.xml", edit=_header_cell('ss:MergeAcross="999999999"')),
        r"line 16: a cell reaches column 1000000000 \(ss:Index, ss:MergeAcross\), beyond the 256",
    ),
    "merge_negative": (
        lambda d: _xml(d / "merge_negative.xml", edit=_header_cell('ss:MergeAcross="-3"')),
        r"line 16: ss:MergeAcross='-3' must be a whole number from 0 to 256",
    ),
    "timecode_9999h_apart": (  # two tracks 9999 h apart: a grid of 9e8 frames
        lambda d: _xml(
            d / "timecode_9999h_apart.xml",
            tracks=[
                ("wrist", [("0:00:00:00", 1.0, 2.0), ("0:00:00:04", 1.0, 2.0)]),
                ("hip", [("9999:00:00:00", 1.0, 2.0)]),
            ],  # fmt: skip
        ),
        r"track 'hip', line \d+: it starts at frame 899910000, 899909998 frames after",
    ),
    "timecode_huge": (  # 999 999 h at 25 frames/s: frame 9e10
        lambda d: _xml(
            d / "timecode_huge.xml",
            tracks=[("wrist", [("999999:00:00:00", 1.0, 2.0), ("999999:00:00:04", 1.0, 2.0)])],
        ),
        r"track 'wrist', line 17: time 3\.6e\+09 is frame 8\.99999e\+10 at 25 frames/s, "
        r"beyond \+-1e\+09",
    ),
    "value_abc": (
        lambda d: _xml(d / "value_abc.xml", edit=lambda s: s.replace(">3.0<", ">abc<", 1)),
        r"line 20: 'abc' is not a number",
    ),
    "four_cells": (
        lambda d: _xml(
            d / "four_cells.xml",
            edit=lambda s: s.replace(
                ">3.0</Data></Cell>",
                '>3.0</Data></Cell><Cell ss:Index="200"><Data ss:Type="Number">1</Data></Cell>',
                1,
            ),  # fmt: skip
        ),
        r"line 20: expected 3 cells \(time, x, y\) in columns 1-3, got .*column 200: '1', "
        r"column 201: '2.0'",
    ),
}


BAD_FILES = {  # one reader, its cases and its file suffix
    "trc": (lambda p: read_trc(p, plane="XY"), TRC_CASES),
    "xml": (lambda p: read_kinovea_xml(p, fps=25.0), XML_CASES),
}


@pytest.mark.parametrize(
    ("kind", "case"), [(k, c) for k, (_, cases) in BAD_FILES.items() for c in cases]
)
def test_a_bad_file_is_refused_naming_file_and_line(tmp_path, kind, case):
    read, cases = BAD_FILES[kind]
    make, message = cases[case]
    path = make(tmp_path)
    with pytest.raises(TrialFormatError, match=rf"{case}\.{kind}: {message}"):
        read(path)


@pytest.mark.parametrize("fps", [0.0, -25.0, float("nan")])
def test_a_bad_fps_is_refused_naming_the_file(tmp_path, fps):
    path = _xml(tmp_path / "fps.xml")
    with pytest.raises(TrialFormatError, match=r"fps\.xml: 'fps' must be"):
        read_kinovea_xml(path, fps=fps)


def test_frames_beyond_the_limit_in_frame_units(tmp_path):
    rows = [("1e20", 1.0, 2.0), ("1e20", 1.0, 2.0)]
    path = _xml(tmp_path / "frames.xml", tracks=[("wrist", rows)])
    with pytest.raises(TrialFormatError, match=r"frames\.xml: track 'wrist', line 17: time "
                       r"1e\+20 is frame 1e\+20, beyond"):  # fmt: skip
        read_kinovea_xml(path, time_unit="frames")


def test_workbook_rows_are_counted_before_the_xml_is_parsed(tmp_path, monkeypatch):
    path = _xml(tmp_path / "long.xml")
    monkeypatch.setattr(spreadsheetml, "MAX_ROWS", 5)

    def never(*args, **kwargs):
        raise AssertionError("the XML was parsed before its rows were counted")

    monkeypatch.setattr(spreadsheetml, "_Rows", never)  # the parser's handler
    with pytest.raises(TrialFormatError, match=r"long\.xml: more than 5 <Row> elements"):
        read_kinovea_xml(path, fps=25.0)


def test_rows_the_byte_count_misses_are_counted_while_parsing(tmp_path, monkeypatch):
    # rows under another prefix of the namespace: the parser's own count refuses them
    def prefixed(text):
        text = text.replace("<Row", "<p:Row").replace("</Row", "</p:Row")
        return text.replace("<Workbook ", f'<Workbook xmlns:p="{spreadsheetml.SS}" ')

    path = _xml(tmp_path / "prefixed.xml", edit=prefixed)
    assert read_kinovea_xml(path, fps=25.0).xy.shape == (10, 1, 2)
    monkeypatch.setattr(spreadsheetml, "MAX_ROWS", 5)
    with pytest.raises(TrialFormatError, match=r"prefixed\.xml: more than 5 rows, more than"):
        read_kinovea_xml(path, fps=25.0)


# ------------------------------------------------------------------------------------- .mot


def test_mot_angles_are_unwrapped_where_a_relative_angle_crosses_180(tmp_path):
    t, joints, ev = vault_motion()
    q = kinematics.joints_to_q(joints)
    n = len(t)
    q[:, 4] = np.angle(np.exp(1j * np.radians(np.linspace(150.0, 210.0, n))))  # wrapped at 180
    joints = kinematics.q_to_joints(q, VAULT_BODY)
    meta = {"name": "w", "subject_mass_kg": 60.0, "events": ev}
    trial = film.Trial("w", t, joints, np.arange(n), ev, 100.0, meta)
    assert np.abs(np.diff(np.degrees(kinematics.joints_to_q(joints)[:, 4]))).max() > 300
    path = write_mot(trial, tmp_path / "w.mot")
    table = np.array([ln.split("\t") for ln in path.read_text().splitlines()[7:]], dtype=float)
    angles = table[:, 3:]  # x3..x7 (degrees)
    assert np.abs(np.diff(angles, axis=0)).max() < 10.0  # no jump of 360 degrees
    np.testing.assert_allclose(angles[:, 2], np.linspace(150.0, 210.0, n), atol=1e-9)
    back = table[:, 1:].copy()
    back[:, 2:] = np.radians(back[:, 2:])
    np.testing.assert_allclose(kinematics.q_to_joints(back, VAULT_BODY), joints, atol=1e-12)
