"""Physical plausibility of a trial: does the film show a handspring vault in the book's axes?

The consistency checks of :mod:`vaultlib.film.checks` catch broken files; these catch files
that parse but would assess to nonsense: a film taken from the other side (the gymnast moving
towards -x: negative velocities and distances), a y axis pointing down (heights below the
floor), a "postflight" that is no free flight (a still pose, wrong events, a wrong scale), a
subject or horse of impossible size or place. They run in :func:`vaultlib.film.load_trial`,
:func:`vaultlib.film.save_trial` and :func:`vaultlib.importers.import_trial`. Each refusal is a
:class:`~vaultlib.film.checks.TrialFormatError` naming the file, the frame and what to set.

They also catch the plausible lies the film itself disproves: a frame rate or a scale a few
per cent off (the postflight's g, :data:`G_RTOL`), another gymnast's segment lengths (the
film's own joint distances, :func:`check_lengths`), a floor that is not at y = 0 (the feet at
landing, the hands on the horse's top) and a mass outside the gymnast range (a
:class:`PlausibilityWarning`, naming pounds when the number is a gymnast's mass in pounds).
Each can be overridden, when the user knows better, by naming it in the trial's optional
``"skip_checks"`` list (:data:`SKIP_CHECKS`).
"""

from __future__ import annotations

import warnings

import numpy as np

from vaultlib import kinematics
from vaultlib.constants import G
from vaultlib.film import checks
from vaultlib.film.checks import MAX_COORDINATE_M, TrialFormatError
from vaultlib.segments import JOINT_NAMES, SEGMENT_NAMES, body_model

# subject mass (kg): a child gymnast to a heavy adult
MASS_RANGE_KG = (15.0, 150.0)
# subject mass (kg) of a gymnast who vaults a horse or table: a junior of about ten years
# (gymnasts are light: ~25 kg at that age) to well above the heaviest elite men (~90 kg);
# outside, inside MASS_RANGE_KG, a PlausibilityWarning (140 kg is 63.5 kg typed in pounds)
GYMNAST_MASS_KG = (25.0, 110.0)
POUNDS_PER_KG = 2.20462
# one segment's length (m): a child's forearm + hand to an adult's trunk + head + neck
SEGMENT_LENGTH_RANGE_M = (0.05, 1.2)
# top of the horse above the floor (m): 1.35 m the men's horse and table, 1.25 m the women's
# table, lower for juniors
HORSE_HEIGHT_RANGE_M = (0.8, 2.0)
# wrist x at hand contact minus the horse's end_x_m (m): the hands are on the horse (1.6 m
# long) or at its end; the shipped trials have -0.33 to -0.19 m
HORSE_REACH_M = (-2.5, 0.5)
# |wrist y at hand contact - horse height| (m): the hands rest on its top, the wrist's centre
# 3-5 cm above the palm (shipped trials, the example and the test gymnast: -0.002 to +0.049 m),
# ~1 cm of digitizing noise, a hand still up to ~8 cm above the top in a contact frame of a
# 25 frames/s film; a floor (origin) 0.2 m off puts it outside
HORSE_TOP_TOLERANCE_M = 0.15
HORSE_TOP_SKIPPED_M = 0.5  # the tolerance when "floor" is in "skip_checks"
# forward travel (m) of the CM from the first frame to the landing: a vault covers several
# metres (the shipped trials 4.6 to 4.7 m), so less means a mirrored or a still film
MIN_TRAVEL_M = 0.5
# fitted postflight CM acceleration minus (0, -g), per axis (m/s^2), beyond its standard error
# times FLIGHT_SIGMAS: a free flight (the shipped trials are within 0.2 m/s^2; a real film's CM,
# from a five-segment model, wanders more); a y axis pointing down (+g), a still pose (0), a
# frame rate or scale off by a third or more are refused
FLIGHT_ACCEL_TOLERANCE = 0.5 * G
FLIGHT_SIGMAS = 3.0  # standard errors of the fitted acceleration added to the tolerance
# then the fitted g itself (a free flight's fall): |g_fit / G - 1| at most G_RTOL plus
# FLIGHT_SIGMAS standard errors. g_fit scales with the scale and the square of the frame rate,
# so a 10 % scale or a 5 % rate error (10 % in g) is refused. G_RTOL is what the five-segment
# model's CM may be off the body's; measured: the shipped trials -0.4, -0.2, +1.6 % (standard
# error 0.43-0.51 %), the test gymnast of tests/own_data_sets -0.4, -0.0 % (0.44, 0.52 %)
G_RTOL = 0.05
# rms distance (m) of the CM from its fitted parabola over the postflight: digitizing noise
# (~9 mm a point, shipped trials <= 0.01 m) passes, a phase with the hands on the horse does not
FLIGHT_RMS_M = 0.05
MIN_FIT_FRAMES = 5  # fewer postflight frames leave no residual to judge the fit: not checked
# how far (m) a joint may be below the floor (y = 0): digitizing noise and a roughly placed
# origin; a y axis pointing down or a wrong origin puts the body metres below
FLOOR_TOLERANCE_M = 0.3
# how far (m) the lowest joint may be below the floor in the landing frame: the feet are on the
# floor or on a mat on it, the ankle's centre ~5 cm above the sole; 5 cm covers the noise (the
# shipped trials' landing frames end the reconstruction's flight above the floor, 0.62-1.12 m)
LANDING_FLOOR_TOLERANCE_M = 0.05
# segment_lengths_m given vs the film's own (median joint distance over all frames): a
# PlausibilityWarning beyond max(rtol x film, atol), an error beyond the second pair. The
# shipped trials and the test gymnast are within 2.2 % (digitizing noise); a film's joint
# centres are placed within 1-3 cm of the measured landmarks, and a sagittal film foreshortens
# little; another gymnast's lengths differ by 5-15 %, a wrong scale by its error
SEGMENT_WARN_TOL = (0.05, 0.02)  # (relative, m)
SEGMENT_ERROR_TOL = (0.12, 0.04)  # (relative, m)
# the checks a trial's optional "skip_checks" list may name, when the user knows better
SKIP_CHECKS = ("gravity", "segment_lengths", "floor", "mass")

__all__ = [
    "MASS_RANGE_KG", "SEGMENT_LENGTH_RANGE_M", "HORSE_HEIGHT_RANGE_M", "HORSE_REACH_M",
    "HORSE_TOP_TOLERANCE_M", "MIN_TRAVEL_M", "FLIGHT_ACCEL_TOLERANCE", "FLIGHT_SIGMAS",
    "FLIGHT_RMS_M", "FLOOR_TOLERANCE_M", "GYMNAST_MASS_KG", "G_RTOL", "HORSE_TOP_SKIPPED_M",
    "LANDING_FLOOR_TOLERANCE_M", "SEGMENT_WARN_TOL", "SEGMENT_ERROR_TOL", "SKIP_CHECKS",
    "PlausibilityWarning", "check_meta_ranges", "check_motion", "check_direction",
    "check_lengths", "flight_fit",
]  # fmt: skip


class PlausibilityWarning(UserWarning):
    """A trial that loads but whose metadata the film or the gymnast range makes doubtful.

    ``source`` is the file (or trial) the message begins with, ``check`` the name that skips
    it (:data:`SKIP_CHECKS`): the command line prints a doubt once, however many times the
    trial is checked (``vaultbook import`` checks the export, then the trial it writes).
    """

    def __init__(self, message: str = "", *, source: str | None = None, check: str | None = None):
        super().__init__(message)
        self.source, self.check = source, check


def _skip_hint(name: str) -> str:
    return (
        f'if you know better, add "{name}" to the trial JSON\'s "skip_checks" list (import: '
        f"--skip-check {name})"
    )


_DIRECTION_HINT = (
    'set "direction": "right-to-left" in the metadata (importer: direction="right-to-left", '
    "command line: --direction right-to-left) to mirror x"
)
_Y_HINTS = {
    False: 'set "y_down": true (importer: y_down=True, command line: --y-down)',
    True: 'set "y_down": false (importer: y_down=False, command line: --y-up): the y of the '
    "file already points up",
}


def _in_range(value, bounds, *, source: str, key: str, unit: str, why: str) -> None:
    lo, hi = bounds
    if not lo <= float(value) <= hi:
        raise TrialFormatError(
            f"{source}: {key!r} = {float(value):g} {unit} is implausible (expected {lo:g} to "
            f"{hi:g} {unit}): {why}"
        )


def check_meta_ranges(meta: dict, *, source: str) -> None:
    """Mass, segment lengths and horse in plausible ranges (``meta`` already type-checked)."""
    if meta.get("subject_mass_kg") is not None:
        _in_range(meta["subject_mass_kg"], MASS_RANGE_KG, source=source, key="subject_mass_kg",
                  unit="kg", why="the gymnast's whole-body mass")  # fmt: skip
        if "mass" not in _skipped(meta):
            _warn_mass(float(meta["subject_mass_kg"]), source=source)
    lengths = meta.get("segment_lengths_m")
    if isinstance(lengths, list):
        for i, v in enumerate(lengths):
            _in_range(v, SEGMENT_LENGTH_RANGE_M, source=source, key=f"segment_lengths_m[{i}]",
                      unit="m", why="a segment length in metres")  # fmt: skip
    horse = meta.get("horse")
    if isinstance(horse, dict):
        _in_range(horse["height_m"], HORSE_HEIGHT_RANGE_M, source=source, key="horse.height_m",
                  unit="m", why="the top of the horse above the floor")  # fmt: skip
        _in_range(horse["end_x_m"], (-MAX_COORDINATE_M, MAX_COORDINATE_M), source=source,
                  key="horse.end_x_m", unit="m",
                  why="x of the horse's far end, metres from the origin")  # fmt: skip


def _skipped(meta: dict) -> tuple:
    skip = meta.get("skip_checks")
    return tuple(skip) if isinstance(skip, list) else ()


def _warn_mass(mass: float, *, source: str) -> None:
    lo, hi = GYMNAST_MASS_KG
    if lo <= mass <= hi:
        return
    kg = mass / POUNDS_PER_KG
    cause = (
        f"pounds typed as kilograms? {mass:g} lb is {kg:.1f} kg: give 'subject_mass_kg' in kg "
        "(import: --mass in kg)"
        if lo <= kg <= hi
        else "check 'subject_mass_kg' (import: --mass), in kilograms"
    )
    text = (
        f"{source}: 'subject_mass_kg' = {mass:g} kg is outside the {lo:g} to {hi:g} kg of a "
        f"gymnast who vaults (every force and energy of the book scales with it): {cause}; "
        f"{_skip_hint('mass')}"
    )
    warnings.warn(PlausibilityWarning(text, source=source, check="mass"), stacklevel=4)


def _cm(joints: np.ndarray, lengths) -> np.ndarray:
    """Whole-body CM (m), shape (n, 2), of the body with these segment lengths."""
    return kinematics.center_of_mass(kinematics.joints_to_q(joints), body_model(1.0, lengths))


def check_direction(
    joints,
    lengths,
    first: int,
    last: int,
    *,
    source: str,
    frames,
    first_line: int | None = None,
    direction: str | None = None,
) -> None:
    """Refuse a CM that does not travel forward (+x) by :data:`MIN_TRAVEL_M` from row
    ``first`` to row ``last``."""
    cm = _cm(np.asarray(joints)[[first, last]], lengths)
    travel = float(cm[1, 0] - cm[0, 0])
    if travel >= MIN_TRAVEL_M:
        return
    span = (
        f"from {checks.where(frames, first, first_line)} to "
        f"{checks.where(frames, last, first_line)}"
    )
    if travel <= -MIN_TRAVEL_M:
        hint = (
            'remove "direction": "right-to-left" (the film already runs towards +x)'
            if direction == "right-to-left"
            else _DIRECTION_HINT
        )
        raise TrialFormatError(
            f"{source}: the gymnast moves backwards: the CM's x changes by {travel:.3f} m {span}, "
            f"so x points against the run-up (a film taken from the other side?): {hint}"
        )
    raise TrialFormatError(
        f"{source}: the CM travels {travel:.3f} m forward {span}, less than the "
        f"{MIN_TRAVEL_M:g} m of any vault: a still or repeated pose, or the wrong columns?"
    )


def flight_fit(cm, fps: float) -> tuple[np.ndarray, np.ndarray, float]:
    """Least-squares parabola c + v t + a t^2 / 2 through CM positions (one row a frame).

    Parameters
    ----------
    cm : array_like, shape (m, 2)
        CM positions (m) of consecutive frames, m >= 4.
    fps : float
        Frame rate (frames/s).

    Returns
    -------
    (ndarray (2,), ndarray (2,), float)
        The fitted acceleration (m/s^2), its standard error per axis (from the residuals), and
        the rms distance (m) of the CM from the parabola.
    """
    cm = np.asarray(cm, dtype=float)
    m = len(cm)
    span = (m - 1) / fps
    u = np.arange(m) / max(m - 1, 1)  # time scaled to [0, 1] for a well-conditioned fit
    design = np.column_stack([np.ones(m), u, 0.5 * u**2])
    coef, *_ = np.linalg.lstsq(design, cm, rcond=None)
    res = cm - design @ coef
    dof = max(m - 3, 1)
    sigma = np.sqrt((res**2).sum(axis=0) / dof)
    inv = np.linalg.inv(design.T @ design)
    accel = coef[2] / span**2
    stderr = sigma * np.sqrt(inv[2, 2]) / span**2
    rms = float(np.sqrt((res**2).sum(axis=1).mean()))
    return accel, stderr, rms


def _check_gravity(g_fit: float, stderr: float, fps: float, *, source: str, span: str) -> None:
    """Refuse a free flight whose fall is not g: a frame rate or a scale off."""
    allowed = G_RTOL * G + FLIGHT_SIGMAS * stderr
    if abs(g_fit - G) <= allowed:
        return
    rate = fps * np.sqrt(G / g_fit)  # g_fit scales with fps^2 ...
    scale = G / g_fit  # ... and with the scale
    raise TrialFormatError(
        f"{source}: the CM falls at g = {g_fit:.2f} +- {stderr:.2f} m/s^2 in the postflight "
        f"({span}), not {G:g} m/s^2 ({g_fit / G - 1:+.1%}; allowed {allowed:.2f} m/s^2: "
        f"{G_RTOL:.0%} for the body model plus {FLIGHT_SIGMAS:g} standard errors). A film's g "
        "grows with the square of the frame rate and with the scale, so one of them is wrong: "
        f"(1) the frame rate: the fall fits {rate:.4g} frames/s, not 'fps' = {fps:g} (a "
        "slow-motion camera, a rate rounded or typed wrong): set the camera's true rate (import: "
        "--fps; in a trial file 'fps' and the 'time' column together); or (2) the scale: the "
        f"fall fits a scale {scale:.3f} times the one used (a calibration rod or distance "
        "measured wrong): measure it again (import: --scale or --scale-from; in a trial file "
        "'scale_m_per_unit' for pixels, or recalibrate in the tool for 'm', 'cm', 'mm'); "
        + _skip_hint("gravity")
    )


def _check_flight(
    joints, lengths, to, ld, fps, y_down, *, source, frames, first_line, skip_gravity=False
) -> None:
    if ld - to + 1 < MIN_FIT_FRAMES:
        return
    accel, stderr, rms = flight_fit(_cm(joints[to : ld + 1], lengths), fps)
    span = f"frames {int(frames[to])}..{int(frames[ld])}"
    if rms > FLIGHT_RMS_M:
        raise TrialFormatError(
            f"{source}: no free flight between take-off and landing ({span}): the CM is "
            f"{rms:.3f} m rms off any parabola (more than {FLIGHT_RMS_M:g} m); check 'events' "
            "(the hands on the horse?) and the joint columns"
        )
    allowed = FLIGHT_ACCEL_TOLERANCE + FLIGHT_SIGMAS * stderr
    if (np.abs(accel - np.array([0.0, -G])) <= allowed).all():
        if not skip_gravity:
            _check_gravity(-float(accel[1]), float(stderr[1]), fps, source=source, span=span)
        return
    got = f"({accel[0]:.2f}, {accel[1]:.2f}) m/s^2"
    if (np.abs(accel - np.array([0.0, G])) <= allowed).all():
        raise TrialFormatError(
            f"{source}: the CM falls upwards in the postflight ({span}): its acceleration is "
            f"{got}, about (0, +{G:g}): the y axis points down: {_Y_HINTS[bool(y_down)]}"
        )
    raise TrialFormatError(
        f"{source}: no free flight between take-off and landing ({span}): the CM's "
        f"acceleration there is {got}, not (0, -{G:g}) within {FLIGHT_ACCEL_TOLERANCE:.2f} "
        "m/s^2; check 'events', the scale ('units', 'scale_m_per_unit') and 'fps'"
    )


def _check_floor(joints, y_down, *, source, frames, first_line) -> None:
    y = joints[:, :, 1]
    i, k = np.unravel_index(int(np.argmin(y)), y.shape)
    if y[i, k] >= -FLOOR_TOLERANCE_M:
        return
    hint = _Y_HINTS[bool(y_down)] if np.median(y) < 0 else "check 'origin' (a point on the floor)"
    raise TrialFormatError(
        f"{source}: column '{JOINT_NAMES[k]}_y' is {y[i, k]:.3f} m at "
        f"{checks.where(frames, int(i), first_line)}, more than {FLOOR_TOLERANCE_M:g} m below "
        f"the floor (y = 0 after conversion): {hint}"
    )


def _check_landing(joints, ld, *, source, frames, first_line) -> None:
    k = int(np.argmin(joints[ld, :, 1]))
    y = float(joints[ld, k, 1])
    if y >= -LANDING_FLOOR_TOLERANCE_M:
        return
    raise TrialFormatError(
        f"{source}: at the landing ({checks.where(frames, ld, first_line)}) the lowest joint, "
        f"the {JOINT_NAMES[k]}, is at y = {y:.3f} m, more than {LANDING_FLOOR_TOLERANCE_M:g} m "
        "below the floor: the feet land on the floor (y = 0), so the floor is elsewhere: check "
        "'origin' (a point on the floor; import: --origin) and the 'landing' event; "
        + _skip_hint("floor")
    )


def _check_horse(joints, rows, horse, *, source, frames, first_line, skip_floor=False) -> None:
    hc = rows["hand_contact"]
    x, y = (float(v) for v in joints[hc, 0])
    dx, dy = x - float(horse["end_x_m"]), y - float(horse["height_m"])
    lo, hi = HORSE_REACH_M
    top = HORSE_TOP_SKIPPED_M if skip_floor else HORSE_TOP_TOLERANCE_M
    if lo <= dx <= hi and abs(dy) <= top:
        return
    floor = (
        f" The wrist is {dy:+.3f} m from the top: the floor is not at y = 0 (check 'origin', "
        f"a point on the floor; import: --origin) or 'height_m' is wrong; {_skip_hint('floor')}."
        if lo <= dx <= hi and abs(dy) <= HORSE_TOP_SKIPPED_M
        else ""
    )
    raise TrialFormatError(
        f"{source}: the wrist at hand contact ({checks.where(frames, hc, first_line)}) is at "
        f"x = {x:.3f} m, y = {y:.3f} m, but the horse's far end is at end_x_m = "
        f"{float(horse['end_x_m']):g} m and its top at height_m = {float(horse['height_m']):g} "
        f"m: the hands must be on the horse (x within {lo:g}..{hi:g} m of its end, y within "
        f"{top:g} m of its top); check 'horse' (metres in the converted axes: from the origin, "
        f"x forward), 'origin' and 'events'.{floor}"
    )


def check_lengths(distances, given, *, source: str, skip=()) -> None:
    """Compare the given segment lengths with the film's own joint distances.

    Parameters
    ----------
    distances : array_like, shape (n, 5)
        Joint distances of every frame (m), :func:`vaultlib.film.checks.joint_distances`.
    given : array_like, shape (5,)
        The trial's ``segment_lengths_m`` (m).
    source : str, keyword-only
        The file, for the messages.
    skip : sequence of str, keyword-only
        The trial's ``skip_checks``: ``"segment_lengths"`` skips this check.

    Raises
    ------
    TrialFormatError
        When a segment differs from the film's median by more than :data:`SEGMENT_ERROR_TOL`;
        between :data:`SEGMENT_WARN_TOL` and that, a :class:`PlausibilityWarning`.
    """
    if "segment_lengths" in skip:
        return
    film = np.median(np.asarray(distances, dtype=float), axis=0)
    given = np.asarray(given, dtype=float)
    off = np.abs(given - film)
    worse = [
        off > np.maximum(rtol * film, atol) for rtol, atol in (SEGMENT_WARN_TOL, SEGMENT_ERROR_TOL)
    ]
    if not worse[0].any():
        return
    listed = "; ".join(
        f"{SEGMENT_NAMES[i]} ({JOINT_NAMES[i]}-{JOINT_NAMES[i + 1]}): segment_lengths_m[{i}] = "
        f"{given[i]:.3f} m, the film's {film[i]:.3f} m ({given[i] / film[i] - 1:+.1%})"
        for i in np.flatnonzero(worse[0])
    )
    fix = (
        "the lengths of another gymnast, or a wrong scale? Measure this gymnast's segments, or "
        'set "segment_lengths_m": "from film" (import: leave out --lengths); '
        + _skip_hint("segment_lengths")
    )
    if worse[1].any():
        raise TrialFormatError(
            f"{source}: the segment lengths given are not the film's (median joint distance "
            f"over {len(distances)} frames; refused beyond {SEGMENT_ERROR_TOL[0]:.0%} or "
            f"{SEGMENT_ERROR_TOL[1]:g} m): {listed}: {fix}"
        )
    text = (
        f"{source}: the segment lengths given differ from the film's (median joint distance "
        f"over {len(distances)} frames; more than {SEGMENT_WARN_TOL[0]:.0%} or "
        f"{SEGMENT_WARN_TOL[1]:g} m): {listed}: {fix}"
    )
    warnings.warn(PlausibilityWarning(text, source=source, check="segment_lengths"), stacklevel=3)


def check_motion(
    joints,
    rows: dict,
    *,
    fps: float,
    lengths,
    frames,
    source: str,
    horse: dict | None = None,
    direction: str | None = None,
    y_down: bool | None = None,
    first_line: int | None = None,
    skip=(),
) -> None:
    """All the motion checks of a trial with its events.

    Parameters
    ----------
    joints : ndarray, shape (n, 6, 2)
        Joint positions (m) in the book's axes (x forward, y up, origin on the floor).
    rows : dict
        Row indices of ``hand_contact``, ``takeoff``, ``landing``.
    fps : float, keyword-only
        Frame rate (frames/s).
    lengths : array_like, shape (5,), keyword-only
        Segment lengths (m) of the body whose CM is computed.
    frames : ndarray, shape (n,), keyword-only
        Frame numbers, for the messages.
    source : str, keyword-only
        The file, for the messages.
    horse : dict, keyword-only
        ``height_m``, ``end_x_m``; None skips the horse check (an import without a horse).
    direction : str, keyword-only
        The ``direction`` the file declared, for the hint.
    y_down : bool, keyword-only
        The ``y_down`` the file declared, for the hint.
    first_line : int, keyword-only
        Line of the first row in the file, for the messages.
    skip : sequence of str, keyword-only
        The trial's ``skip_checks``: ``"gravity"`` skips the fitted g (:data:`G_RTOL`),
        ``"floor"`` the landing frame's floor and the tight horse top.

    Notes
    -----
    In order: the CM travels forward (:func:`check_direction`), the postflight is a free
    flight (a least-squares parabola whose acceleration is (0, -g) within
    :data:`FLIGHT_ACCEL_TOLERANCE` plus :data:`FLIGHT_SIGMAS` standard errors, the CM within
    :data:`FLIGHT_RMS_M` of it) whose fall is g within :data:`G_RTOL` plus as many standard
    errors, no joint is more than :data:`FLOOR_TOLERANCE_M` below the floor (nor
    :data:`LANDING_FLOOR_TOLERANCE_M` in the landing frame), and the wrist at hand contact is
    on the horse (within :data:`HORSE_TOP_TOLERANCE_M` of its top).
    """
    where = dict(source=source, frames=frames, first_line=first_line)
    to, ld = rows["takeoff"], rows["landing"]
    check_direction(joints, lengths, 0, ld, direction=direction, **where)
    _check_flight(joints, lengths, to, ld, fps, y_down, skip_gravity="gravity" in skip, **where)
    _check_floor(joints, y_down, **where)
    if "floor" not in skip:
        _check_landing(joints, ld, **where)
    if horse is not None:
        _check_horse(joints, rows, horse, skip_floor="floor" in skip, **where)
