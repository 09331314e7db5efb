"""Command line: ``vaultbook`` or ``python -m vaultlib`` (import, check, assess, export, optimize,
book).

Exit codes: 0 success, 1 bad data or files (the message says what is wrong and where), 2 bad
usage, 3 an internal error (a bug: the one-line message asks for a report; ``--debug`` shows the
traceback). Errors print ``error: ...`` on stderr, never a traceback; warnings ``warning: ...``
(each once; a trial's doubt once per ``import``). Every command that writes
(``import``, ``assess -o``, ``export``, ``optimize``) checks its targets before any work and
writes through :mod:`vaultlib.film.output`: never over an input (even with ``--force``), over an
existing file only with ``--force``, whole or not at all, replacing a symbolic link instead of
following it; ``check`` reports every trial
of the directory, whatever fails.
"""

from __future__ import annotations

import argparse
import os
import sys
import warnings
from collections.abc import Callable
from pathlib import Path

from vaultlib import __version__
from vaultlib.constants import HORSE_HEIGHT

# Building the parser, --help and a usage error import nothing heavy: numpy, pandas and scipy
# come with vaultlib's packages, imported by the command that runs (and by the arguments of
# the command being parsed: a subcommand's arguments are added when it is chosen, _Commands).

REPO = Path(__file__).resolve().parent.parent
ISSUES = "https://github.com/vaultbook/vaultbook/issues"  # where internal errors are reported
INTERNAL_ERROR = 3  # exit code of an unexpected exception (a bug), after 1 (data) and 2 (usage)
PLOT_SUFFIXES = (".png", ".pdf", ".svg", ".jpg", ".jpeg")  # --plot formats (matplotlib)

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


def __getattr__(name: str):
    """``cli.film``, ``cli.importers``, ``cli.squad``: the packages, imported on first use."""
    if name == "film":
        from vaultlib import film

        return film
    if name == "importers":
        from vaultlib import importers

        return importers
    if name == "squad":
        from vaultlib import squad

        return squad
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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


def _unit(text: str) -> str:
    from vaultlib.importers.unit_names import canonical_units

    try:
        return canonical_units(text)
    except ValueError as err:
        raise argparse.ArgumentTypeError(f"--units: {err}") from None


class _Commands(argparse._SubParsersAction):
    """Subcommands whose arguments are added when the command is chosen.

    Each command is registered with its name and help (all that ``vaultbook --help`` and a
    usage error show) and a function that adds its arguments, called once, when the command
    is parsed or its help asked for; that function imports what the arguments need (the
    importers' formats, the export formats), so that building the parser imports none of it.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._pending: dict[str, Callable[[argparse.ArgumentParser], None]] = {}

    def add_command(
        self, name: str, add_arguments: Callable[[argparse.ArgumentParser], None], **kwargs
    ) -> argparse.ArgumentParser:
        """Register ``name`` now and its arguments, ``add_arguments(subparser)``, for later."""
        self._pending[name] = add_arguments
        return self.add_parser(name, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        add_arguments = self._pending.pop(values[0], None)
        if add_arguments is not None:  # an unknown name falls through to argparse's error
            add_arguments(self._name_parser_map[values[0]])
        super().__call__(parser, namespace, values, option_string)


def parser() -> argparse.ArgumentParser:
    """The argument parser (also used to document the command line).

    Building it imports none of numpy, pandas or scipy: each command's arguments are added when
    that command is parsed (:class:`_Commands`).
    """
    p = argparse.ArgumentParser(
        prog="vaultbook",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"vaultlib {__version__}")
    p.add_argument("--debug", action="store_true", help="show the traceback of an internal error")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND", action=_Commands)
    sub.add_command(
        "import",
        _import_arguments,
        help="a digitizing tool's export -> a trial directory",
        description="Read a Kinovea, Tracker, DLTdv, DeepLabCut (CSV or .h5), TRC or C3D "
        "export and "
        "write it as a trial (NAME.csv + NAME.json) in the public format.",
    )
    sub.add_command("check", _check_arguments, help="validate the trials of a directory")
    sub.add_command(
        "assess",
        _assess_arguments,
        help="Table III.1 of each trial of one or more directories",
    )
    sub.add_command("export", _export_arguments, help="write trials as TRC, CSV or OpenSim .mot "
                    "files", description="Write each trial of DIR for another tool: the joints "
                    "as TRC markers (mm, X forward, Y up, Z = 0) or CSV columns (m), or x1..x7 "
                    "as an OpenSim .mot (x1, x2 in m, angles in degrees).")  # fmt: skip
    sub.add_command("optimize", _optimize_arguments, help="the individualized optimization of "
                    "each gymnast", description="One optimization (multistart) a gymnast: a "
                    "directory, or a 'subject' key in the metadata; rows to -o (.csv or .json). "
                    "Exit 1 if any gymnast failed. Progress on stderr.")  # fmt: skip
    sub.add_command(
        "book",
        _book_arguments,
        help="rebuild the whole book on the trials of a directory",
        description="Check the trials, execute every chapter on them (one per core at a "
        "time), then run this environment's jupyter-book on the book. The HTML goes to OUTPUT "
        "(default "
        "DATA/_book), never to the repository's _build; nothing is installed. Exit code 1 "
        "if a trial does not load or a chapter fails (one line per failed chapter).",
    )
    return p


def _import_arguments(imp: argparse.ArgumentParser) -> None:
    from vaultlib import importers
    from vaultlib.film.checks import DIRECTIONS
    from vaultlib.film.plausibility import SKIP_CHECKS
    from vaultlib.importers.formats import DLC_PCUTOFF

    imp.add_argument("export", type=Path, help="the tool's export file")
    imp.add_argument("-o", "--output", type=Path, default=Path("."), help="output directory")
    imp.add_argument(
        "--force", action="store_true", help="replace an existing trial (or plot) of that name"
    )
    imp.add_argument(
        "--direction",
        choices=DIRECTIONS,
        default=DIRECTIONS[0],
        help="which way the gymnast runs along the file's x axis (right-to-left mirrors x)",
    )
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
    imp.add_argument(
        "--units",
        type=_unit,
        help="coordinate unit: m, cm, mm or pixel (also px, pixels, millimetres...)",
    )
    imp.add_argument(
        "--plane",
        metavar="FU",
        help="3-D files (TRC, C3D): the file's forward then up axis, e.g. XY, or --plane=-ZY",
    )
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
    imp.add_argument(
        "--skip-check",
        dest="skip_checks",
        action="append",
        default=[],
        choices=SKIP_CHECKS,
        metavar="CHECK",
        help="override a plausibility check you know better than (repeat): "
        + ", ".join(SKIP_CHECKS)
        + "; recorded in the trial's 'skip_checks'",
    )
    imp.add_argument("--name", help="trial name (default: the export's file name)")
    imp.add_argument("--plot", type=Path, help="save a plot of the events to this image file")


def _check_arguments(chk: argparse.ArgumentParser) -> None:
    chk.add_argument("directory", type=Path)


def _assess_arguments(ass: argparse.ArgumentParser) -> None:
    ass.add_argument("directory", type=Path, nargs="+")
    ass.add_argument("--cutoff", type=float, default=6.0, help="Butterworth cut-off (Hz)")
    ass.add_argument(
        "--format",
        choices=("table", "csv", "json"),
        default=None,
        help="output layout (default: from -o's extension, else table)",
    )
    ass.add_argument("-o", "--output", type=Path, help="write the table to this file")
    ass.add_argument("--force", action="store_true", help="replace an existing -o file")


def _export_arguments(exp: argparse.ArgumentParser) -> None:
    from vaultlib.importers.writers import EXPORTS

    exp.add_argument("directory", type=Path)
    exp.add_argument("--to", choices=EXPORTS, required=True)
    exp.add_argument("-o", "--output", type=Path, required=True, help="output directory")
    exp.add_argument("--force", action="store_true", help="replace existing exported files")


def _optimize_arguments(opt: argparse.ArgumentParser) -> None:
    from vaultlib.squad import LIMITS

    opt.add_argument("directory", type=Path, nargs="+")
    opt.add_argument("-o", "--output", type=Path, required=True, help=".csv or .json file")
    opt.add_argument("--force", action="store_true", help="replace an existing -o file")
    opt.add_argument("--jobs", type=int, default=1, help="parallel workers (loky processes)")
    opt.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler's address")
    opt.add_argument("--seed", type=int, default=0, help="seed (each gymnast derives its own)")
    opt.add_argument("--starts", type=int, default=8, help="starts of each multistart")
    opt.add_argument("--maxiter", type=int, default=100, help="iterations per local stage")
    opt.add_argument(
        "--limits",
        type=int,
        default=LIMITS,
        metavar="N",
        help="report the N limits that hold each optimum back (0: none)",
    )


def _book_arguments(bk: argparse.ArgumentParser) -> None:
    bk.add_argument("--data", type=Path, required=True, help="trial directory")
    bk.add_argument(
        "-o", "--output", type=Path, help="folder for the HTML book (default: DATA/_book)"
    )


def _import(args) -> int:
    from vaultlib import film, importers
    from vaultlib.film import output
    from vaultlib.film.checks import DIRECTIONS, EVENT_NAMES
    from vaultlib.film.save import check_new_file, trial_paths

    if args.plot is not None and args.plot.suffix.lower() not in PLOT_SUFFIXES:
        raise ValueError(f"--plot {args.plot}: the file must end in one of {PLOT_SUFFIXES}")
    if args.output.exists() and not args.output.is_dir():
        raise NotADirectoryError(f"-o {args.output} is a file; -o names the output directory")
    scale = args.scale
    if args.scale_from is not None:
        if scale is not None:
            raise ValueError("give --scale or --scale-from, not both")
        x1, y1, x2, y2, length = args.scale_from
        scale = importers.scale_from_length((x1, y1), (x2, y2), length)
    units = args.units or ("pixel" if scale is not None else None)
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
        plane=args.plane,
        direction=args.direction,
        skip_checks=args.skip_checks,
    )
    csv_path, json_path = trial_paths(trial, args.output)
    for path in (csv_path, json_path):
        check_new_file(path, overwrite=args.force, inputs=[args.export])
    if args.plot is not None:
        output.check_output(args.plot, force=args.force, inputs=[args.export])
    csv_path, json_path = film.save_trial(trial, args.output, overwrite=args.force)
    info = trial.meta["import"]
    print(f"read {args.export} ({info['tool']}): {trial.n_frames} frames at {trial.fps:g} fps")
    print("joints: " + ", ".join(f"{j}={n}" for j, n in info["joints"].items()))
    frames = trial.meta["events"]
    how = "given" if info["events"] == "given" else "suggested: confirm them, e.g. with --plot"
    print(f"events ({how}): " + ", ".join(f"{k}={frames[k]}" for k in EVENT_NAMES))
    for gap in trial.meta.get("gaps_filled", []):
        print(f"filled {gap['joint']}: frames {gap['frames']}")
    if args.direction != DIRECTIONS[0]:
        print(f"note: x mirrored ({args.direction} film), recorded in 'converted_from'")
    print(f"wrote {csv_path} and {json_path}")
    if args.plot is not None:
        _plot(trial, args.plot, force=args.force, inputs=[args.export])
        print(f"plotted the events to {args.plot}")
    return 0


def _plot(trial, path: Path, *, force: bool, inputs) -> None:
    os.environ.setdefault("MPLBACKEND", "Agg")  # a file, never a window
    from vaultlib import film
    from vaultlib.film import output
    from vaultlib.importers import events
    from vaultlib.views.plotting import plot_events
    from vaultlib.views.style import DPI

    body = film.body_for(trial)
    found = events.suggest_events(trial.time, trial.joints, fps=trial.fps, body=body)
    fig = plot_events(trial.time, trial.events, evidence=found["evidence"], joints=trial.joints)
    with output.replacing(path, force=force, inputs=inputs) as tmp:  # whole or not at all
        fig.savefig(tmp, dpi=DPI)  # the book's 2x: sharp on a phone, 9 pt text at 9 px


def _check(directory: Path) -> int:
    """Print each trial's status, whatever fails; return the number of bad trials (raise if
    the directory holds none)."""
    if not directory.is_dir():
        raise FileNotFoundError(f"trial directory not found: {directory}")
    paths = sorted(p for p in directory.glob("*.json") if not p.name.startswith("."))
    if not paths:
        raise FileNotFoundError(f"no trial metadata (*.json) in {directory}")
    from vaultlib import film
    from vaultlib.film.checks import EVENT_NAMES, TrialFormatError

    bad, names = 0, {}
    for path in paths:
        try:
            trial = film.load_trial(path)
            if trial.name in names:
                raise TrialFormatError(
                    f"trial name {trial.name!r} is also the name of {names[trial.name]}; each "
                    "trial needs its own 'name'"
                )
        except Exception as err:  # every file is reported, whatever goes wrong with one
            bad += 1
            print(f"FAIL {path.name}: {_message(err)}")
            continue
        names[trial.name] = path.name
        ev = ", ".join(f"{k}={trial.meta['events'][k]}" for k in EVENT_NAMES)
        print(f"ok   {path.name}: {trial.n_frames} frames at {trial.fps:g} fps; {ev}")
    return bad


def _message(err: BaseException) -> str:
    """One line (or a few) for an error: the data's message, or an internal error's report."""
    if isinstance(err, ValueError):  # a TrialFormatError too (its subclass)
        return str(err)
    if isinstance(err, OSError):
        where = f"{err.filename}: " if err.filename is not None else ""
        return f"{where}{err.strerror}" if err.strerror else str(err)
    return (
        f"internal error ({type(err).__name__}: {err}); please report it with the command at "
        f"{ISSUES} (rerun with --debug to see the traceback)"
    )


def _book(data: Path, output: Path | None) -> int:
    from vaultlib import bookbuild

    bad = _check(data)
    if bad:
        raise ValueError(f"{bad} trial(s) of {data} do not load; fix them before building")
    out = bookbuild.check_output(bookbuild.default_output(data) if output is None else output)
    print(f"building the book on {data.resolve()} into {out}", file=sys.stderr, flush=True)
    try:
        result = bookbuild.build_book(data, out)
    except RuntimeError as err:  # jupyter-book wrote no book at all
        print(f"error: {err}", file=sys.stderr)
        return 1
    for failure in result.failures:
        print(f"error: {failure}", file=sys.stderr)
    print(f"book: {result.index} (built in {result.seconds:.0f} s)")
    if not result.ok:
        print(f"error: {len(result.failures)} page(s) failed; the rest of the book is in {out}, "
              f"the build's whole log in {result.log}", file=sys.stderr)  # fmt: skip
        return 1
    return 0


class _WarningPrinter:
    """``warnings.showwarning`` of the command line: ``warning: MESSAGE`` on stderr, each once.

    A warning's text is printed as it is (it names its file), without Python's ``FILE:LINE:
    Category:`` prefix and source line. With ``one_trial`` (``import``: the export is checked,
    then the trial written from it, whose messages name the export, then the trial) a
    :class:`~vaultlib.film.plausibility.PlausibilityWarning` is one doubt whatever source it
    names: printed the first time only.
    """

    def __init__(self, *, one_trial: bool = False):
        self.one_trial = one_trial
        self.seen: set = set()

    def key(self, message) -> tuple:
        text = str(message)
        source = getattr(message, "source", None)
        if self.one_trial and source and text.startswith(f"{source}: "):
            return type(message).__name__, getattr(message, "check", None), text[len(source) :]
        return type(message).__name__, text

    def __call__(self, message, category, filename, lineno, file=None, line=None) -> None:
        key = self.key(message)
        if key not in self.seen:
            self.seen.add(key)
            print(f"warning: {message}", file=sys.stderr, flush=True)


def main(argv=None) -> int:
    """Run the command line; returns the exit code (0 ok, 1 bad data, 2 bad usage, 3 a bug)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    debug = "--debug" in argv  # anywhere on the line, before or after the command
    try:
        args = parser().parse_args([a for a in argv if a != "--debug"])
    except SystemExit as stop:  # argparse: --help (0) or a usage error (2)
        return int(stop.code or 0)
    with warnings.catch_warnings():  # Python's filters (or -W's) decide which are shown
        warnings.showwarning = _WarningPrinter(one_trial=args.command == "import")
        return _run(args, debug)


def _run(args, debug: bool) -> int:
    """Run the parsed command; errors become messages and exit codes (see :func:`main`)."""
    try:
        if args.command == "import":
            return _import(args)
        if args.command == "check":
            return 1 if _check(args.directory) else 0
        if args.command == "book":
            return _book(args.data, args.output)
        from vaultlib import squad

        return squad.run(args)  # assess, export, optimize: squad.COMMANDS
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except Exception as err:
        print(f"error: {_message(err)}", file=sys.stderr)
        data = isinstance(err, ValueError | OSError)  # TrialFormatError is a ValueError
        if not data and debug:
            import traceback

            traceback.print_exception(err)
        return 1 if data else INTERNAL_ERROR


if __name__ == "__main__":
    sys.exit(main())
