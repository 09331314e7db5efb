"""Kinovea's own annotation file (``.kva``, ``<KinoveaVideoAnalysis>``): its trajectories.

The layout was learnt from Kinovea's source (github.com/Kinovea/Kinovea, GPL-2.0: the writer
``Metadata/Serialization/MetadataSerializer.cs``, ``DrawingTrack.cs``, ``TimedPoint.cs``,
``CalibrationHelper.cs`` and the sample files ``Tools/XML/Schema/samples/*.kva``); nothing of it
is copied here. What is read:

* ``FormatVersion`` 2.0 (Kinovea 0.8.16 and later) or 2.1 (current); 1.x files are refused
  (Kinovea itself converts them when it opens them: save them again).
* ``AverageTimeStampsPerFrame``: the video's timestamps per frame, turning each point's
  timestamp into a frame number. The frame number is counted from ``TimeOrigin`` (2.1), else
  ``SelectionStart``, else ``FirstTimeStamp``: Kinovea's own time zero.
* ``CaptureFramerate`` (the real frame rate, e.g. 240 for a high-speed camera playing at 30),
  else ``VideoFramerate``: frames/s. Files of Kinovea 0.8 state neither: pass ``fps=``, which is
  then checked against the times Kinovea wrote beside each point (``UserTime``, hundredths).
* ``Tracks/Track``: ``MainLabel/@Text`` (the name), ``TimePosition`` (first timestamp), and
  ``TrackPointList/TrackPoint`` elements whose text is ``x;y;t`` (image pixels, y down, and a
  timestamp; a fourth field, a radius, is ignored). Kinovea 0.8 also wrote each point in its
  calibrated units (``UserXInvariant``, ``UserYInvariant``, y up, in ``@UserUnitLength`` of the
  list, ``px`` when uncalibrated): those are read when every point has them. Kinovea 0.8 counts
  the timestamps of a track from its ``TimePosition`` (the first point at 0; ``Track.cs``: "time
  was stored in relative value"): they are shifted by it, so that tracks started at different
  times share one frame axis, and a note says so. It writes the calibrated values from the
  coordinate origin the user set (``CalibrationHelp/CoordinatesOrigin``), or, when none is set
  (``-1;-1``), from each track's own first point: the second and later tracks are then moved
  onto the first track's origin (their first points' offset in pixels times ``PixelToUnit``).

A file of Kinovea 0.9 and later gives pixels only, and its ``<Calibration>`` (written in every
file, in ``Pixels`` when uncalibrated): a calibration by line or by perspective plane in a
length unit is applied as Kinovea applies it (:mod:`~vaultlib.importers.kva_calibration`), and
the points come out in metres, y up, from Kinovea's origin; an uncalibrated file gives image
pixels, y down. A calibration that cannot be applied (lens distortion, a tracked calibration
object or coordinate system, a unit with no length such as Percentage) is refused, naming what
to do. Key images, drawings and stopwatches are skipped and listed in :attr:`Tracks.notes`.
Parsing goes through :mod:`defusedxml`: entity declarations and external references are refused.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from vaultlib.film import limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.formats import Tracks, number
from vaultlib.importers.kinovea import _timecode
from vaultlib.importers.kva_calibration import read_calibration
from vaultlib.importers.unit_names import canonical_units

__all__ = ["read_kva", "is_kva"]

ROOT = "KinoveaVideoAnalysis"
WHAT = "a Kinovea annotation file (.kva)"


def is_kva(head: bytes) -> bool:
    """True when the first bytes of a file hold Kinovea's ``<KinoveaVideoAnalysis>`` root."""
    return f"<{ROOT}".encode() in head or f"<{ROOT}".encode("utf-16-le") in head


def _parse(path):
    """(root element, source) of a .kva, through defusedxml."""
    path = Path(path)
    source = str(path)
    raw = limits.read_bytes(path, what="Kinovea annotation file")
    try:
        import defusedxml
        import defusedxml.ElementTree as DET
    except ImportError:  # never fall back to an XML parser that expands entities
        raise ImportError(
            f"{source}: reading a .kva needs defusedxml: pip install defusedxml"
        ) from None
    try:
        root = DET.fromstring(raw)
    except defusedxml.DefusedXmlException as err:
        raise TrialFormatError(
            f"{source}: {WHAT} that declares entities or external references ({err}); they are "
            "never expanded: save the annotations again from Kinovea"
        ) from None
    except DET.ParseError as err:
        raise TrialFormatError(f"{source}: {WHAT}, but not well-formed XML ({err})") from None
    if root.tag != ROOT:
        raise TrialFormatError(
            f"{source}: expected {WHAT}, whose root element is <{ROOT}>; found <{root.tag}>"
        )
    return root, source


def _value(root, tag: str, source: str, *, required: bool = False) -> float | None:
    text = root.findtext(tag)
    if text is None or not text.strip():
        if required:
            raise TrialFormatError(
                f"{source}: {WHAT} without <{tag}>: it is needed to place the points on "
                "frames; save the file again from Kinovea"
            )
        return None
    return number(text, source=source, where=f"<{tag}>")


def _skipped(root) -> tuple[str, ...]:
    """One sentence a kind of content the trajectories do not use."""
    keyframes = root.findall("Keyframes/Keyframe")
    drawings = Counter(d.tag for k in keyframes for d in k.findall("Drawings/*"))
    notes = []
    if keyframes:
        notes.append(f"{len(keyframes)} key images skipped")
    if drawings:
        kinds = ", ".join(f"{n} {tag}" for tag, n in sorted(drawings.items()))
        notes.append(f"drawings on key images skipped (not trajectories): {kinds}")
    chronos = root.findall("Chronos/*")
    if chronos:
        notes.append(f"{len(chronos)} stopwatches skipped")
    return tuple(notes)


def _frame_rate(root, fps, source) -> float:
    stated = [(tag, _value(root, tag, source)) for tag in ("CaptureFramerate", "VideoFramerate")]
    stated = [(tag, v) for tag, v in stated if v is not None]
    if stated and not stated[0][1] > 0:
        raise TrialFormatError(f"{source}: <{stated[0][0]}> is {stated[0][1]:g}, not a frame rate")
    if fps is None:
        if not stated:
            raise TrialFormatError(
                f"{source}: this .kva (Kinovea 0.8) states no frame rate (no <CaptureFramerate> "
                "or <VideoFramerate>): pass fps= (frames/s; command line: --fps)"
            )
        return stated[0][1]
    if stated and abs(stated[0][1] - fps) > 1e-6 * fps:
        raise TrialFormatError(
            f"{source}: fps={fps:g} was passed but the file's <{stated[0][0]}> says "
            f"{stated[0][1]:g} frames/s; leave fps out or fix the file"
        )
    return float(fps)


def read_kva(path, *, fps: float | None = None) -> Tracks:
    """The trajectories of a Kinovea ``.kva`` file, placed on its frames.

    Parameters
    ----------
    path : str or Path
        The ``.kva`` file.
    fps : float, keyword-only
        Frames/s; needed when the file states none (Kinovea 0.8), refused when it differs
        from the file's.

    Returns
    -------
    Tracks
        One point a track, ``xy`` of shape (n frames, p tracks, 2) in the file's units, or in
        metres when Kinovea's calibration was applied (NaN where a track has no point),
        ``frames`` counted from Kinovea's time origin, ``time`` = frames / fps (s), and ``notes``
        listing what was skipped and the calibration applied.
    """
    root, source = _parse(path)
    version = (root.findtext("FormatVersion") or "").strip()
    if not version.startswith("2."):
        raise TrialFormatError(
            f"{source}: {WHAT} of FormatVersion {version or '(none)'!r}; versions 2.0 and 2.1 "
            "are read: open it in Kinovea and save it again, which converts it"
        )
    per_frame = _value(root, "AverageTimeStampsPerFrame", source, required=True)
    if not per_frame > 0:
        raise TrialFormatError(f"{source}: <AverageTimeStampsPerFrame> is {per_frame:g}")
    origin = next((v for tag in ("TimeOrigin", "SelectionStart", "FirstTimeStamp")
                   if (v := _value(root, tag, source)) is not None), 0.0)  # fmt: skip
    notes = list(_skipped(root))
    tracks = root.findall("Tracks/Track")
    if not tracks:
        found = "; ".join(notes) or "nothing else either"
        raise TrialFormatError(
            f"{source}: {WHAT} with no trajectory (no <Tracks>/<Track>); found: {found}. Track "
            "the points in Kinovea (right-click a point > Track path), then save the .kva again"
        )
    fps = _frame_rate(root, fps, source)
    read = [_track(t, k, per_frame, origin, fps, source, notes) for k, t in enumerate(tracks)]
    calibrated = {not r["y_down"] for r in read}  # Kinovea's calibrated values are y up
    if len(calibrated) > 1:
        raise TrialFormatError(f"{source}: some tracks give calibrated coordinates "
                               "(UserXInvariant) and others not; save the .kva again")  # fmt: skip
    calibration = read_calibration(root, source) if calibrated == {False} else None
    if calibrated == {True} and len(read) > 1:
        _common_origin(root, read, source, notes)
    units = {r["units"] for r in read}
    if len(units) > 1:
        raise TrialFormatError(f"{source}: tracks in different units {sorted(units)}")
    unit = units.pop() or "pixel"
    names = [r["name"] for r in read]
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise TrialFormatError(f"{source}: two tracks are named {dup!r}; rename one in Kinovea")
    first = min(int(r["frames"][0]) for r in read)
    last = max(int(r["frames"][-1]) for r in read)
    if last - first + 1 > limits.MAX_FRAMES:
        raise TrialFormatError(f"{source}: the tracks span {last - first + 1} frames, more than "
                               f"the {limits.MAX_FRAMES} a reader accepts")  # fmt: skip
    frames = np.arange(first, last + 1, dtype=np.int64)
    xy = np.full((len(frames), len(read), 2), np.nan)
    for p, r in enumerate(read):
        xy[r["frames"] - first, p] = r["xy"]
    y_down = not calibrated.pop()
    if calibration is not None:
        xy, unit, y_down = calibration.to_metres(xy), "m", False
        notes.append(calibration.describe())
    return Tracks(tuple(names), xy, frames, frames / fps, unit, y_down, "kinovea-kva", source,
                  notes=tuple(notes))  # fmt: skip


def _track(track, k, per_frame, origin, fps, source, notes) -> dict:
    """One track: name, frames (int, shape (m,)), xy (m, 2), units (None for raw pixels)."""
    name = (track.find("MainLabel").get("Text") if track.find("MainLabel") is not None
            else None) or f"track {k + 1}"  # fmt: skip
    where = f"track {name!r}"
    points = track.findall("TrackPointList/TrackPoint")
    if not points:
        raise TrialFormatError(f"{source}: {where} has no <TrackPoint>")
    limits.check_row_count(len(points), source=source)
    raw = np.empty((len(points), 3))
    user = np.full((len(points), 2), np.nan)
    with_user = 0
    for i, tp in enumerate(points):
        cells = (tp.text or "").split(";")
        at = f"{where}, point {i + 1}"
        if len(cells) < 3:
            raise TrialFormatError(
                f"{source}: {at}: expected 'x;y;timestamp', got {limits.quote(tp.text or '', 40)}"
            )
        raw[i] = [number(c, source=source, where=at) for c in cells[:3]]
        if tp.get("UserXInvariant") is not None and tp.get("UserYInvariant") is not None:
            user[i] = [number(tp.get(a), source=source, where=f"{at}, {a}")
                       for a in ("UserXInvariant", "UserYInvariant")]  # fmt: skip
            with_user += 1
    if np.isnan(raw).any():
        i = int(np.flatnonzero(np.isnan(raw).any(axis=1))[0])
        raise TrialFormatError(f"{source}: {where}, point {i + 1}: an empty x, y or timestamp")
    if 0 < with_user < len(points):
        i = int(np.flatnonzero(np.isnan(user).any(axis=1))[0])
        raise TrialFormatError(f"{source}: {where}, point {i + 1}: no UserXInvariant/"
                               "UserYInvariant while the other points have them")  # fmt: skip
    t = raw[:, 2]
    begin = number(track.findtext("TimePosition") or "", source=source, where=f"{where}, "
                   "<TimePosition>")  # fmt: skip
    if np.isfinite(begin) and begin > 0 and t[0] == 0:
        t = t + begin
        notes.append(f"{where}: timestamps counted from its start (Kinovea 0.8.15), shifted by "
                     f"its TimePosition {begin:g}")  # fmt: skip
    step = np.diff(t) / per_frame
    bad = np.flatnonzero((step < 0.5) | (np.abs(step - np.round(step)) > 0.05))
    if bad.size:
        i = int(bad[0]) + 1
        raise TrialFormatError(
            f"{source}: {where}, point {i + 1}: timestamp {t[i]:g} is {step[i - 1]:.3g} frames "
            f"after the point before ({per_frame:g} timestamps a frame); the points of a track "
            "must be on increasing, whole frames"
        )
    start = (t[0] - origin) / per_frame
    if abs(start - round(start)) > 0.25:
        raise TrialFormatError(
            f"{source}: {where}, point 1: timestamp {t[0]:g} is {start:.3f} frames from the time "
            f"origin {origin:g}, not a whole frame (AverageTimeStampsPerFrame {per_frame:g})"
        )
    frames = int(round(start)) + np.concatenate([[0], np.cumsum(np.round(step))]).astype(np.int64)
    if np.abs(frames).max() > limits.MAX_FRAME_NUMBER:
        raise TrialFormatError(f"{source}: {where}: frame numbers beyond "
                               f"+-{limits.MAX_FRAME_NUMBER:g}")  # fmt: skip
    units = None
    if with_user:
        unit_name = track.find("TrackPointList").get("UserUnitLength")
        if not unit_name:
            raise TrialFormatError(f"{source}: {where}: calibrated points but no "
                                   "TrackPointList/@UserUnitLength")  # fmt: skip
        units = canonical_units(unit_name, source=f"{source}: {where}")
        _check_user_times(points, frames, fps, source, where)
    return {"name": name, "frames": frames, "xy": user if with_user else raw[:, :2],
            "units": units, "y_down": not with_user, "first_px": raw[0, :2]}  # fmt: skip


def _common_origin(root, read: list[dict], source: str, notes: list) -> None:
    """Put the calibrated points of every track on the first track's origin, in place.

    Kinovea 0.8 writes a track's ``UserXInvariant``/``UserYInvariant`` from the coordinate
    origin the user set (``CalibrationHelp/CoordinatesOrigin``), and when none is set
    (``-1;-1``) from that track's own first point (``Track.cs``, ``TrackPointsToXml``): two
    tracks then have two origins. Each is moved by its first point's offset from the first
    track's, in pixels times ``CalibrationHelp/PixelToUnit``, y up."""
    cells = (root.findtext("CalibrationHelp/CoordinatesOrigin") or "").split(";")
    if len(cells) == 2:
        ox, oy = (number(c, source=source, where="<CoordinatesOrigin>") for c in cells)
        if ox >= 0 or oy >= 0:  # Kinovea's own test: one origin for all the tracks
            return
    scale = _value(root, "CalibrationHelp/PixelToUnit", source)
    if scale is None or not scale > 0:
        raise TrialFormatError(
            f"{source}: {len(read)} tracks, each written from its own first point (no "
            "<CoordinatesOrigin> set) and no <PixelToUnit> to place them on one origin; set the "
            "coordinate origin in Kinovea and save the .kva again"
        )
    first = read[0]["first_px"]
    for r in read[1:]:
        dx, dy = r["first_px"] - first
        r["xy"] = r["xy"] + np.array([dx, -dy]) * scale
    notes.append(
        f"tracks {', '.join(repr(r['name']) for r in read[1:])}: Kinovea wrote each track from "
        f"its own first point (no coordinate origin set); moved onto the origin of track "
        f"{read[0]['name']!r} (its first point)"
    )


def _check_user_times(points, frames, fps, source, where) -> None:
    """Kinovea 0.8's ``UserTime`` (hundredths) beside each point must agree with fps."""
    times = [tp.get("UserTime") for tp in points]
    if any(x is None for x in times):
        return
    user = np.array([_timecode(x, source=source, where=where) for x in times])
    span = (user - user[0]) - (frames - frames[0]) / fps
    off = np.flatnonzero(np.abs(span) > 0.01 + 1e-6 + 0.25 / fps)  # two roundings
    if off.size:
        i = int(off[0])
        raise TrialFormatError(
            f"{source}: {where}, point {i + 1}: Kinovea wrote the time {times[i]} but at "
            f"{fps:g} frames/s frame {frames[i]} is {(frames[i] - frames[0]) / fps:.3f} s after "
            "the first point: is fps right?"
        )
