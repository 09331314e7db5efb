"""Writers of a trial in other tools' layouts: TRC and CSV markers, an OpenSim ``.mot``.

* :func:`write_trc`: the six joints as markers of an OpenSim TRC file (tab-separated, the five
  header lines that :func:`vaultlib.importers.trc.read_trc` reads), in mm, X forward, Y up and
  Z = 0 (the film is planar); read back with ``plane="XY"``.
* :func:`write_csv`: one row a frame, ``frame, time_s, wrist_x_m, wrist_y_m, ...`` (a
  spreadsheet's layout).
* :func:`write_mot`: the generalized coordinates x1..x7 as an OpenSim motion (``.mot``,
  ``inDegrees=yes``): x1, x2 (the wrist) in metres, the angles x3..x7 in degrees, unwrapped
  along time (no jump of 360 degrees where an angle crosses +-180).

Each refuses to overwrite a file unless ``force=True`` and writes through
:func:`vaultlib.film.output.write_text`: to a temporary file beside the target, fsync-ed, then
renamed onto it, so a failed write (a full disk) leaves the previous file, or none, and no
temporary file; a symbolic link at the target is replaced, never followed.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from vaultlib import kinematics
from vaultlib.film import Trial, output
from vaultlib.segments import JOINT_NAMES

__all__ = ["EXPORTS", "write_trc", "write_csv", "write_mot", "export_trial"]

EXPORTS = ("trc", "csv", "mot")


def _new(path, force: bool) -> Path:
    path = Path(path)
    if os.path.lexists(path) and not force:
        raise FileExistsError(
            f"{path} exists: nothing is overwritten; remove it, pick -o or pass force=True "
            "(command line: --force)"
        )
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def _write(path: Path, lines: list[str], force: bool) -> Path:
    return output.write_text(path, "\n".join(lines) + "\n", force=force)


def write_trc(trial: Trial, path, *, force: bool = False) -> Path:
    """The joints as TRC markers (mm; X forward, Y up, Z = 0); returns the path written."""
    path = _new(path, force)
    n, p = trial.n_frames, len(JOINT_NAMES)
    mm = np.zeros((n, p, 3))
    mm[..., :2] = trial.joints * 1000.0
    rate = repr(float(trial.fps))  # every digit: the reader takes DataRate as the frame rate
    lines = [
        f"PathFileType\t4\t(X/Y/Z)\t{path.name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
        "\tOrigNumFrames",
        f"{rate}\t{rate}\t{n}\t{p}\tmm\t{rate}\t{trial.frames[0]}\t{n}",
        "Frame#\tTime\t" + "\t".join(f"{m}\t\t" for m in JOINT_NAMES).rstrip("\t"),
        "\t\t" + "\t".join(f"X{k + 1}\tY{k + 1}\tZ{k + 1}" for k in range(p)),
        "",
    ]
    for r in range(n):
        cells = [str(int(trial.frames[r])), repr(float(trial.time[r]))]
        cells += [repr(float(v)) for v in mm[r].ravel()]
        lines.append("\t".join(cells))
    return _write(path, lines, force)


def write_csv(trial: Trial, path, *, force: bool = False) -> Path:
    """One row a frame: frame, time_s, then x, y of each joint (m); returns the path."""
    path = _new(path, force)
    head = ["frame", "time_s"] + [f"{j}_{a}_m" for j in JOINT_NAMES for a in "xy"]
    lines = [",".join(head)]
    for r in range(trial.n_frames):
        values = [repr(float(v)) for v in trial.joints[r].ravel()]
        lines.append(",".join([str(int(trial.frames[r])), repr(float(trial.time[r]))] + values))
    return _write(path, lines, force)


def write_mot(trial: Trial, path, *, force: bool = False) -> Path:
    """x1..x7 as an OpenSim ``.mot``: x1, x2 in m, x3..x7 in degrees; returns the path."""
    path = _new(path, force)
    q = kinematics.joints_to_q(trial.joints)
    # unwrapped along time, column by column, so that a relative angle crossing +-180 degrees
    # goes on (181, 182...) instead of jumping by 360 degrees between two rows
    # (over the rows where it is known: a NaN would spread to every later row)
    for k in range(2, q.shape[1]):
        known = np.isfinite(q[:, k])
        q[known, k] = np.unwrap(q[known, k])
    q[:, 2:] = np.degrees(q[:, 2:])
    cols = ["time"] + [f"x{k}" for k in range(1, 8)]
    lines = [path.name, "version=1", f"nRows={trial.n_frames}", f"nColumns={len(cols)}",
             "inDegrees=yes", "endheader", "\t".join(cols)]  # fmt: skip
    for r in range(trial.n_frames):
        lines.append("\t".join(repr(float(v)) for v in (trial.time[r], *q[r])))
    return _write(path, lines, force)


def export_trial(trial: Trial, directory, *, to: str, force: bool = False) -> Path:
    """Write ``trial`` as ``DIRECTORY/<name>.<to>`` (``to`` one of :data:`EXPORTS`).

    ``force`` replaces an existing file. The file name comes from the trial's ``name``, which
    must be a plain name (:func:`vaultlib.film.output.plain_name`).
    """
    writers = {"trc": write_trc, "csv": write_csv, "mot": write_mot}
    if to not in writers:
        raise ValueError(f"to must be one of {EXPORTS}, got {to!r}")
    name = output.plain_name(f"{trial.name}.{to}", source=f"trial {trial.name!r}")
    return writers[to](trial, Path(directory) / name, force=force)
