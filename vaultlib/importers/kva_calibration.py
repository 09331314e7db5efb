"""Kinovea's calibration of a ``.kva`` (``<Calibration>``): image pixels to metres.

Learnt from Kinovea's source (github.com/Kinovea/Kinovea, GPL-2.0, read at commit
``8805906b5f74c19f338903582c3f06def7eae135``; nothing of it is copied here):

* ``Kinovea.ScreenManager/Measurement/Calibration/CalibrationHelper.cs``: ``WriteXml`` /
  ``ReadXml`` (the ``<Calibration>`` element: ``<CalibrationLine>`` or ``<CalibrationPlane>``,
  ``<CalibrationDrawingId>``, ``<Unit Abbreviation="cm">Centimeters</Unit>``,
  ``<CameraCalibration>``), ``GetPointAtTime`` (how a track's point becomes a calibrated one:
  undistorted, then through the calibrator, with a tracked calibration or coordinate system
  taking its place frame by frame);
* ``Kinovea.ScreenManager/Measurement/Calibration/CalibratorPlane.cs``: both calibrations are
  one homography from a rectangle of ``Size`` (user units; a line of ``Length`` L is an L x L
  square) to its quadrilateral in the image; ``WritePlaneXml`` / ``ReadPlaneXml`` (``Size``
  ``w;h``, ``Quadrilateral`` ``A``..``D`` clockwise from top left, ``Origin``, ``Offset``),
  ``WriteLineXml`` / ``ReadLineXml`` (``Length``, ``Segment`` ``A``/``B``, ``Origin``,
  ``Offset``, ``Axis``; and the older ``Scale``, user units a pixel, with ``Origin`` then in
  image pixels), ``MakeQuad`` (the square standing on the segment), ``Transform`` and
  ``GridToWorldWithOffset`` (grid units, y down, to user units: ``x - origin.x + offset.x``,
  ``origin.y - y + offset.y``, y up);
* ``Kinovea.ScreenManager/Measurement/Geometry/ProjectiveMapper.cs`` and ``QuadrilateralF.cs``
  (the rectangle's corners (0, 0), (w, 0), (w, h), (0, h) mapped onto A, B, C, D);
* ``Kinovea.Services/Types/Units/LengthUnit.cs`` (Millimeters, Centimeters, Meters, Inches,
  Feet, Yards, Percentage, Pixels) and ``Kinovea.ScreenManager/Measurement/Calibration/
  UnitHelper.cs`` (their metres; Percentage and Pixels have none);
* ``Kinovea.ScreenManager/Measurement/LensDistortion/DistortionSerializer.cs`` (``K1``..``K3``,
  ``P1``, ``P2`` of ``<CameraCalibration>``) and ``Kinovea.ScreenManager/Metadata/
  Serialization/MetadataSerializer.cs`` (``<Calibration>`` is written in every file, in pixels
  when uncalibrated), ``Kinovea.Services/XmlHelper.cs`` (points and sizes written ``x;y``);
* ``Kinovea.ScreenManager/Tracking/Tracking/DrawingTrack.cs`` (``TrackPointsToXml``,
  ``CollectMeasuredData``: track points are image pixels, ``Kinovea.Services/Types/
  TimedPoint.cs``, calibrated only when exported), ``Kinovea.ScreenManager/Metadata/
  Metadata.cs`` (``GetCalibrationOrigin``, ``HasTrackingData``) and ``Kinovea.ScreenManager/
  Tracking/Trackability/DrawingTracker.cs`` (a tracked drawing's ``TrackablePoint/TrackId``);
* the line calibration of older releases, ``CalibrationLine.cs`` at tags ``0.9.1`` and
  ``0.9.2`` (``Origin`` in pixels with ``Scale``; then a ``Length`` over a ``Segment``).

The homography is solved here from the four corners with numpy. Kinovea computes in single
precision (``PointF``): its displayed values agree with these to about 1e-7 relative. A
segment is always written as the square's bottom edge D -> C (the +x axis), whatever its
``Axis``: the square is rebuilt on it, as it was when the file was saved.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vaultlib.film.checks import UNITS, TrialFormatError
from vaultlib.importers.formats import number

__all__ = ["KvaCalibration", "read_calibration", "METRES_PER_UNIT"]

METRES_PER_UNIT = {
    "Millimeters": UNITS["mm"], "Centimeters": UNITS["cm"], "Meters": UNITS["m"],
    "Inches": 0.0254, "Feet": 0.3048, "Yards": 0.9144,
}  # fmt: skip
NO_LENGTH = ("Percentage", "Pixels")  # Kinovea's other LengthUnit names
AXES = ("LineHorizontal", "LineVertical", "ImageAxes")
CSV = "or export the trajectories to CSV from Kinovea and import that"


@dataclass(frozen=True)
class KvaCalibration:
    """A .kva's calibration: image pixels (y down) to metres (Kinovea's axes, y up).

    Attributes
    ----------
    kind : str
        ``"CalibrationLine"`` or ``"CalibrationPlane"``.
    unit : str
        Kinovea's length unit (``"Centimeters"``...).
    metres_per_unit : float
        Metres in one of ``unit``.
    grid_to_image : ndarray, shape (3, 3)
        Homography from the calibration rectangle (user units, y down, (0, 0) at corner A) to
        image pixels.
    origin, offset : ndarray, shape (2,)
        The coordinate system's origin on the rectangle and the offset added (user units).
    metres_per_pixel : float or None
        A line's scale (``Length`` over its length in pixels, in metres); None for a plane.
    """

    kind: str
    unit: str
    metres_per_unit: float
    grid_to_image: np.ndarray
    origin: np.ndarray
    offset: np.ndarray
    metres_per_pixel: float | None

    def to_metres(self, xy: np.ndarray) -> np.ndarray:
        """Image points (..., 2), pixels, y down -> calibrated points (..., 2), metres, y up."""
        xy = np.asarray(xy, dtype=float)
        h = np.linalg.inv(self.grid_to_image)
        w = xy @ h[:2, :2].T + h[:2, 2]
        g = w / (xy @ h[2, :2] + h[2, 2])[..., None]
        user = np.stack([g[..., 0] - self.origin[0], self.origin[1] - g[..., 1]], axis=-1)
        return (user + self.offset) * self.metres_per_unit

    def describe(self) -> str:
        """One sentence for the import's notes."""
        what = "a line" if self.kind == "CalibrationLine" else "a perspective plane"
        scale = (f", {self.metres_per_pixel:.6g} m a pixel" if self.metres_per_pixel is not None
                 else "")  # fmt: skip
        return (f"calibrated by {what} in {self.unit}{scale}: points converted to metres, "
                "y up, from Kinovea's origin")  # fmt: skip


def homography(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The 3x3 projective map (last entry 1) taking the 4 points ``src`` (4, 2) to ``dst``."""
    a = np.zeros((8, 8))
    b = np.asarray(dst, dtype=float).reshape(8)
    for k, ((x, y), (u, v)) in enumerate(zip(src, dst, strict=True)):
        a[2 * k] = [x, y, 1, 0, 0, 0, -u * x, -u * y]
        a[2 * k + 1] = [0, 0, 0, x, y, 1, -v * x, -v * y]
    return np.append(np.linalg.solve(a, b), 1.0).reshape(3, 3)


def square_on(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Corners A, B, C, D (4, 2) of the image square whose bottom edge D -> C is the segment."""
    d, c = start, end
    up = np.array([c[1] - d[1], d[0] - c[0]])  # the edge turned a quarter towards image top
    return np.array([d + up, c + up, c, d])


def convex(quad: np.ndarray) -> bool:
    """True when the corners (4, 2) make a convex quadrilateral (Kinovea's ``IsConvex``)."""
    edges = np.roll(quad, -1, axis=0) - quad
    after = np.roll(edges, -1, axis=0)
    turns = edges[:, 0] * after[:, 1] - edges[:, 1] * after[:, 0]
    return bool((turns > 0).all() or (turns < 0).all())


class _Reader:
    """The numbers of one calibration element, each error naming the file and the element."""

    def __init__(self, element, source: str):
        self.element, self.source, self.kind = element, source, element.tag

    def fail(self, problem: str, fix: str) -> TrialFormatError:
        return TrialFormatError(
            f"{self.source}: this .kva is calibrated (<Calibration> holds <{self.kind}>) but "
            f"{problem}; {fix}, {CSV}"
        )

    def pair(self, path: str, *, required: bool = True) -> np.ndarray | None:
        text = self.element.findtext(path)
        if text is None or not text.strip():
            if required:
                raise self.fail(f"it has no <{path}>", "calibrate again in Kinovea and save")
            return None
        cells = text.split(";")
        where = f"<{self.kind}>/<{path}>"
        if len(cells) != 2:
            raise self.fail(f"{where} is {text.strip()!r}, not 'x;y'", "save the file again")
        return np.array([number(c, source=self.source, where=where) for c in cells])


def read_calibration(root, source: str) -> KvaCalibration | None:
    """The calibration a .kva's ``<Calibration>`` states; None when it is absent or in pixels.

    Raises ``TrialFormatError`` naming the file and the element when the calibration cannot be
    applied: a unit with no length in metres (Percentage) or unknown, a segment or
    quadrilateral missing or degenerate, lens distortion, a tracked calibration object or
    coordinate system (the mapping then changes from frame to frame).
    """
    calibration = root.find("Calibration")
    if calibration is None:
        return None
    unit = (calibration.findtext("Unit") or "Pixels").strip()  # Kinovea's default: Pixels
    kinds = [e for e in calibration if e.tag in ("CalibrationLine", "CalibrationPlane")]
    if unit == "Pixels" or not kinds:
        return None
    reader = _Reader(kinds[0], source)
    if unit not in METRES_PER_UNIT:
        known = ", ".join(list(METRES_PER_UNIT) + list(NO_LENGTH))
        problem = (
            f"its <Unit> is {unit!r}, a unit of Kinovea's own with no length in metres"
            if unit in NO_LENGTH
            else f"its <Unit> {unit!r} is none of Kinovea's ({known})"
        )
        raise reader.fail(problem, "calibrate again in Kinovea in mm, cm, m, in, ft or yd")
    _refuse_distortion(calibration, reader)
    _refuse_tracked(root, calibration, reader)
    if reader.kind == "CalibrationPlane":
        quad, size, origin, per_pixel = _plane(reader)
    else:
        quad, size, origin, per_pixel = _line(reader)
    corners = np.array([[0, 0], [size[0], 0], size, [0, size[1]]], dtype=float)
    offset = reader.pair("Offset", required=False)
    return KvaCalibration(
        reader.kind, unit, METRES_PER_UNIT[unit], homography(corners, quad),
        origin if origin is not None else corners[3], np.zeros(2) if offset is None else offset,
        None if per_pixel is None else per_pixel * METRES_PER_UNIT[unit],
    )  # fmt: skip


def _plane(reader: _Reader):
    size = reader.pair("Size")
    if not (size > 0).all():
        raise reader.fail(f"its <Size> is {size[0]:g};{size[1]:g}", "give the grid its size")
    quad = reader.element.find("Quadrilateral")
    if quad is None:
        raise reader.fail("it has no <Quadrilateral> (the grid's corners in the image)",
                          "calibrate the perspective grid again in Kinovea and save")  # fmt: skip
    corners = np.array([reader.pair(f"Quadrilateral/{c}") for c in "ABCD"])
    if not convex(corners):
        raise reader.fail("its <Quadrilateral> is not a convex quadrilateral (Kinovea marks "
                          "such a calibration invalid)", "move the grid's corners")  # fmt: skip
    return corners, size, reader.pair("Origin", required=False), None


def _line(reader: _Reader):
    scale = reader.element.findtext("Scale")
    if scale is not None and scale.strip():  # Kinovea 0.8 / 0.9.1: units a pixel, origin in px
        per_pixel = number(scale, source=reader.source, where=f"<{reader.kind}>/<Scale>")
        if not per_pixel > 0:
            raise reader.fail(f"its <Scale> is {per_pixel:g}", "calibrate again in Kinovea")
        at = reader.pair("Origin", required=False)
        at = np.zeros(2) if at is None else at
        length = 100 * per_pixel  # a 100-pixel line from the origin, as Kinovea reads it
        return square_on(at, at + [100.0, 0.0]), np.array([length, length]), \
            np.array([0.0, length]), per_pixel  # fmt: skip
    length = reader.element.findtext("Length")
    if length is None or not length.strip():
        raise reader.fail("it has no <Length>", "calibrate again in Kinovea and save")
    length = number(length, source=reader.source, where=f"<{reader.kind}>/<Length>")
    a, b = reader.pair("Segment/A"), reader.pair("Segment/B")
    pixels = float(np.hypot(*(b - a)))
    if not length > 0 or pixels == 0:
        raise reader.fail(f"its line is {length:g} long over {pixels:g} pixels",
                          "draw the calibration line again")  # fmt: skip
    axis = (reader.element.findtext("Axis") or "LineHorizontal").strip()
    if axis not in AXES:
        raise reader.fail(f"its <Axis> {axis!r} is none of {', '.join(AXES)}",
                          "save the file again from Kinovea")  # fmt: skip
    return square_on(a, b), np.array([length, length]), reader.pair("Origin", required=False), \
        length / pixels  # fmt: skip


def _refuse_distortion(calibration, reader: _Reader) -> None:
    lens = calibration.find("CameraCalibration")
    if lens is None:
        return
    for tag in ("K1", "K2", "K3", "P1", "P2"):
        text = lens.findtext(tag)
        if text is not None and text.strip():
            value = number(text, source=reader.source, where=f"<CameraCalibration>/<{tag}>")
            if value != 0:
                raise reader.fail(
                    f"it also corrects lens distortion (<CameraCalibration>/<{tag}> is "
                    f"{value:g}), which is not applied here",
                    "remove the lens calibration in Kinovea if the lens is not distorting",
                )


def _refuse_tracked(root, calibration, reader: _Reader) -> None:
    ids = {(calibration.findtext("CalibrationDrawingId") or "").strip()}
    system = root.find("CoordinateSystem")
    if system is not None and system.get("id"):
        ids.add(system.get("id"))
    for drawing in root.findall("Trackability/TrackableDrawing"):
        tracked = [t for t in drawing.findall("TrackablePoint/TrackId") if (t.text or "").strip()]
        if drawing.get("id") in ids and tracked:
            name = drawing.get("name") or drawing.get("id")
            raise reader.fail(
                f"its calibration moves: <Trackability> tracks {name!r} (the calibration "
                "object or the coordinate system), so the mapping changes from frame to frame",
                "stop tracking it in Kinovea",
            )
