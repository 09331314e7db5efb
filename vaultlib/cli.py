"""Command line: ``vaultbook`` or ``python -m vaultlib`` (import, check, assess, book).

Exit codes: 0 success, 1 bad data (the message says what is wrong), 2 bad usage. User errors
print ``error: ...`` on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import warnings
from pathlib import Path

from vaultlib import __version__, film, importers
from vaultlib.constants import HORSE_HEIGHT
from vaultlib.film.checks import EVENT_NAMES, TrialFormatError
from vaultlib.importers.formats import DLC_PCUTOFF

REPO = Path(__file__).resolve().parent.parent
RUNNER = subprocess.run  # replaced in tests: book never builds there

DESCRIPTION = "Import a digitized vault, check and assess trials, rebuild the book on them."
EPILOG = """examples:
  vaultbook import kinovea.csv --units cm --mass 68.9 --horse-end-x 3.6 -o mytrials
  vaultbook import dlc.csv --fps 250 --scale 0.004 --origin 120,700 --mass 55 \\
      --horse-end-x 3.6 --joint wrist=hand --events 120,142,223 -o mytrials
  vaultbook check mytrials
  vaultbook assess mytrials --cutoff 6
  vaultbook book --data mytrials
The events are frame numbers; without --events they are suggested from the kinematics (check
them with --plot events.png). See the book's pages "Your own film" and "Troubleshooting"."""


def _numbers(text: str, n: int | None, what: str, kind=float) -> list:
    try:
        values = [kind(v) for v in text.replace(";", ",").split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what}: expected numbers separated by commas") from None
    if n is not None and len(values) != n:
        raise argparse.ArgumentTypeError(f"{what}: expected {n} numbers, got {text!r}")
    return values


def _joint(text: str) -> tuple[str, str]:
    joint, sep, name = text.partition("=")
    if not sep or not joint.strip() or not name.strip():
        raise argparse.ArgumentTypeError(
            f"--joint: expected JOINT=NAME, e.g. wrist=Hand; got {text!r}"
        )
    return joint.strip(), name.strip()


def parser() -> argparse.ArgumentParser:
    """The argument parser (also used to document the command line)."""
    p = argparse.ArgumentParser(
        prog="vaultbook",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"vaultlib {__version__}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    imp = sub.add_parser(
        "import",
        help="a digitizing tool's export -> a trial directory",
        description="Read a Kinovea, Tracker, DLTdv or DeepLabCut export and "
        "write it as a trial (NAME.csv + NAME.json) in the public format.",
    )
    imp.add_argument("export", type=Path, help="the tool's export file")
    imp.add_argument("-o", "--output", type=Path, default=Path("."), help="output directory")
    imp.add_argument("--format", default="auto", choices=("auto",) + importers.FORMATS)
    imp.add_argument(
        "--joint",
        type=_joint,
        action="append",
        default=[],
        metavar="JOINT=NAME",
        help="map a joint to the tool's point name (repeat), e.g. wrist=Hand",
    )
    imp.add_argument("--fps", type=float, help="frame rate (frames/s)")
    imp.add_argument("--time-unit", choices=("s", "ms", "frames"), help="Kinovea time column")
    imp.add_argument("--units", choices=("m", "cm", "mm", "pixel"), help="coordinate unit")
    imp.add_argument("--scale", type=float, help="metres per pixel")
    imp.add_argument(
        "--scale-from",
        type=lambda s: _numbers(s, 5, "--scale-from"),
        metavar="X1,Y1,X2,Y2,METRES",
        help="scale from two image points a known distance apart",
    )
    imp.add_argument(
        "--origin",
        type=lambda s: _numbers(s, 2, "--origin"),
        metavar="X,Y",
        help="floor origin in the file's units (default 0,0)",
    )
    y = imp.add_mutually_exclusive_group()
    y.add_argument(
        "--y-down", dest="y_down", action="store_true", default=None, help="image y grows downwards"
    )
    y.add_argument("--y-up", dest="y_down", action="store_false", help="y grows upwards")
    imp.add_argument(
        "--events",
        type=lambda s: _numbers(s, 3, "--events", int),
        metavar="HC,TO,LD",
        help="frames of hand contact, take-off, landing",
    )
    imp.add_argument("--mass", type=float, required=True, help="gymnast's mass (kg)")
    imp.add_argument(
        "--lengths",
        type=lambda s: _numbers(s, 5, "--lengths"),
        metavar="L1,..,L5",
        help="segment lengths (m); default: from the film",
    )
    imp.add_argument(
        "--horse-height",
        type=float,
        default=HORSE_HEIGHT,
        help=f"height of the horse (m), default {HORSE_HEIGHT}",
    )
    imp.add_argument(
        "--horse-end-x",
        type=float,
        required=True,
        help="x (m, converted axes) of the horse's far end",
    )
    imp.add_argument("--fill-gaps", type=int, metavar="N", help="interpolate gaps <= N frames")
    imp.add_argument(
        "--likelihood",
        type=float,
        default=DLC_PCUTOFF,
        help="DeepLabCut likelihood threshold",
    )
    imp.add_argument("--camera", type=int, default=1, help="DLTdv camera number")
    imp.add_argument("--name", help="trial name (default: the export's file name)")
    imp.add_argument("--plot", type=Path, help="save a plot of the events to this image file")

    chk = sub.add_parser("check", help="validate the trials of a directory")
    chk.add_argument("directory", type=Path)
    ass = sub.add_parser("assess", help="print Table III.1 for each trial of a directory")
    ass.add_argument("directory", type=Path)
    ass.add_argument("--cutoff", type=float, default=6.0, help="Butterworth cut-off (Hz)")
    bk = sub.add_parser("book", help="rebuild the whole book on the trials of a directory")
    bk.add_argument("--data", type=Path, required=True, help="trial directory")
    return p


def _import(args) -> int:
    scale = args.scale
    if args.scale_from is not None:
        if scale is not None:
            raise ValueError("give --scale or --scale-from, not both")
        x1, y1, x2, y2, length = args.scale_from
        scale = importers.scale_from_length((x1, y1), (x2, y2), length)
    units = args.units or ("pixel" if scale is not None else None)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        trial = importers.import_trial(
            args.export,
            format=args.format,
            mapping=dict(args.joint) or None,
            fps=args.fps,
            units=units,
            scale=scale,
            origin=args.origin,
            y_down=args.y_down,
            events=args.events,
            fill_gaps=args.fill_gaps,
            mass=args.mass,
            lengths=args.lengths or "from film",
            name=args.name,
            time_unit=args.time_unit,
            horse={"height_m": args.horse_height, "end_x_m": args.horse_end_x},
            likelihood=args.likelihood,
            camera=args.camera,
        )
    for w in caught:
        print(f"warning: {w.message}", file=sys.stderr)
    csv_path, json_path = film.save_trial(trial, args.output)
    info = trial.meta["import"]
    print(f"read {args.export} ({info['tool']}): {trial.n_frames} frames at {trial.fps:g} fps")
    print("joints: " + ", ".join(f"{j}={n}" for j, n in info["joints"].items()))
    frames = trial.meta["events"]
    how = "given" if info["events"] == "given" else "suggested: confirm them, e.g. with --plot"
    print(f"events ({how}): " + ", ".join(f"{k}={frames[k]}" for k in EVENT_NAMES))
    for gap in trial.meta.get("gaps_filled", []):
        print(f"filled {gap['joint']}: frames {gap['frames']}")
    print(f"wrote {csv_path} and {json_path}")
    if args.plot is not None:
        _plot(trial, args.plot)
        print(f"plotted the events to {args.plot}")
    return 0


def _plot(trial, path: Path) -> None:
    os.environ.setdefault("MPLBACKEND", "Agg")  # a file, never a window
    from vaultlib.importers import events
    from vaultlib.views.plotting import plot_events

    body = film.body_for(trial)
    found = events.suggest_events(trial.time, trial.joints, fps=trial.fps, body=body)
    fig = plot_events(trial.time, trial.events, evidence=found["evidence"], joints=trial.joints)
    fig.savefig(path, dpi=100)


def _check(directory: Path) -> int:
    """Print each trial's status; return the number of bad trials (raise if none found)."""
    if not directory.is_dir():
        raise FileNotFoundError(f"trial directory not found: {directory}")
    paths = sorted(directory.glob("*.json"))
    if not paths:
        raise FileNotFoundError(f"no trial metadata (*.json) in {directory}")
    bad = 0
    for path in paths:
        try:
            trial = film.load_trial(path)
        except (TrialFormatError, ValueError, FileNotFoundError) as err:
            bad += 1
            print(f"FAIL {path.name}: {err}")
            continue
        ev = ", ".join(f"{k}={trial.meta['events'][k]}" for k in EVENT_NAMES)
        print(f"ok   {path.name}: {trial.n_frames} frames at {trial.fps:g} fps; {ev}")
    return bad


def _assess(directory: Path, cutoff: float) -> int:
    import pandas as pd

    from vaultlib import assessment

    trials = film.load_trials(directory)
    table = pd.DataFrame({t.name: assessment.assess(t, cutoff=cutoff) for t in trials})
    table.insert(0, "unit", [assessment.UNITS[v] for v in table.index])
    print(f"Table III.1 variables, Butterworth cut-off {cutoff:g} Hz")
    print(table.to_string(float_format=lambda v: f"{v:.3f}"))
    return 0


def book_command(data: Path) -> tuple[list[str], dict, Path]:
    """(command, environment, working directory) that rebuild the book on ``data``."""
    env = {**os.environ, film.ENV_VAR: str(Path(data).resolve())}
    return ["make", "book"], env, REPO


def _book(data: Path) -> int:
    bad = _check(data)
    if bad:
        raise ValueError(f"{bad} trial(s) of {data} do not load; fix them before building")
    cmd, env, cwd = book_command(data)
    print(f"building the book on {env[film.ENV_VAR]}: {' '.join(cmd)} (in {cwd})")
    return RUNNER(cmd, env=env, cwd=cwd, check=False).returncode


def main(argv=None) -> int:
    """Run the command line; returns the exit code (0 ok, 1 bad data, 2 bad usage)."""
    try:
        args = parser().parse_args(argv)
    except SystemExit as stop:  # argparse: --help (0) or a usage error (2)
        return int(stop.code or 0)
    try:
        if args.command == "import":
            return _import(args)
        if args.command == "check":
            return 1 if _check(args.directory) else 0
        if args.command == "assess":
            return _assess(args.directory, args.cutoff)
        return _book(args.data)
    except (TrialFormatError, ValueError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
