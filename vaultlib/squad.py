"""A squad in one command: assess every trial, and optimize each gymnast, of many directories.

Used by ``vaultbook assess DIR [DIR...]`` and ``vaultbook optimize DIR [DIR...]``.

* :func:`assess_many` assesses each trial (``*.json``) of the directories and keeps going past
  bad ones: one row a file, keyed by its path (two trials with the same name in two directories
  stay two rows), a ``status`` column (``ok`` or why it failed) and the Table III.1 variables.
* :func:`gymnasts` groups the trials by gymnast: the metadata's ``subject`` key when a trial has
  one, else its directory. :func:`optimize_squad` runs the individualized optimization of each
  gymnast (bounds from its trials, :func:`vaultlib.optimize.constraints.derive_bounds`, then
  :func:`vaultlib.optimize.multistart.multistart`) as independent tasks through joblib (``loky``
  processes, or a Dask cluster with ``scheduler=``). Each task's seed is derived from the
  command's seed and the gymnast's name alone, so the rows do not depend on the number of
  workers, their order or the backend; wall times are left out of the rows for that reason.
  Each row ends with the top :data:`LIMITS` limits of the gymnast's optimum
  (:func:`vaultlib.optimize.limiting_constraints`): the bounds that bind, and what relaxing
  each by 1 % bought when the optimum was searched again; :func:`limits_text` prints them.

Progress goes to stderr (tqdm), one step a finished gymnast.
"""

from __future__ import annotations

import json
import sys
import zlib
from pathlib import Path

import numpy as np
import pandas as pd

from vaultlib import film
from vaultlib.film import output as film_output
from vaultlib.film.checks import TrialFormatError

__all__ = ["trial_files", "assess_many", "gymnasts", "task_seed", "optimize_gymnast",
           "optimize_squad", "write_table", "limits_text", "LIMITS", "TAKEOFF"]  # fmt: skip

LIMITS = 3  # limits of each optimum that ``vaultbook optimize`` reports
# the take-off variables of each optimum's row (HCMTO, HVTO, VVTO, AHD, AMPSF, THC) and the
# flight they predict (HCM, DPSF, TPSF): Table IV.7's names and SI units
TAKEOFF = ("HCMTO", "VVTO", "HVTO", "AHD", "AMPSF", "THC", "HCM", "DPSF", "TPSF")
_ERRORS = (TrialFormatError, ValueError, FileNotFoundError, KeyError, OSError)


def trial_files(directories) -> list[Path]:
    """The trial metadata files (``*.json``) of each directory, in order, sorted within one."""
    paths = []
    for d in map(Path, directories):
        if not d.is_dir():
            raise FileNotFoundError(f"trial directory not found: {d}")
        found = sorted(d.glob("*.json"))
        if not found:
            raise FileNotFoundError(f"no trial metadata (*.json) in {d}")
        paths += found
    return paths


def _why(err: Exception) -> str:
    return f"error: {type(err).__name__}: {' '.join(str(err).split())}"


def assess_many(directories, *, cutoff: float = 6.0) -> pd.DataFrame:
    """Table III.1 of every trial of ``directories``, one row a file; bad trials kept as rows.

    Returns
    -------
    pandas.DataFrame
        Index ``file`` (the path as given); columns ``subject``, ``trial``, ``status``
        (``"ok"`` or ``"error: <type>: <message>"``), then the variables in
        :data:`vaultlib.assessment.UNITS` units (NaN for a failed trial).
    """
    from vaultlib import assessment

    rows = {}
    for path in trial_files(directories):
        row = {"subject": path.parent.name, "trial": path.stem, "status": "ok"}
        try:
            trial = film.load_trial(path)
            row["subject"] = str(trial.meta.get("subject", path.parent.name))
            row["trial"] = trial.name
            row.update(assessment.assess(trial, cutoff=cutoff).to_dict())
        except _ERRORS as err:
            row["status"] = _why(err)
        rows[str(path)] = row
    table = pd.DataFrame.from_dict(rows, orient="index")
    table.index.name = "file"
    return table


def gymnasts(directories) -> tuple[dict[str, list[Path]], dict[str, str]]:
    """({gymnast: trial files}, {file: why it failed to load}) of the directories.

    A gymnast is the ``subject`` of the metadata, else the directory's name.
    """
    groups: dict[str, list[Path]] = {}
    bad: dict[str, str] = {}
    for path in trial_files(directories):
        try:
            meta = json.loads(path.read_text(encoding="utf-8"))
            subject = meta["subject"] if "subject" in meta else path.parent.name
            if not isinstance(subject, str) or not subject.strip():
                raise ValueError(f"{path}: 'subject' must be a non-empty string, got {subject!r}")
        except (OSError, ValueError, AttributeError, TypeError) as err:
            bad[str(path)] = _why(err)
            continue
        groups.setdefault(subject, []).append(path)
    return groups, bad


def task_seed(seed: int, subject: str) -> int:
    """The seed of one gymnast's task: from the command's seed and the name alone."""
    ss = np.random.SeedSequence([int(seed), zlib.crc32(subject.encode("utf-8"))])
    return int(ss.generate_state(1, dtype=np.uint32)[0])


def optimize_gymnast(subject: str, paths, *, seed: int, starts: int, maxiter: int,
                     formulation: str = "physical", cutoff: float = 6.0,
                     limits: int = LIMITS) -> dict:  # fmt: skip
    """One gymnast's individualized optimization, as one row (never raises on bad data).

    The problem is the gymnast's own (:meth:`vaultlib.optimize.PushoffProblem.from_trials`: the
    bounds, inputs and body of its trials). The row holds J, the penalties, the contact time, the
    runs, the 43 variables (``x``, JSON) and the take-off a coach reads with the flight it
    predicts (:data:`TAKEOFF`, Table IV.7's names and SI units). With ``limits`` > 0 the row
    ends with the top limits of the optimum (:func:`vaultlib.optimize.limiting_constraints`,
    verified): ``limit_k`` (the reader's
    name), ``limit_k_table``, ``limit_k_gain_cm`` (verified) and ``limit_k_predicted_cm``
    for k = 1..limits, empty where fewer bind.
    """
    from vaultlib.optimize.limits import limiting_constraints
    from vaultlib.optimize.multistart import multistart
    from vaultlib.optimize.pushoff import PushoffProblem

    own = task_seed(seed, subject)
    row = {"subject": subject, "files": ";".join(str(p) for p in paths), "seed": own,
           "starts": int(starts), "status": "ok"}  # fmt: skip
    trials, failed = [], []
    for p in paths:
        try:
            trials.append(film.load_trial(p))
        except _ERRORS as err:
            failed.append(f"{p}: {_why(err)}")
    if failed:
        row["status"] = "error: trial(s) do not load: " + " | ".join(failed)
        return row
    try:
        problem = PushoffProblem.from_trials(trials, formulation=formulation, cutoff=cutoff)
        ib = problem.individual
        result = multistart(problem, starts=starts, seed=own, maxiter=maxiter)
        top = limiting_constraints(result, top=limits) if limits > 0 else None
    except _ERRORS + (ArithmeticError, RuntimeError) as err:
        row["status"] = _why(err)
        return row
    best = result.best
    row.update({
        "best_trial": ib.best_trial, "J": float(best.j_full), "penalties": float(best.j_penalties),
        "t_c_s": float(best.t_c), "reached": int(result.n_reached),
        # the take-off a coach reads (Table IV.7's variables, SI units) and the predicted flight
        **{k: float(best.table[k]) for k in TAKEOFF},
        "runs_status": ";".join(str(s) for s in result.runs["status"]),
        "x": json.dumps([float(v) for v in best.x]),
    })  # fmt: skip
    for k in range(1, limits + 1):
        there = top is not None and k <= len(top)
        lim = top.iloc[k - 1] if there else {}
        row[f"limit_{k}"] = lim["constraint"] if there else ""
        row[f"limit_{k}_table"] = lim["table"] if there else ""
        row[f"limit_{k}_gain_cm"] = float(lim["verified_gain_cm"]) if there else np.nan
        row[f"limit_{k}_predicted_cm"] = float(lim["predicted_gain_cm"]) if there else np.nan
    return row


def limits_text(table: pd.DataFrame) -> str:
    """One line a gymnast: its top limits and what relaxing each by 1 % bought (cm)."""
    lines = []
    for subject, row in table.iterrows():
        names = sorted(c for c in row.index if c.startswith("limit_") and c[6:].isdigit())
        parts = [f"{row[c]} ({row[c + '_table']}) +{row[c + '_gain_cm']:.2f} cm"
                 for c in names if isinstance(row[c], str) and row[c]]  # fmt: skip
        if row.get("status") == "ok":
            lines.append(f"{subject}: " + ("; ".join(parts) if parts else "no limit binds"))
    return "\n".join(lines)


def optimize_squad(directories, *, jobs: int = 1, seed: int = 0, starts: int = 8,
                   maxiter: int = 100, scheduler: str | None = None, progress: bool = True,
                   formulation: str = "physical",
                   limits: int = LIMITS) -> pd.DataFrame:  # fmt: skip
    """One row a gymnast: the optimization of each, ``jobs`` at a time (see the module).

    Parameters
    ----------
    directories : sequence of path-like
        Trial directories (one a gymnast, or ``subject`` keys in the metadata).
    jobs : int, keyword-only
        joblib workers (loky processes); 1 runs in this process.
    seed, starts, maxiter : int, keyword-only
        The command's seed (each gymnast's own is :func:`task_seed`), starts and iterations
        per stage of each multistart.
    limits : int, keyword-only
        Top limits of each optimum to report (:func:`optimize_gymnast`); 0: none.
    scheduler : str, keyword-only
        Address of a Dask scheduler (``tcp://host:8786``): the tasks go there through joblib's
        ``dask`` backend (needs the ``parallel`` extra).
    progress : bool, keyword-only
        A tqdm bar on stderr.
    """
    try:
        import joblib
        from tqdm import tqdm
    except ImportError:
        raise ImportError("vaultbook optimize needs joblib and tqdm: pip install "
                          "'vaultlib[parallel]'") from None  # fmt: skip
    if int(jobs) != jobs or jobs < 1:
        raise ValueError(f"jobs: must be a positive integer, got {jobs!r}")
    groups, bad = gymnasts(directories)
    names = sorted(groups)
    calls = [joblib.delayed(optimize_gymnast)(s, groups[s], seed=seed, starts=starts,
                                              maxiter=maxiter, formulation=formulation,
                                              limits=limits)
             for s in names]  # fmt: skip
    bar = tqdm(total=len(names), desc="gymnasts", file=sys.stderr, disable=not progress)
    rows = []
    if scheduler is not None:
        client = _dask_client(scheduler)
        try:
            with joblib.parallel_config(backend="dask"):
                run = joblib.Parallel(n_jobs=-1, return_as="generator")
                for row in run(calls):
                    rows.append(row)
                    bar.update()
        finally:
            client.close()
    else:
        run = joblib.Parallel(n_jobs=int(jobs), backend="loky", return_as="generator")
        for row in run(calls):
            rows.append(row)
            bar.update()
    bar.close()
    for path, why in bad.items():
        rows.append({"subject": Path(path).parent.name, "files": path, "status": why})
    table = pd.DataFrame(rows).set_index("subject")
    return table


def _dask_client(address: str):
    try:
        from dask.distributed import Client
    except ImportError:
        raise ImportError(
            "--scheduler needs dask.distributed: pip install 'vaultlib[parallel]'"
        ) from None
    return Client(address)


def write_table(table: pd.DataFrame, output, *, format: str | None = None,
                force: bool = False, inputs=()) -> str:  # fmt: skip
    """Write ``table`` to ``output`` (``.csv`` or ``.json``; None: return it as text).

    The file is written whole or not at all by :func:`vaultlib.film.output.write_text`: an
    existing file only with ``force``, never one of ``inputs`` (files or trial directories).
    """
    kind = format or (Path(output).suffix.lstrip(".").lower() if output else "table")
    if kind == "csv":
        text = table.to_csv()
    elif kind == "json":
        text = table.reset_index().to_json(orient="records", indent=1, double_precision=15)
    elif kind == "table":
        text = table.to_string(float_format=lambda v: f"{v:.3f}")
    else:
        raise ValueError(f"output format must be table, csv or json, got {kind!r} ({output})")
    if output is not None:
        text_out = text + ("" if text.endswith("\n") else "\n")
        film_output.write_text(output, text_out, force=force, inputs=inputs)
    return text


COMMANDS = ("assess", "export", "optimize")


def _export(args) -> int:
    """``export``: every target checked (and its name confined to -o) before any is written."""
    from vaultlib.importers.writers import export_trial

    trials = film.load_trials(args.directory)
    inputs = [args.directory]
    targets = []
    for trial in trials:
        source = trial.meta.get("source", {}).get("json", trial.name)
        name = film_output.plain_name(f"{trial.name}.{args.to}", source=source, what="'name'")
        targets.append(args.output / name)
    if args.output.exists() and not args.output.is_dir():
        raise NotADirectoryError(f"-o {args.output} is a file; -o names the output directory")
    args.output.mkdir(parents=True, exist_ok=True)
    for target in targets:
        film_output.check_output(target, force=args.force, inputs=inputs)
    for trial, target in zip(trials, targets, strict=True):
        with film_output.replacing(target, force=args.force, inputs=inputs) as tmp:
            export_trial(trial, tmp.parent, to=args.to)  # writes tmp: the target's own name
        print(f"wrote {target}")
    return 0


def run(args) -> int:
    """Run ``assess``, ``export`` or ``optimize``; exit code 1 if any trial or gymnast failed.

    Each output is checked before any work (:func:`vaultlib.film.output.check_output`): an
    input or a file inside an input trial directory is refused even with ``--force``.
    """
    if args.command == "export":
        return _export(args)
    inputs = list(args.directory)
    if args.command == "assess":
        from vaultlib import assessment

        if args.output is not None:
            film_output.check_output(args.output, force=args.force, inputs=inputs)
        table = assess_many(args.directory, cutoff=args.cutoff)
        failed = int((table["status"] != "ok").sum())
        fmt = args.format or (args.output.suffix.lstrip(".").lower() if args.output else "table")
        if fmt == "table":
            units = {k: v for k, v in assessment.UNITS.items() if k in table.columns}
            print(f"Table III.1 variables, Butterworth cut-off {args.cutoff:g} Hz; units: "
                  + ", ".join(f"{k} {v}" for k, v in units.items()))  # fmt: skip
        text = write_table(table, args.output, format=fmt, force=args.force, inputs=inputs)
        if args.output is None:
            print(text)
        else:
            print(f"wrote {len(table)} row(s) to {args.output}")
    else:
        if args.output.suffix.lower() not in (".csv", ".json"):
            raise ValueError(f"-o must end in .csv or .json, got {args.output}")
        film_output.check_output(args.output, force=args.force, inputs=inputs)  # before search
        table = optimize_squad(args.directory, jobs=args.jobs, seed=args.seed,
                               starts=args.starts, maxiter=args.maxiter,
                               scheduler=args.scheduler, limits=args.limits)  # fmt: skip
        write_table(table, args.output, force=args.force, inputs=inputs)
        failed = int((table["status"] != "ok").sum())
        print(f"wrote {len(table)} gymnast(s) to {args.output}")
        if args.limits > 0:
            print("what limits each optimum (relaxed by 1 % of its width, re-optimized):")
            print(limits_text(table))
    if failed:
        print(f"error: {failed} row(s) failed; see the status column", file=sys.stderr)
    return 1 if failed else 0
