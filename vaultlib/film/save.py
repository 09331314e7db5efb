"""Writing a trial in the public format "vaultbook-trial/1", atomically, as one unit.

:func:`save_trial` never leaves a half-written trial and never replaces one unasked: it checks
the trial as :func:`vaultlib.film.load_trial` would check the files, serialises the metadata
(refusing a value JSON cannot hold, such as NaN or a set), takes the trial's writer lock
(:class:`vaultlib.film.output.WriterLock`: of two writers of one name one writes, the other is
refused), writes the CSV and the JSON (which records the CSV's SHA-256, ``data_sha256``) to
temporary files in the target directory, flushed and fsync-ed, and only then renames them into
place, the JSON last: the JSON is the commit point. While a trial is replaced its old CSV stays
reachable under a hidden content-addressed name (:func:`vaultlib.film.pair.pin_path`), so a
reader of the old JSON still finds its CSV, and a writer killed at any point leaves the old
trial or the new (see :mod:`vaultlib.film.pair`).
"""

from __future__ import annotations

import contextlib
import glob
import hashlib
import json
import os
import re
import secrets
import shutil
from pathlib import Path

import numpy as np

from vaultlib.film.checks import (
    EVENT_NAMES,
    FORMAT,
    KEY_ORDER,
    LOADER_KEYS,
    TrialFormatError,
    short,
)
from vaultlib.film.csv_table import COLUMNS
from vaultlib.film.io import check_data, check_metadata
from vaultlib.film.output import WriterLock, check_output, fsync_directory, not_written
from vaultlib.film.pair import HASH_KEY, pin_path, sha256
from vaultlib.film.trial import Trial

__all__ = ["save_trial", "trial_paths", "check_new_file"]
_CHUNK = 20_000  # rows formatted at a time (bounded memory for long trials)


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


def _stem(trial: Trial, stem: str | None) -> str:
    if stem is None:
        data_file = trial.meta.get("data_file")
        if isinstance(data_file, str) and data_file:
            stem = Path(data_file).stem
        else:
            stem = re.sub(r"[^A-Za-z0-9_.-]+", "", str(trial.name)).lstrip(".")
    if not isinstance(stem, str) or not stem or not stem.strip("."):
        raise ValueError(f"cannot make a file name from trial name {trial.name!r}; pass stem=")
    if Path(stem).name != stem or "\\" in stem or "\0" in stem:
        raise ValueError(f"stem must be a plain file name without a folder, got {stem!r}")
    return stem


def trial_paths(trial: Trial, directory, *, stem: str | None = None) -> tuple[Path, Path]:
    """The (CSV, JSON) paths :func:`save_trial` writes ``trial`` to in ``directory``."""
    stem = _stem(trial, stem)
    return Path(directory) / f"{stem}.csv", Path(directory) / f"{stem}.json"


def check_new_file(path, *, overwrite: bool = False, inputs=()) -> None:
    """Refuse to write ``path`` over one of ``inputs`` (always) or over an existing file or
    link (unless ``overwrite``); the message names the file and what to do.

    The checks of :func:`vaultlib.film.output.check_output` (the one output path), but a
    missing parent folder is allowed (:func:`save_trial` creates its directory).

    Raises
    ------
    FileExistsError
        If ``path`` is an input file, or exists and ``overwrite`` is False.
    IsADirectoryError
        If ``path`` is a directory.
    PermissionError
        If the folder cannot be written in.
    """
    path = Path(path)
    if not os.path.lexists(path.parent):
        return  # a folder save_trial creates: nothing there to overwrite
    check_output(path, force=overwrite, inputs=inputs)


def _one_line(match: re.Match) -> str:
    return "[" + ", ".join(v.strip() for v in match.group(1).split(",")) + "]"


def _json_text(meta: dict, source: str) -> str:
    """The metadata as the JSON text written; TrialFormatError naming a key JSON cannot hold."""
    order = [k for k in KEY_ORDER if k in meta] + sorted(k for k in meta if k not in KEY_ORDER)
    for key in order:
        try:
            json.dumps(meta[key], allow_nan=False)
        except (TypeError, ValueError) as err:
            raise TrialFormatError(
                f"{source}: metadata key {key!r} cannot be written as JSON ({err}): "
                f"{short(meta[key])}; use numbers, strings, lists and dicts, with no NaN or "
                "infinity (nothing was written)"
            ) from None
    text = json.dumps({k: meta[k] for k in order}, indent=2, ensure_ascii=False, allow_nan=False)
    return re.sub(r"\[\s+([-+0-9.eE,\s]*?)\s+\]", _one_line, text) + "\n"  # number lists


def _temporary(directory: Path, name: str) -> Path:
    """A new empty file ``.NAME.<random>.tmp`` in ``directory``, with the usual mode (umask)."""
    for _ in range(100):
        tmp = directory / f".{name}.{secrets.token_hex(4)}.tmp"
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
        except FileExistsError:
            continue
        return tmp
    raise FileExistsError(f"no free temporary file name for {name} in {directory}")


def _write_csv(path: Path, trial: Trial, decimals: int) -> str:
    """Write the CSV table to ``path`` (flushed, fsync-ed); return the SHA-256 of its bytes."""
    row = ",".join(["%d"] + [f"%.{decimals}f"] * (len(COLUMNS) - 1))
    flat = trial.joints.reshape(trial.n_frames, 12)
    digest = hashlib.sha256()
    with open(path, "wb") as out:
        chunk = (",".join(COLUMNS) + "\n").encode("utf-8")
        for a in range(0, trial.n_frames, _CHUNK):
            b = min(a + _CHUNK, trial.n_frames)
            values = np.column_stack([trial.time[a:b], flat[a:b]]).tolist()
            frames = trial.frames[a:b].tolist()
            text = "".join(row % (f, *v) + "\n" for f, v in zip(frames, values, strict=True))
            chunk += text.encode("utf-8")
            digest.update(chunk)
            out.write(chunk)
            chunk = b""
        if chunk:
            digest.update(chunk)
            out.write(chunk)
        out.flush()
        os.fsync(out.fileno())
    return digest.hexdigest()


def _write_text(path: Path, text: str) -> None:
    with open(path, "w", encoding="utf-8", newline="") as out:
        out.write(text)
        out.flush()
        os.fsync(out.fileno())


def _recorded_hash(json_path: Path) -> str | None:
    """The ``data_sha256`` of the trial now at ``json_path``, or None (none, or unreadable)."""
    try:
        value = json.loads(json_path.read_text(encoding="utf-8")).get(HASH_KEY)
    except (OSError, ValueError, AttributeError):
        return None
    return value if isinstance(value, str) and len(value) == 64 else None


def _keep_old(csv_path: Path, json_path: Path, directory: Path) -> Path | None:
    """A hard link (or copy) of the CSV now in place, where readers of the old JSON find it."""
    if not csv_path.is_file():
        return None
    old = _recorded_hash(json_path)
    if old is None:  # an old-format trial: the copy only restores it if a rename fails
        keep = _temporary(directory, csv_path.name + ".old")
        keep.unlink()
    else:
        keep = pin_path(csv_path, old)
        if keep.is_file() and sha256(keep.read_bytes()) == old:
            return keep  # left by a writer killed before its JSON was in place: still valid
        keep.unlink(missing_ok=True)
    try:
        os.link(csv_path, keep)
    except OSError:  # no hard links here: a copy
        shutil.copyfile(csv_path, keep)
    return keep


def _commit(tmp_csv: Path, tmp_json: Path, csv_path: Path, json_path: Path) -> None:
    """Rename the new CSV, then the new JSON, into place; all or nothing (under the lock)."""
    keep = _keep_old(csv_path, json_path, directory=csv_path.parent)
    placed_csv = False
    try:
        os.replace(tmp_csv, csv_path)
        placed_csv = True
        os.replace(tmp_json, json_path)  # the commit point
    except BaseException:
        if placed_csv:
            with contextlib.suppress(OSError):
                if keep is not None:
                    os.replace(keep, csv_path)  # the old CSV back under its old JSON
                else:
                    csv_path.unlink()  # a new trial: no CSV without its JSON
        raise
    finally:
        if keep is not None:
            with contextlib.suppress(OSError):
                keep.unlink(missing_ok=True)
    for stale in csv_path.parent.glob(f".{glob.escape(csv_path.name)}.*.pin"):
        with contextlib.suppress(OSError):  # pins of killed writers: the new JSON is in place
            stale.unlink()
    fsync_directory(csv_path.parent)


def save_trial(
    trial: Trial,
    directory,
    *,
    stem: str | None = None,
    decimals: int = 6,
    overwrite: bool = False,
) -> tuple[Path, Path]:
    """Write ``trial`` in the public format as ``STEM.csv`` and ``STEM.json``, atomically.

    Parameters
    ----------
    trial : Trial
        The trial; ``meta`` must hold ``subject_mass_kg``, ``segment_lengths_m`` (five lengths
        in m or ``"from film"``) and ``horse`` (``height_m``, ``end_x_m``). ``name``, ``fps``
        and ``events`` (converted to frame numbers) come from the trial itself.
    directory : path-like
        Output directory, created if needed.
    stem : str, keyword-only
        File name without extension; default ``Path(meta["data_file"]).stem`` or the name.
    decimals : int, keyword-only
        Decimals written for time (s) and coordinates (m).
    overwrite : bool, keyword-only
        Replace an existing ``STEM.csv`` or ``STEM.json``; default False refuses.

    Returns
    -------
    (Path, Path)
        The CSV and JSON paths written.

    Raises
    ------
    TrialFormatError
        If the trial would not load back (the same checks as :func:`load_trial`), or its
        metadata holds a value JSON cannot (NaN, a set, an object); nothing is written then.
    FileExistsError
        If ``STEM.csv`` or ``STEM.json`` exists and ``overwrite`` is False; nothing is written.
    BlockingIOError
        If another process is writing a trial of this stem in ``directory``; nothing is written.
    OSError
        If the directory cannot be created or written (``directory`` names a file,
        permissions, a full disk: ENOSPC, the message naming the trial's files and saying the
        old trial was kept); the existing files are as before.

    Notes
    -----
    Both files are written to temporary files in ``directory`` (``.STEM.csv.*.tmp``), flushed
    and fsync-ed, and renamed into place under the writer lock ``.STEM.lock``, the JSON last;
    the JSON records the CSV's SHA-256 (``data_sha256``). A replaced CSV is kept under a hidden
    hard link (``.STEM.csv.<hash>.pin``) until the new JSON is in place, so readers of the old
    JSON still read the old CSV, and it is put back if a rename fails. The same bytes are
    written for the same trial. A symbolic link at a target is replaced, never followed.

    Examples
    --------
    A body in free flight for 0.3 s, written and read back:

    >>> import tempfile
    >>> from vaultlib.film import load_trial
    >>> from vaultlib.kinematics import q_to_joints
    >>> from vaultlib.segments import THESIS_LENGTHS, thesis_body
    >>> t = np.arange(30) / 100.0
    >>> q = np.column_stack([2.0 + 4 * t, 1.25 + 2 * t - 4.905 * t**2, np.full(30, 1.6),
    ...                      np.full((30, 4), 0.2)])
    >>> meta = {"subject_mass_kg": 68.92, "segment_lengths_m": THESIS_LENGTHS.tolist(),
    ...         "horse": {"height_m": 1.35, "end_x_m": 2.5}}
    >>> events = {"hand_contact": 8, "takeoff": 16, "landing": 24}
    >>> trial = Trial("demo", t, q_to_joints(q, thesis_body()), np.arange(30), events, 100.0, meta)
    >>> csv_path, json_path = save_trial(trial, tempfile.mkdtemp())
    >>> back = load_trial(json_path)
    >>> back.events == events, float(np.abs(back.joints - trial.joints).max()) < 1e-6
    (True, True)
    """
    if isinstance(decimals, bool) or not isinstance(decimals, int) or not 0 < decimals <= 17:
        raise ValueError(f"decimals must be an integer from 1 to 17, got {decimals!r}")
    stem = _stem(trial, stem)
    source = f"trial {trial.name!r} (in memory)"
    meta = {k: v for k, v in _jsonable(trial.meta).items() if k not in LOADER_KEYS}
    if meta.pop("direction", "left-to-right") != "left-to-right":
        raise TrialFormatError(
            f"{source}: meta['direction'] = {short(trial.meta['direction'])}, but a Trial's "
            "joints are in the book's axes (x forward): 'direction' describes files only; "
            "remove it"
        )
    for k in EVENT_NAMES:  # an event row outside the frames is the trial's error, not an index's
        row = trial.events.get(k) if isinstance(trial.events, dict) else None
        if (
            isinstance(row, bool)
            or not isinstance(row, int | np.integer)
            or not (0 <= row < len(trial.frames))
        ):
            raise TrialFormatError(
                f"{source}: event {k!r} is row {row!r}, not a row of its {len(trial.frames)} "
                "frames (0-based row indices): fix the trial's events"
            )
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
    meta.pop(HASH_KEY, None)  # the hash of the CSV written below, not of the one read
    text = _json_text(meta, source)
    check_metadata(json.loads(text), source=source)  # what the loader will read
    check_data(trial.frames, trial.time, trial.joints, meta, source=source, units="m")
    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise NotADirectoryError(f"output directory {directory} is a file, not a directory")
    directory.mkdir(parents=True, exist_ok=True)
    csv_path, json_path = directory / f"{stem}.csv", directory / f"{stem}.json"
    for path in (csv_path, json_path):
        check_new_file(path, overwrite=overwrite)
    temporary = []
    with WriterLock(directory, stem):
        for path in (csv_path, json_path):  # again: a writer may have finished meanwhile
            check_new_file(path, overwrite=overwrite)
        for name in (csv_path.name, json_path.name):  # left by a killed writer (we hold the lock)
            for stale in directory.glob(f".{glob.escape(name)}.*.tmp"):
                stale.unlink(missing_ok=True)
        try:
            for path in (csv_path, json_path):
                temporary.append(_temporary(directory, path.name))
            meta[HASH_KEY] = _write_csv(temporary[0], trial, decimals)
            _write_text(temporary[1], _json_text(meta, source))
            _commit(temporary[0], temporary[1], csv_path, json_path)
        except OSError as err:  # a full disk, an I/O error: say which trial, and what is left
            kept = "the old trial was kept" if json_path.exists() else "nothing was left"
            what = (f"trial {trial.name!r} ({csv_path} and {json_path.name}) was not written "
                    f"({kept}, no temporary file left)")  # fmt: skip
            raise not_written(err, what) from err
        finally:
            for tmp in temporary:
                with contextlib.suppress(OSError):
                    tmp.unlink(missing_ok=True)
    return csv_path, json_path
