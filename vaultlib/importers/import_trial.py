"""Import a digitizing tool's export as a :class:`vaultlib.film.Trial` (the public format).

``import_trial(path, ...)`` reads a Kinovea, Tracker, DLTdv or DeepLabCut export
(:mod:`vaultlib.importers.formats`), maps the tool's point names to the six joints, converts to
metres with the units, scale and origin given (:func:`vaultlib.film.units.to_metres`), reports
gaps (or fills them when asked), takes the events given or suggests them
(:func:`vaultlib.importers.events.suggest_events`), and runs the same checks as
:func:`vaultlib.film.load_trial`. Nothing is guessed: a file that does not state its units needs
``units=``, pixels need ``scale=``, a joint that no point name matches needs ``mapping=``. Write
the result with :func:`vaultlib.film.save_trial`.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from vaultlib import film
from vaultlib.film import checks, plausibility
from vaultlib.film.checks import EVENT_NAMES, FORMAT, FROM_FILM, UNITS, TrialFormatError
from vaultlib.film.csv_table import interpolate_gaps
from vaultlib.film.units import to_metres
from vaultlib.importers import deeplabcut, grid, kinovea, registry
from vaultlib.importers import events as events_mod
from vaultlib.importers import formats as fmt
from vaultlib.importers.mapping import resolve_mapping, suggest_mapping
from vaultlib.importers.unit_names import canonical_units
from vaultlib.segments import JOINT_NAMES, body_model

__all__ = ["import_trial", "suggest_mapping", "scale_from_length", "read_tracks", "FORMATS"]
FORMATS = fmt.FORMATS + registry.FORMATS


def scale_from_length(p1, p2, length_m: float) -> float:
    """Metres per pixel from two image points a known distance apart (e.g. a calibration rod).

    Parameters
    ----------
    p1, p2 : array_like, shape (2,)
        The two points (pixels), in the plane of the vault.
    length_m : float
        Their real distance (m).

    Examples
    --------
    >>> scale_from_length((100, 500), (100, 250), 1.0)
    0.004
    """
    d = float(np.hypot(*(np.asarray(p2, float) - np.asarray(p1, float))))
    if not np.isfinite(d) or d <= 0:
        raise ValueError(f"scale_from_length: the two points must differ, got {p1} and {p2}")
    if not length_m > 0:
        raise ValueError(f"scale_from_length: length_m must be positive, got {length_m!r}")
    return float(length_m) / d


def _detect(path) -> str:
    """The format of ``path`` (:data:`FORMATS`), or an error naming every format read."""
    return registry.detect(path) or fmt.detect(path, formats=FORMATS)


def read_tracks(path, *, format: str = "auto", **options) -> fmt.Tracks:
    """The raw point trajectories of an export (:class:`vaultlib.importers.formats.Tracks`)."""
    tool = _detect(path) if format == "auto" else format
    if tool not in FORMATS:
        raise ValueError(f"format must be 'auto' or one of {FORMATS}, got {format!r}")
    readers = {
        "kinovea": (kinovea.read_kinovea, ("time_unit", "fps")),
        "tracker": (fmt.read_tracker, ()),
        "dltdv": (fmt.read_dltdv, ("camera",)),
        "deeplabcut": (deeplabcut.read_deeplabcut, ("likelihood",)),
        **registry.READERS,
    }
    reader, keys = readers[tool]
    if options.get("plane") is not None and "plane" not in keys:
        raise ValueError(f"plane= is for 3-D files (trc, c3d); {path} is a {tool} export")
    return reader(path, **{k: options[k] for k in keys if options.get(k) is not None})


def import_trial(
    path,
    *,
    format: str = "auto",
    mapping: dict | None = None,
    fps: float | None = None,
    units: str | None = None,
    scale: float | None = None,
    origin=None,
    y_down: bool | None = None,
    events=None,
    fill_gaps: int | None = None,
    mass: float | None = None,
    lengths="from film",
    horse: dict | None = None,
    name: str | None = None,
    time_unit: str | None = None,
    likelihood: float = fmt.DLC_PCUTOFF,
    camera: int = 1,
    min_phase_frames: int = 6,
    event_options: dict | None = None,
    joints: dict | None = None,
    plane: str | None = None,
    direction: str = "left-to-right",
    skip_checks=(),
) -> film.Trial:
    """Read a digitizing tool's export as a trial in SI units, refusing anything doubtful.

    Parameters
    ----------
    path : path-like
        The export file.
    format : str, keyword-only
        ``"auto"`` (from the file's first bytes) or one of :data:`FORMATS`: ``"kinovea"``,
        ``"tracker"``, ``"dltdv"``, ``"deeplabcut"``, ``"trc"``, ``"kinovea-xml"``,
        ``"deeplabcut-h5"``, ``"c3d"``.
    mapping : dict, keyword-only
        The tool's point names -> joint names (``{"Main": "wrist", ...}``), or joint -> point
        name; joints left out are suggested by :func:`suggest_mapping`.
    fps : float, keyword-only
        Frame rate (frames/s); required when the file has no time column (DLTdv, DeepLabCut,
        Kinovea text), else checked against it.
    units : {"m", "cm", "mm", "pixel"}, keyword-only
        Unit of the coordinates, required when the file does not state it.
    scale : float, keyword-only
        Metres per pixel (see :func:`scale_from_length`), required for pixels.
    origin : (float, float), keyword-only
        A point on the floor below the run-up axis, in the file's units; default (0, 0).
    y_down : bool, keyword-only
        True for image coordinates whose y grows downwards. Default: what the format says
        (DeepLabCut: True; Kinovea, Tracker: False); required for DLTdv.
    events : dict or sequence of 3 ints, keyword-only
        Frame numbers of hand contact, take-off, landing; None: suggested from the kinematics.
    fill_gaps : int, keyword-only
        Fill gaps of up to this many frames by a cubic spline (recorded in
        ``meta["gaps_filled"]``); default None: any gap is an error listing them all.
    mass : float, keyword-only
        The gymnast's mass (kg); needed to assess or save the trial.
    lengths : "from film" or sequence of 5 floats, keyword-only
        Segment lengths (m).
    horse : dict, keyword-only
        ``{"height_m": .., "end_x_m": ..}`` in the converted axes (m); needed to save.
    name : str, keyword-only
        Trial name; default the file name without extension.
    time_unit, likelihood, camera : keyword-only
        Kinovea time column unit (``"s"``, ``"ms"``, ``"frames"``; default from the header or
        the step), DeepLabCut likelihood threshold, DLTdv camera number.
    min_phase_frames : int, keyword-only
        As in :func:`vaultlib.film.load_trial`.
    event_options : dict, keyword-only
        Options for :func:`vaultlib.importers.events.suggest_events` (``cutoff``,
        ``speed_threshold``...).
    joints : dict, keyword-only
        Deprecated alias of ``mapping`` (a DeprecationWarning; removed in the next release).
        Giving both is a TypeError.
    plane : str, keyword-only
        For 3-D files (TRC, C3D): the file's forward axis then its up axis, each optionally
        preceded by ``-``, e.g. ``"XY"`` (OpenSim) or ``"-ZY"``
        (:func:`vaultlib.importers.trc.parse_plane`); required for them, refused for others.
    direction : {"left-to-right", "right-to-left"}, keyword-only
        Which way the gymnast runs along the file's x axis; ``"right-to-left"`` (filmed from
        the other side) mirrors x (:func:`vaultlib.film.units.to_metres`), recorded in
        ``meta["converted_from"]``. A film moving towards -x is refused without it.
    skip_checks : sequence of str, keyword-only
        Plausibility checks to override because you know better than the film, from
        :data:`vaultlib.film.plausibility.SKIP_CHECKS` (``"gravity"``, ``"segment_lengths"``,
        ``"floor"``, ``"mass"``; command line: ``--skip-check NAME``): skipped here, recorded
        as the trial's ``meta["skip_checks"]`` and so skipped by :func:`vaultlib.film.save_trial`
        and :func:`vaultlib.film.load_trial` too.

    Returns
    -------
    Trial
        As :func:`vaultlib.film.load_trial` returns it; ``meta["import"]`` records the tool,
        the file, the mapping (under ``"joints"``: joint -> point name) and how the events
        were found.

    Raises
    ------
    TrialFormatError
        For anything wrong in the file (a missing file is its subclass TrialFileNotFoundError,
        also a FileNotFoundError), with a message naming the file, the line, row or frame, and
        what to pass or fix. Every reader checks the file's size, its rows and its frame span
        (:mod:`vaultlib.film.limits`) before allocating, and the trial must pass the loader's
        physical checks (:mod:`vaultlib.film.plausibility`).
    ValueError
        For an option that cannot be right whatever the file (a bad ``units``, ``events``...).
    """
    if joints is not None:
        if mapping is not None:
            raise TypeError("import_trial: pass mapping= only (joints= is its deprecated alias)")
        warnings.warn(
            "import_trial(joints=...) is deprecated and will be removed in the next release: "
            "pass the same dict as mapping=",
            DeprecationWarning,
            stacklevel=2,
        )
        mapping = joints
    path = Path(path)
    skip = _skip_checks(skip_checks)
    tracks = read_tracks(path, format=format, time_unit=time_unit, fps=fps,
                         likelihood=likelihood, camera=camera, plane=plane)  # fmt: skip
    source = tracks.source
    mapping = resolve_mapping(tracks.names, mapping, source)
    mass, lengths, horse = _subject(mass, lengths, horse, source, skip)
    if fps is None and tracks.rate is not None:
        fps = tracks.rate  # the rate the file declares (and its reader checked), as written
    if fps is None:
        if tracks.time is None or len(tracks.time) < 2:
            raise TrialFormatError(
                f"{source}: the file has no time column: pass fps= (frames/s; command line: --fps)"
            )
        step = float(np.median(np.diff(tracks.time)))
        if not np.isfinite(step) or step <= 0:
            raise TrialFormatError(
                f"{source}: the time column does not increase (median step {step:g} s): pass "
                "fps= (frames/s; command line: --fps) or fix the time column"
            )
        fps = 1.0 / step
        fps = round(fps) if abs(fps - round(fps)) < 1e-3 * fps else fps
    fps = events_mod.check_frame_rate(fps, source=source)
    units = _units(canonical_units(units), tracks, source)
    if units == "pixel":
        if scale is None:
            raise TrialFormatError(
                f"{source}: coordinates in pixels need scale= (m per pixel), e.g. from "
                "scale_from_length(p1, p2, length_m) on a calibration rod or the horse "
                "(command line: --scale or --scale-from X1,Y1,X2,Y2,METRES)"
            )
        checks.check_positive_number(scale, source=source, key="scale", unit="m/pixel")
    elif scale is not None:
        raise ValueError(f"scale is for pixel coordinates only; units is {units!r}")
    if y_down is None:
        y_down = tracks.y_down if tracks.y_down is not None else _default_y_down(tracks, source)
    origin = np.zeros(2) if origin is None else np.asarray(origin, dtype=float).reshape(2)
    if not np.isfinite(origin).all():
        raise ValueError(f"origin must be two finite numbers, got {origin.tolist()}")
    index = [tracks.names.index(mapping[j]) for j in JOINT_NAMES]
    frames, xy = grid.regular(tracks, grid.frame_numbers(tracks, fps), tracks.xy[:, index])
    time = frames / fps
    raw = xy.reshape(len(frames), 12)
    report = grid.gap_report(xy, frames, mapping, tracks)
    if report and fill_gaps is None:
        raise TrialFormatError(
            f"{source}: points missing (not digitized, low likelihood or missing frames):\n  "
            + "\n  ".join(report)
            + "\nNothing is guessed: digitize them, or pass fill_gaps=N (command line: "
            "--fill-gaps N) to interpolate gaps of up to N frames"
        )
    gaps = []
    if report:
        raw, gaps = interpolate_gaps(raw, frames, time, fill_gaps, source=source, first_line=None)
    joints_m = to_metres(raw, units, scale=scale, origin=origin, y_down=y_down,
                         direction=direction)  # fmt: skip
    checks.check_magnitude(joints_m, frames, source=source, units=units)
    checks.check_segments(joints_m, frames, source=source)
    film_lengths = checks.joint_distances(joints_m).mean(axis=0)
    body = body_model(mass or 1.0, film_lengths)
    plausibility.check_direction(joints_m, film_lengths, 0, len(frames) - 1, source=source,
                                 frames=frames, direction=direction)  # fmt: skip
    how = "given"
    if events is None:
        try:
            found = events_mod.suggest_events(time, joints_m, fps=fps, body=body,
                                              **(event_options or {}))  # fmt: skip
        except ValueError as err:  # what was looked for and not found
            raise TrialFormatError(f"{source}: {err}") from None
        event_frames = {k: int(frames[found[k]]) for k in EVENT_NAMES}
        how = "suggested"
    else:
        if not isinstance(events, dict):
            events = list(events)
            if len(events) != 3:
                raise ValueError(f"events must be 3 frame numbers {EVENT_NAMES}, got {events!r}")
            events = dict(zip(EVENT_NAMES, events, strict=True))
        event_frames = {k: (int(v) if isinstance(v, int | np.integer) else v)
                        for k, v in events.items()}  # fmt: skip
    rows = checks.check_events(event_frames, frames, source=source,
                               min_phase_frames=min_phase_frames)  # fmt: skip
    motion_lengths = film_lengths if lengths == FROM_FILM else np.asarray(lengths, dtype=float)
    plausibility.check_motion(joints_m, rows, fps=fps, lengths=motion_lengths, frames=frames,
                              source=source, horse=horse, direction=direction,
                              y_down=y_down, skip=skip)  # fmt: skip
    meta = {
        "format": FORMAT,
        "name": name or path.stem,
        "synthetic": False,
        "description": f"imported from a {tracks.tool} export ({path.name})",
        "fps": float(fps),
        "units": "m",
        "scale_m_per_unit": None,
        "origin": [0.0, 0.0],
        "y_down": False,
        "segment_lengths_m": lengths,
        "events": event_frames,
        "truth": False,
        "converted_from": {
            "units": units,
            "scale_m_per_unit": scale,
            "origin": origin.tolist(),
            "y_down": bool(y_down),
        }
        | ({"direction": direction} if direction != "left-to-right" else {}),  # fmt: skip
        "import": {"tool": tracks.tool, "file": str(path), "joints": mapping, "events": how}
        | ({"skipped": list(tracks.notes)} if tracks.notes else {}),
    }
    if mass is not None:
        meta["subject_mass_kg"] = float(mass)
    if horse is not None:
        meta["horse"] = horse
    if fill_gaps is not None:
        meta["gaps_filled"] = gaps
    if skip:
        meta["skip_checks"] = list(skip)
    return film.Trial(meta["name"], time, joints_m, frames, rows, float(fps), meta)


def _skip_checks(names) -> tuple[str, ...]:
    """The plausibility checks named to be skipped, each one of ``SKIP_CHECKS``, in order."""
    if isinstance(names, str):
        raise ValueError(f"skip_checks must be a list of check names, e.g. [{names!r}]")
    skip = []
    for name in names:
        if name not in plausibility.SKIP_CHECKS:
            raise ValueError(
                f"skip_checks names {name!r}{checks.closest(str(name), plausibility.SKIP_CHECKS)},"
                f" not one of the checks that can be skipped, {plausibility.SKIP_CHECKS}"
            )
        if name not in skip:
            skip.append(name)
    return tuple(skip)


def _subject(mass, lengths, horse, source: str, skip=()):
    """The mass (kg), lengths and horse given, checked as the loader checks the metadata."""
    if mass is not None:
        mass = checks.check_positive_number(mass, source=source, key="mass", unit="kg")
    if not (isinstance(lengths, str) and lengths == FROM_FILM):
        lengths = list(lengths)
        if len(lengths) != 5:
            raise ValueError(f"lengths must be 5 segment lengths (m) or {FROM_FILM!r}")
        lengths = [checks.check_positive_number(v, source=source, key=f"lengths[{i}]", unit="m")
                   for i, v in enumerate(lengths)]  # fmt: skip
    if horse is not None:
        horse = dict(horse)
        if set(horse) != {"height_m", "end_x_m"} or not all(map(checks.is_number, horse.values())):
            raise ValueError(f"horse must be {{'height_m': .., 'end_x_m': ..}} (m), got {horse!r}")
        horse = {k: float(v) for k, v in horse.items()}
    meta = {"subject_mass_kg": mass, "segment_lengths_m": lengths, "horse": horse,
            "skip_checks": list(skip)}  # fmt: skip
    plausibility.check_meta_ranges(meta, source=source)
    return mass, lengths, horse


def _units(units, tracks: fmt.Tracks, source: str) -> str:
    if units is not None and units not in UNITS:
        raise ValueError(f"units must be one of {tuple(UNITS)}, got {units!r}")
    if units is not None and tracks.units is not None and units != tracks.units:
        raise TrialFormatError(
            f"{source}: the file gives coordinates in {tracks.units!r} but units={units!r} was "
            "passed; leave units out or fix the export"
        )
    units = units or tracks.units
    if units is None:
        raise TrialFormatError(
            f"{source}: the {tracks.tool} export does not say in which unit its coordinates "
            "are: pass units='m', 'cm', 'mm' or 'pixel' with scale= (command line: --units, "
            "--scale); nothing is guessed"
        )
    return units


def _default_y_down(tracks: fmt.Tracks, source: str) -> bool:
    if tracks.tool == "dltdv":
        raise TrialFormatError(
            f"{source}: DLTdv versions differ on the image origin: pass y_down=True if y grows "
            "downwards (origin top-left, DLTdv8) or y_down=False (origin bottom-left, DLTdv5)"
        )
    return False  # Kinovea and Tracker coordinate systems have y up
