"""Kinovea's calibration of a .kva applied as Kinovea applies it: pixels to metres.

The files are the real ones of the corpus (``tests/data/real/kinovea``, PROVENANCE.md): Kinovea
0.8.16's sample with its track, made a 2.1 file as the existing real-file tests do (pixels only),
and Kinovea 0.9.4's documentation file, whose ``<Calibration>`` is the block every 0.9 file
carries. The calibrations put into them are written as Kinovea's ``CalibrationHelper.WriteXml``
and ``CalibratorPlane.WriteLineXml`` / ``WritePlaneXml`` write them (no calibrated .kva was
found in any stored repository). Every expected value is computed here from the file's own XML
numbers, by geometry (a line) or Heckbert's closed-form square-to-quad map (a plane), not by the
reader's code.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from vaultlib.film.checks import TrialFormatError
from vaultlib.importers import read_tracks
from vaultlib.importers.kva_calibration import read_calibration

KINOVEA = Path(__file__).parents[1] / "data" / "real" / "kinovea"
SAMPLE = KINOVEA / "kinovea_sample_complete.kva"  # Kinovea 0.8.16's sample, one track 'Traj'
DOCS = KINOVEA / "kinovea_docs_distorted.kva"  # Kinovea 0.9.4, <Calibration> in pixels
FPS = 59.94  # the sample states no rate; its UserTime step is 1/60 s
LENS0 = (  # no lens distortion, as Kinovea writes it when none was calibrated
    "<CameraCalibration><Fx>1</Fx><Fy>1</Fy><Cx>0</Cx><Cy>0</Cy><K1>0</K1><K2>0</K2><K3>0</K3>"
    "<P1>0</P1><P2>0</P2><PixelsPerMM>0</PixelsPerMM><Path /></CameraCalibration>"
)
METRES = {"Millimeters": 1e-3, "Centimeters": 1e-2, "Meters": 1.0, "Inches": 0.0254,
          "Feet": 0.3048, "Yards": 0.9144}  # fmt: skip


def pixel_kva() -> str:
    """The real sample as Kinovea 2.1 writes a track: pixels only (x;y;timestamp)."""
    text = SAMPLE.read_text(encoding="utf-8-sig")
    return re.sub(r' User\w+="[^"]*"', "", text).replace(">2.0<", ">2.1<")


def line_block(*, length="180", a="300;400", b="500;350", origin=None, offset="0;0",
               unit="Centimeters", axis="LineHorizontal", lens=LENS0) -> str:  # fmt: skip
    """A <Calibration> by line, element by element as Kinovea's writer orders them."""
    origin = origin or f"0;{length}"  # Kinovea's default: the segment's start A
    return (f"<Calibration><CalibrationLine><Length>{length}</Length><Segment><A>{a}</A>"
            f"<B>{b}</B></Segment><Origin>{origin}</Origin><Offset>{offset}</Offset>"
            f"<Axis>{axis}</Axis></CalibrationLine><CalibrationDrawingId>"
            "5f1c1f0e-1d1a-4d8e-9a33-0d7c41b0c0de</CalibrationDrawingId>"
            f'<Unit Abbreviation="cm">{unit}</Unit>{lens}</Calibration>')  # fmt: skip


QUAD = {"A": "400;250", "B": "700;280", "C": "760;470", "D": "330;430"}  # a grid in perspective


def plane_block(*, size="400;300", quad=QUAD, origin="0;300", offset="0;0",
                unit="Centimeters") -> str:  # fmt: skip
    corners = "".join(f"<{k}>{v}</{k}>" for k, v in (quad or {}).items())
    quad_xml = f"<Quadrilateral>{corners}</Quadrilateral>" if quad else ""
    return (f"<Calibration><CalibrationPlane><Size>{size}</Size>{quad_xml}<Origin>{origin}"
            f"</Origin><Offset>{offset}</Offset></CalibrationPlane><CalibrationDrawingId>"
            "00000000-0000-0000-0000-000000000000</CalibrationDrawingId>"
            f'<Unit Abbreviation="cm">{unit}</Unit>{LENS0}</Calibration>')  # fmt: skip


def write(tmp_path: Path, name: str, block: str, text: str | None = None) -> Path:
    path = tmp_path / name
    path.write_text((text or pixel_kva()).replace("<Keyframes>", block + "<Keyframes>", 1),
                    encoding="utf-8")  # fmt: skip
    return path


def pair(text: str) -> np.ndarray:
    return np.array([float(v) for v in text.split(";")])


def file_pixels(path: Path) -> np.ndarray:
    """The track's points (m, 2) as the file writes them: image pixels, y down."""
    root = ET.parse(path).getroot()
    return np.array([[float(c) for c in p.text.split(";")[:2]]
                     for p in root.iter("TrackPoint")])  # fmt: skip


def calibration_element(path: Path):
    """The file's <CalibrationLine> or <CalibrationPlane>, read with the standard library."""
    return ET.parse(path).getroot().find("Calibration")[0]


def read_points(path: Path) -> np.ndarray:
    tracks = read_tracks(path, fps=FPS)
    xy = tracks.xy[:, 0]
    return tracks, xy[~np.isnan(xy).any(axis=1)]


# ----- a line ------------------------------------------------------------------------------


@pytest.mark.parametrize("origin, offset", [(None, "0;0"), ("35.5;120", "10;-4")])
def test_a_line_calibration_gives_each_point_in_metres_as_the_files_numbers_imply(
    tmp_path, origin, offset
):
    path = write(tmp_path, "line.kva", line_block(origin=origin, offset=offset))
    tracks, got = read_points(path)
    assert tracks.units == "m" and tracks.y_down is False
    assert any("calibrated by a line in Centimeters" in n for n in tracks.notes)
    # independently: the segment A -> B is the +x axis, its left normal (image up) is +y
    line = calibration_element(path)
    a, b = pair(line.findtext("Segment/A")), pair(line.findtext("Segment/B"))
    length = float(line.findtext("Length"))
    o, off = pair(line.findtext("Origin")), pair(line.findtext("Offset"))
    d = b - a
    ux, uy = d / np.hypot(*d), np.array([d[1], -d[0]]) / np.hypot(*d)
    scale = length / np.hypot(*d)  # cm a pixel
    v = file_pixels(path) - a
    want = np.stack([scale * v @ ux - o[0] + off[0], scale * v @ uy + o[1] - length + off[1]], 1)
    np.testing.assert_allclose(got, want * 0.01, rtol=1e-12, atol=1e-12)
    # the known point of the real file (its second, 585;361) on its own
    k = int(np.flatnonzero((file_pixels(path) == [585, 361]).all(axis=1))[0])
    x = scale * ((585 - a[0]) * d[0] + (361 - a[1]) * d[1]) / np.hypot(*d) - o[0] + off[0]
    np.testing.assert_allclose(got[k, 0], x * 0.01, rtol=1e-12)
    if origin is None:  # Kinovea's default origin is the segment's start
        assert np.allclose(o, [0, length])


def test_the_metres_per_pixel_of_a_line_and_its_unit(tmp_path):
    for unit, metres in METRES.items():
        path = write(tmp_path, f"{unit}.kva", line_block(unit=unit, length="2.5"))
        cal = read_calibration(ET.parse(path).getroot(), str(path))
        assert cal.unit == unit and cal.metres_per_unit == metres
        assert cal.metres_per_pixel == pytest.approx(2.5 / np.hypot(200, 50) * metres, rel=1e-12)
        # one pixel along the segment is metres_per_pixel apart, and so is one across it
        p = np.array([[300.0, 400.0], [300 + 200 / np.hypot(200, 50), 400 - 50 / np.hypot(200, 50)],
                      [300 + 50 / np.hypot(200, 50), 400 + 200 / np.hypot(200, 50)]])  # fmt: skip
        m = cal.to_metres(p)
        np.testing.assert_allclose(np.hypot(*(m[1] - m[0])), cal.metres_per_pixel, rtol=1e-12)
        np.testing.assert_allclose(np.hypot(*(m[2] - m[0])), cal.metres_per_pixel, rtol=1e-12)
        np.testing.assert_allclose(m[0], 0, atol=1e-12)  # the origin is the segment's start


def test_kinovea_0_8_and_0_9_1_lines_stated_as_a_scale_from_an_origin_in_pixels(tmp_path):
    old = (
        "<Calibration><CalibrationLine><Origin>320;410</Origin><Scale>0.25</Scale>"
        '</CalibrationLine><Unit Abbreviation="cm">Centimeters</Unit></Calibration>'
    )
    path = write(tmp_path, "scale.kva", old)
    tracks, got = read_points(path)
    px = file_pixels(path)
    want = np.stack([(px[:, 0] - 320) * 0.25, (410 - px[:, 1]) * 0.25], axis=1) * 0.01
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_a_vertical_axis_line_is_rebuilt_on_the_segment_kinovea_wrote(tmp_path):
    # the writer saves the square's bottom edge D -> C, whatever the axis
    flat = read_points(write(tmp_path, "h.kva", line_block()))[1]
    vertical = read_points(write(tmp_path, "v.kva", line_block(axis="LineVertical")))[1]
    np.testing.assert_array_equal(flat, vertical)


# ----- a plane -----------------------------------------------------------------------------


def square_to_quad(quad: np.ndarray) -> np.ndarray:
    """Heckbert's closed-form projective map of the unit square onto quad (4, 2), as 3x3."""
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = quad
    sx, sy = x0 - x1 + x2 - x3, y0 - y1 + y2 - y3
    dx1, dx2, dy1, dy2 = x1 - x2, x3 - x2, y1 - y2, y3 - y2
    den = dx1 * dy2 - dx2 * dy1
    g, h = (sx * dy2 - dx2 * sy) / den, (dx1 * sy - sx * dy1) / den
    return np.array([[x1 - x0 + g * x1, x3 - x0 + h * x3, x0],
                     [y1 - y0 + g * y1, y3 - y0 + h * y3, y0], [g, h, 1.0]])  # fmt: skip


@pytest.mark.parametrize("origin, offset", [("0;300", "0;0"), ("120;95", "-20;5")])
def test_a_plane_calibration_maps_through_the_grids_homography(tmp_path, origin, offset):
    path = write(tmp_path, "plane.kva", plane_block(origin=origin, offset=offset))
    tracks, got = read_points(path)
    assert tracks.units == "m" and tracks.y_down is False
    plane = calibration_element(path)
    w, h = pair(plane.findtext("Size"))
    quad = np.array([pair(plane.findtext(f"Quadrilateral/{c}")) for c in "ABCD"])
    o, off = pair(plane.findtext("Origin")), pair(plane.findtext("Offset"))
    to_image = square_to_quad(quad) @ np.diag([1 / w, 1 / h, 1])  # grid (cm, y down) -> pixels
    p = np.c_[file_pixels(path), np.ones(len(got))] @ np.linalg.inv(to_image).T
    g = p[:, :2] / p[:, 2:]
    want = np.stack([g[:, 0] - o[0] + off[0], o[1] - g[:, 1] + off[1]], axis=1) * 0.01
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)
    # and by projective geometry alone: corners to the rectangle, diagonals' crossing to its centre
    cal = read_calibration(ET.parse(path).getroot(), str(path))
    grid = np.array([[0, 0], [w, 0], [w, h], [0, h]])  # A, B, C, D on the rectangle
    corner_world = np.stack([grid[:, 0] - o[0], o[1] - grid[:, 1]], axis=1) + off
    np.testing.assert_allclose(cal.to_metres(quad), corner_world * 0.01, atol=1e-12)
    (a, b, c, d) = quad
    t = np.linalg.solve(np.c_[c - a, b - d], b - a)[0]
    centre = cal.to_metres(a + t * (c - a))
    np.testing.assert_allclose(centre, (np.array([w / 2 - o[0], o[1] - h / 2]) + off) * 0.01,
                               atol=1e-12)  # fmt: skip
    assert cal.metres_per_pixel is None


# ----- uncalibrated, and what is refused ---------------------------------------------------


def test_the_real_0_9_file_calibrates_nothing_and_is_pixels(tmp_path):
    # <Unit>Pixels</Unit>, Kinovea's default: nothing to apply
    assert read_calibration(ET.parse(DOCS).getroot(), str(DOCS)) is None
    text = DOCS.read_text(encoding="utf-8-sig")
    block = text[text.index("<Calibration>") : text.index("</Calibration>") + 14]
    tracks = read_tracks(write(tmp_path, "pixels.kva", block), fps=FPS)
    assert tracks.units == "pixel" and tracks.y_down is True
    # the same file calibrated in centimetres, its lens correction kept: refused, named
    lens = write(tmp_path, "lens.kva", block.replace(">Pixels<", ">Centimeters<"))
    with pytest.raises(TrialFormatError, match=r"lens\.kva: this \.kva is calibrated "
                       r"\(<Calibration> holds <CalibrationLine>\) but it also corrects lens "
                       r"distortion \(<CameraCalibration>/<K1> is -0\.228\).*export the "
                       "trajectories to CSV"):  # fmt: skip
        read_tracks(lens, fps=FPS)


@pytest.mark.parametrize("block, words", [
    (line_block(unit="Furlongs"), r"its <Unit> 'Furlongs' is none of Kinovea's \(Millimeters, "
     r"Centimeters, Meters, Inches, Feet, Yards, Percentage, Pixels\)"),
    (line_block(unit="Percentage"), r"its <Unit> is 'Percentage', a unit of Kinovea's own with "
     "no length in metres"),
    (plane_block(quad=None), r"holds <CalibrationPlane>\) but it has no <Quadrilateral> \(the "
     r"grid's corners in the image\); calibrate the perspective grid again"),
    (plane_block(quad={**QUAD, "C": "400;300"}), r"<Quadrilateral> is not a convex"),
    (plane_block(size="400;0"), r"its <Size> is 400;0"),
    (line_block(b="300;400"), r"its line is 180 long over 0 pixels"),
    (line_block(axis="Diagonal"), r"its <Axis> 'Diagonal' is none of LineHorizontal"),
    (line_block(a="300"), r"<CalibrationLine>/<Segment/A> is '300', not 'x;y'"),
])  # fmt: skip
def test_a_calibration_that_cannot_be_applied_is_refused_naming_file_and_element(
    tmp_path, block, words
):
    path = write(tmp_path, "bad.kva", block)
    with pytest.raises(TrialFormatError, match=r"bad\.kva: this \.kva is calibrated.*" + words):
        read_tracks(path, fps=FPS)


def test_a_tracked_calibration_line_is_refused(tmp_path):
    tracked = ('<Trackability><TrackableDrawing id="5f1c1f0e-1d1a-4d8e-9a33-0d7c41b0c0de" '
               'name="Line 1"><TrackablePoint key="a"><TrackId>9d0f</TrackId>'
               "<ReferenceTimestamp>0</ReferenceTimestamp><ReferenceValue>300;400"
               "</ReferenceValue></TrackablePoint></TrackableDrawing></Trackability>")  # fmt: skip
    text = pixel_kva().replace("</KinoveaVideoAnalysis>", tracked + "</KinoveaVideoAnalysis>")
    path = write(tmp_path, "moving.kva", line_block(), text)
    with pytest.raises(TrialFormatError, match=r"moving\.kva: .*its calibration moves: "
                       r"<Trackability> tracks 'Line 1'"):  # fmt: skip
        read_tracks(path, fps=FPS)
