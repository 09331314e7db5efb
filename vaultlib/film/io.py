"""Reading and writing trials in the public format "vaultbook-trial/1".

A trial is two files side by side: ``NAME.csv`` (one row a frame: ``frame, time`` and the x, y
of wrist, elbow, shoulder, hip, knee, ankle) and ``NAME.json`` (frame rate, units, subject
mass, segment lengths, event frames, horse). The format is documented in the book's page
"The trial data format" (``book/data-format.md``). Reading converts to SI (m, s) and refuses
bad input with a :class:`~vaultlib.film.checks.TrialFormatError` naming the file and the column,
frame or key; the input files are only read, never modified. The CSV table is parsed and its
gaps filled by :mod:`vaultlib.film.csv_table` (``COLUMNS`` is re-exported from there).
"""

from __future__ import annotations

import copy
import json
import os
import re
from pathlib import Path

import numpy as np

from vaultlib.film import checks
from vaultlib.film.checks import EVENT_NAMES, FORMAT, KEY_ORDER, TrialFormatError
from vaultlib.film.csv_table import COLUMNS, _read_csv, interpolate_gaps
from vaultlib.film.trial import Trial
from vaultlib.film.units import to_metres

ENV_VAR = "VAULTBOOK_DATA"
LOADER_KEYS = ("source",)  # added by load_trial, not written back by save_trial

__all__ = ["ENV_VAR", "data_dir", "save_trial", "load_trial", "load_trials", "load_truths"]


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


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple | np.ndarray):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def _stem(trial: Trial) -> str:
    data_file = trial.meta.get("data_file")
    stem = Path(data_file).stem if data_file else re.sub(r"[^A-Za-z0-9_.-]+", "", trial.name)
    if not stem:
        raise ValueError(f"cannot make a file name from trial name {trial.name!r}; pass stem=")
    return stem


def _one_line(match: re.Match) -> str:
    return "[" + ", ".join(v.strip() for v in match.group(1).split(",")) + "]"


def save_trial(
    trial: Trial, directory, *, stem: str | None = None, decimals: int = 6
) -> tuple[Path, Path]:
    """Write ``trial`` in the public format as ``STEM.csv`` and ``STEM.json``.

    Parameters
    ----------
    trial : Trial
        The trial; ``meta`` must hold ``subject_mass_kg``, ``segment_lengths_m`` (five lengths
        in m or ``"from film"``) and ``horse`` (``height_m``, ``end_x_m``). ``name``, ``fps``
        and ``events`` (converted to frame numbers) come from the trial itself.
    directory : path-like
        Output directory, created if needed. Existing files of the same name are overwritten.
    stem : str, keyword-only
        File name without extension; default ``Path(meta["data_file"]).stem`` or the name.
    decimals : int, keyword-only
        Decimals written for time (s) and coordinates (m).

    Returns
    -------
    (Path, Path)
        The CSV and JSON paths written.

    Raises
    ------
    TrialFormatError
        If the trial would not load back (the same checks as :func:`load_trial`); nothing is
        written then.

    Examples
    --------
    A body turning about its fixed wrist for 0.3 s, written and read back:

    >>> import tempfile
    >>> from vaultlib.kinematics import q_to_joints
    >>> from vaultlib.segments import THESIS_LENGTHS, thesis_body
    >>> t = np.arange(30) / 100.0
    >>> q = np.column_stack([np.ones(30), 1.4 * np.ones(30), 1.8 - 6 * t, np.full((30, 4), 0.2)])
    >>> meta = {"subject_mass_kg": 68.92, "segment_lengths_m": THESIS_LENGTHS.tolist(),
    ...         "horse": {"height_m": 1.35, "end_x_m": 3.1}}
    >>> events = {"hand_contact": 8, "takeoff": 16, "landing": 24}
    >>> trial = Trial("demo", t, q_to_joints(q, thesis_body()), np.arange(30), events, 100.0, meta)
    >>> csv_path, json_path = save_trial(trial, tempfile.mkdtemp())
    >>> back = load_trial(json_path)
    >>> back.events == events, float(np.abs(back.joints - trial.joints).max()) < 5e-7
    (True, True)
    """
    stem = stem or _stem(trial)
    source = f"trial {trial.name!r} (in memory)"
    meta = {k: v for k, v in _jsonable(trial.meta).items() if k not in LOADER_KEYS}
    meta.update(
        format=FORMAT,
        name=trial.name,
        data_file=f"{stem}.csv",
        fps=trial.fps,
        units="m",
        scale_m_per_unit=None,
        origin=[0.0, 0.0],
        y_down=False,
        events={k: int(trial.frames[trial.events[k]]) for k in EVENT_NAMES},
    )
    meta.setdefault("synthetic", False)
    meta.setdefault("description", "")
    meta.setdefault("truth", False)
    checks.check_meta(meta, source=source)
    _check_arrays(trial.frames, trial.time, trial.joints, meta, source=source, units="m")
    order = [k for k in KEY_ORDER if k in meta] + sorted(k for k in meta if k not in KEY_ORDER)
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    csv_path, json_path = directory / f"{stem}.csv", directory / f"{stem}.json"
    fmt = f"{{:.{decimals}f}}"
    lines = [",".join(COLUMNS)]
    flat = trial.joints.reshape(trial.n_frames, 12)
    for f, t, row in zip(trial.frames, trial.time, flat, strict=True):
        lines.append(",".join([str(int(f)), fmt.format(t)] + [fmt.format(v) for v in row]))
    csv_path.write_text("\n".join(lines) + "\n", encoding="utf-8", newline="")
    text = json.dumps({k: meta[k] for k in order}, indent=2, ensure_ascii=False, allow_nan=False)
    text = re.sub(r"\[\s+([-+0-9.eE,\s]*?)\s+\]", _one_line, text)  # number lists on one line
    json_path.write_text(text + "\n", encoding="utf-8", newline="")
    return csv_path, json_path


def _check_arrays(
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
    """The checks on the frame data (after unit conversion); returns the event row indices."""
    checks.check_frames_and_time(
        frames, time, float(meta["fps"]), source=source, first_line=first_line
    )
    if not np.isfinite(joints).all():
        i = int(np.argwhere(~np.isfinite(joints))[0, 0])
        where = checks.where(frames, i, first_line)
        raise TrialFormatError(f"{source}: missing or non-finite joint coordinate at {where}")
    checks.check_magnitude(joints, frames, source=source, units=units, first_line=first_line)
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
    )
    return rows


def _resolve(path) -> tuple[Path, Path, dict]:
    """(json path, csv path, raw metadata) for a .json path or a .csv with a .json beside it."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"trial file not found: {path}")
    if path.suffix.lower() == ".csv":
        json_path = path.with_suffix(".json")
        if not json_path.is_file():
            raise FileNotFoundError(f"metadata file not found: {json_path} (needed for {path})")
    elif path.suffix.lower() == ".json":
        json_path = path
    else:
        raise TrialFormatError(f"{path}: expected a .json metadata file or a .csv data file")
    text = json_path.read_text(encoding="utf-8-sig")
    if not text.strip():
        raise TrialFormatError(f"{json_path}: the metadata file is empty")
    try:
        meta = json.loads(text)
    except json.JSONDecodeError as err:
        raise TrialFormatError(
            f"{json_path}: not valid JSON at line {err.lineno}, column {err.colno}: {err.msg} "
            "(JSON allows no comments)"
        ) from None
    if not isinstance(meta, dict):
        raise TrialFormatError(f"{json_path}: the metadata must be a JSON object")
    data_file = meta.get("data_file") or f"{json_path.stem}.csv"
    csv_path = json_path.parent / data_file
    if path.suffix.lower() == ".csv" and csv_path.resolve() != path.resolve():
        raise TrialFormatError(
            f"{json_path}: 'data_file' = {data_file!r} does not name the file given, {path}"
        )
    if not csv_path.is_file():
        raise FileNotFoundError(f"data file not found: {csv_path} (named by {json_path})")
    return json_path, csv_path, meta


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
    FileNotFoundError
        If the metadata or data file does not exist.
    TrialFormatError
        (a ValueError) on bad input, naming the file and the column, frame (and line) or key.

    Notes
    -----
    Coordinates in units u are converted as x_m = s (x_u - o_x), y_m = +-s (y_u - o_y), with
    s the metres per unit (``scale_m_per_unit`` for pixels), o the ``origin`` and the minus
    sign when ``y_down`` is true (:func:`vaultlib.film.units.to_metres`). The files are only
    read.
    """
    json_path, csv_path, raw_meta = _resolve(path)
    checks.check_meta(raw_meta, source=str(json_path))
    frames, time, raw, first_line = _read_csv(csv_path)
    source = str(csv_path)
    checks.check_frames_and_time(
        frames, time, float(raw_meta["fps"]), source=source, first_line=first_line
    )
    raw, report = interpolate_gaps(
        raw, frames, time, fill_gaps, source=source, first_line=first_line
    )
    units = raw_meta["units"]
    origin = np.asarray(raw_meta.get("origin") or [0.0, 0.0], dtype=float)
    y_down = bool(raw_meta.get("y_down"))
    scale = raw_meta.get("scale_m_per_unit")
    joints = to_metres(raw, units, scale=scale, origin=origin, y_down=y_down)
    rows = _check_arrays(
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
    defaults = dict(
        name=json_path.stem, data_file=csv_path.name, synthetic=False, description="", truth=False
    )
    for key, default in defaults.items():
        if meta.get(key) is None:
            meta[key] = default
    if units != "m" or origin.any() or y_down:
        meta["converted_from"] = {
            "units": units,
            "scale_m_per_unit": raw_meta.get("scale_m_per_unit"),
            "origin": origin.tolist(),
            "y_down": y_down,
        }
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
        raise FileNotFoundError(f"trial directory not found: {directory}")
    paths = sorted(directory.glob("*.json"))
    if not paths:
        raise FileNotFoundError(f"no trial metadata (*.json) in {directory}")
    return [load_trial(p, **options) for p in paths]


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
