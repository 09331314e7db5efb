"""Reading trials in the public format "vaultbook-trial/1" (writing: :mod:`vaultlib.film.save`).

A trial is two files side by side: ``NAME.csv`` (one row a frame: ``frame, time`` and the x, y
of wrist, elbow, shoulder, hip, knee, ankle) and ``NAME.json`` (frame rate, units, subject
mass, segment lengths, event frames, horse). The format is documented in the book's page
"The trial data format" (``book/data-format.md``). Reading converts to SI (m, s) and refuses
bad input with a :class:`~vaultlib.film.checks.TrialFormatError` naming the file and the column,
frame or key; the input files are only read, never modified. The metadata is parsed by
:mod:`vaultlib.film.meta`, the CSV table parsed and its gaps filled by
:mod:`vaultlib.film.csv_table` (``COLUMNS`` is re-exported from there), and the physics
checked by :mod:`vaultlib.film.plausibility`.
"""

from __future__ import annotations

import copy
import os
from pathlib import Path

import numpy as np

from vaultlib.film import checks, plausibility
from vaultlib.film import meta as meta_mod
from vaultlib.film.checks import FROM_FILM, LOADER_KEYS, TrialFileNotFoundError, TrialFormatError
from vaultlib.film.csv_table import interpolate_gaps, read_csv
from vaultlib.film.pair import read_pair
from vaultlib.film.trial import Trial
from vaultlib.film.units import to_metres

ENV_VAR = "VAULTBOOK_DATA"

__all__ = ["ENV_VAR", "LOADER_KEYS", "data_dir", "load_trial", "load_trials", "load_truths"]


def data_dir() -> Path:
    """The trial directory: ``$VAULTBOOK_DATA`` if set, else ``<repo>/data/trials``.

    Raises
    ------
    FileNotFoundError
        If the directory does not exist (the message names the variable or the default).
    """
    env = os.environ.get(ENV_VAR)
    if env:
        path = Path(env).expanduser()
        if not path.is_dir():
            raise FileNotFoundError(f"{ENV_VAR}={env!r} is not an existing directory")
        return path
    path = Path(__file__).resolve().parents[2] / "data" / "trials"
    if not path.is_dir():
        raise FileNotFoundError(
            f"default trial directory {path} does not exist; set {ENV_VAR} to your trials"
        )
    return path


def check_metadata(meta: dict, *, source: str) -> None:
    """The checks on the metadata alone: keys and types, then plausible ranges."""
    meta_mod.check_meta(meta, source=source)
    plausibility.check_meta_ranges(meta, source=source)


def check_data(
    frames,
    time,
    joints,
    meta,
    *,
    source: str,
    units: str,
    meta_source: str | None = None,
    first_line: int | None = None,
    min_phase_frames: int = 6,
    segment_rtol: float = 0.3,
    segment_atol: float = 0.08,
) -> dict[str, int]:
    """Every check on the frame data (after unit conversion); returns the event row indices.

    Consistency first (frames and time, finite and plausible-sized coordinates, events,
    segment lengths), then physics (:func:`vaultlib.film.plausibility.check_motion`). Used by
    :func:`load_trial` on a file and by :func:`vaultlib.film.save_trial` before writing.
    """
    checks.check_frames_and_time(
        frames, time, float(meta["fps"]), source=source, first_line=first_line
    )
    if not (np.isfinite(joints.min()) and np.isfinite(joints.max())):
        i = int(np.argmin(np.isfinite(joints).all(axis=(1, 2))))
        where = checks.where(frames, i, first_line)
        raise TrialFormatError(f"{source}: missing or non-finite joint coordinate at {where}")
    distances = checks.joint_distances(joints)  # (n, 5) m, computed once for three checks
    checks.check_magnitude(joints, frames, source=source, units=units, first_line=first_line,
                           distances=distances)  # fmt: skip
    rows = checks.check_events(
        meta["events"],
        frames,
        source=source if meta_source is None else f"{meta_source} (frames of {source})",
        min_phase_frames=min_phase_frames,
    )
    checks.check_segments(
        joints,
        frames,
        source=source,
        first_line=first_line,
        rtol=segment_rtol,
        atol=segment_atol,
        distances=distances,
    )
    lengths = meta["segment_lengths_m"]
    skip = tuple(meta.get("skip_checks") or ())
    if lengths == FROM_FILM:
        lengths = checks.mean_segment_lengths(joints, rows["takeoff"], distances=distances)
    else:  # the lengths given against the film's own, before the CM is computed with them
        plausibility.check_lengths(distances, lengths, source=source, skip=skip)
    del distances
    plausibility.check_motion(joints, rows, fps=float(meta["fps"]), lengths=lengths,
                              frames=frames, source=source, horse=meta["horse"],
                              direction=meta.get("direction"), y_down=meta.get("y_down"),
                              first_line=first_line, skip=skip)  # fmt: skip
    return rows


def load_trial(
    path,
    *,
    fill_gaps: int | None = None,
    min_phase_frames: int = 6,
    segment_rtol: float = 0.3,
    segment_atol: float = 0.08,
) -> Trial:
    """Read one trial in the public format, converting to metres; refuse anything doubtful.

    Parameters
    ----------
    path : path-like
        The trial's ``.json`` metadata file, or its ``.csv`` with the ``.json`` beside it.
    fill_gaps : int, keyword-only
        Largest gap (frames) of empty cells to fill by cubic-spline interpolation in time, per
        column. Default ``None``: an empty cell is an error. Filled frames are listed in
        ``meta["gaps_filled"]`` as ``[{"joint": ..., "frames": [...]}, ...]``.
    min_phase_frames : int, keyword-only
        Fewest frames accepted in each of preflight, contact and postflight.
    segment_rtol, segment_atol : float, keyword-only
        A frame whose segment length is off the segment's median by more than
        ``max(segment_rtol * median, segment_atol)`` (m) is refused (swapped joints).

    Returns
    -------
    Trial
        ``time`` (n,) s, ``joints`` (n, 6, 2) m, ``frames``, ``events`` (row indices), ``fps``
        and ``meta`` (units converted to m; the original units in ``meta["converted_from"]``;
        the files read in ``meta["source"]``).

    Raises
    ------
    TrialFormatError
        (a ValueError) on bad input, naming the file and the column, frame (and line) or key;
        for a missing file its subclass ``TrialFileNotFoundError``, also a FileNotFoundError.

    Notes
    -----
    Coordinates in units u are converted as x_m = +-s (x_u - o_x), y_m = +-s (y_u - o_y),
    with s the metres per unit (``scale_m_per_unit`` for pixels), o the ``origin``, the minus
    sign of x when ``direction`` is ``"right-to-left"`` and that of y when ``y_down`` is true
    (:func:`vaultlib.film.units.to_metres`). Beyond the file's consistency, the trial must be
    physically a vault (:mod:`vaultlib.film.plausibility`): moving forward, y up, a free
    flight between take-off and landing, the hands on the horse, plausible mass and horse.
    The data file must be a plain file name beside the metadata; files over the limits of
    :mod:`vaultlib.film.limits` are refused before they are parsed. The files are only read.
    The JSON and the CSV are read as one version of the trial, even while another process
    replaces it (:mod:`vaultlib.film.pair`: the CSV's SHA-256 ``data_sha256`` in the JSON).
    """
    json_path, csv_path, raw_meta, raw_csv = read_pair(path)  # one version of both files
    check_metadata(raw_meta, source=str(json_path))
    frames, time, raw, first_line = read_csv(csv_path, raw=raw_csv)
    del raw_csv
    source = str(csv_path)
    checks.check_frames_and_time(
        frames, time, float(raw_meta["fps"]), source=source, first_line=first_line
    )
    raw, report = interpolate_gaps(
        raw, frames, time, fill_gaps, source=source, first_line=first_line
    )
    units = raw_meta["units"]
    origin = raw_meta.get("origin")
    origin = np.asarray([0.0, 0.0] if origin is None else origin, dtype=float)
    y_down = bool(raw_meta.get("y_down"))
    direction = raw_meta.get("direction") or "left-to-right"
    scale = raw_meta.get("scale_m_per_unit")
    joints = to_metres(raw, units, scale=scale, origin=origin, y_down=y_down, direction=direction)
    del raw
    rows = check_data(
        frames,
        time,
        joints,
        raw_meta,
        source=source,
        units=units,
        meta_source=str(json_path),
        first_line=first_line,
        min_phase_frames=min_phase_frames,
        segment_rtol=segment_rtol,
        segment_atol=segment_atol,
    )
    meta = copy.deepcopy(raw_meta)
    meta.pop("direction", None)
    defaults = dict(
        name=json_path.stem, data_file=csv_path.name, synthetic=False, description="", truth=False
    )
    for key, default in defaults.items():
        if meta.get(key) is None:
            meta[key] = default
    if units != "m" or origin.any() or y_down or direction != "left-to-right":
        meta["converted_from"] = {
            "units": units,
            "scale_m_per_unit": raw_meta.get("scale_m_per_unit"),
            "origin": origin.tolist(),
            "y_down": y_down,
        } | ({"direction": direction} if direction != "left-to-right" else {})
    meta.update(units="m", scale_m_per_unit=None, origin=[0.0, 0.0], y_down=False)
    if fill_gaps is not None:
        meta["gaps_filled"] = report
    meta["source"] = {"json": str(json_path), "csv": str(csv_path)}
    return Trial(meta["name"], time, joints, frames, rows, float(meta["fps"]), meta)


def load_trials(directory=None, **options) -> list[Trial]:
    """All trials (``*.json``) of ``directory`` (default :func:`data_dir`), by file name.

    Keyword options are passed to :func:`load_trial`. Sub-directories (such as ``truth/``)
    are not read.
    """
    directory = data_dir() if directory is None else Path(directory)
    if not directory.is_dir():
        raise TrialFileNotFoundError(f"trial directory not found: {directory}")
    paths = sorted(p for p in directory.glob("*.json") if not p.name.startswith("."))
    if not paths:
        raise TrialFileNotFoundError(f"no trial metadata (*.json) in {directory}")
    trials = [load_trial(p, **options) for p in paths]
    check_unique_names(trials, paths)
    return trials


def check_unique_names(trials, paths) -> None:
    """Refuse two trials of the same ``name`` (they would be one column of every table)."""
    seen: dict[str, Path] = {}
    for trial, path in zip(trials, paths, strict=True):
        if trial.name in seen:
            raise TrialFormatError(
                f"{path}: trial name {trial.name!r} is also the name of {seen[trial.name]}; "
                "each trial of a directory needs its own 'name' (tables and plots key on it)"
            )
        seen[trial.name] = Path(path)


def load_truths(directory=None, **options) -> dict[str, Trial]:
    """The noise-free truth trials of a data directory, by trial name; empty if it has none.

    Truth lives in ``<directory>/truth/`` (default :func:`data_dir`), in the same format, for
    the synthetic reconstruction. A user's own film has no truth: the chapters then skip every
    comparison with it.
    """
    base = data_dir() if directory is None else Path(directory)
    truth_dir = base / "truth"
    if not truth_dir.is_dir() or not any(truth_dir.glob("*.json")):
        return {}
    return {t.name: t for t in load_trials(truth_dir, **options)}
