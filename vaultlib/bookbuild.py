"""Rebuild the whole book on a trial directory, into a folder of its own.

``vaultbook book --data DIR [-o OUT]`` calls :func:`build_book`: the ``jupyter-book`` of the
environment this runs in (the script beside ``sys.executable``) builds the repository's book
with ``VAULTBOOK_DATA=DIR``, so every chapter reads the trials of ``DIR``. Nothing is
installed and ``make`` is never called. The build happens in a temporary folder beside
``OUT`` (default ``DIR/_book``); its HTML then replaces ``OUT``, so the repository's own
``_build`` (the default book) is never touched, and a book that fails half-way never leaves a
half-written ``OUT``. ``OUT`` is replaced only if it is empty or a book this module wrote
(it holds the file :data:`MARKER`).

The chapters are executed first, all of them, :func:`jobs <build_book>` at a time (two on two
cores, like ``make book``) by :func:`vaultlib.execute.run` with ``VAULTBOOK_DATA=DIR``; then
``jupyter-book build`` renders those executions (``VAULTBOOK_EXECUTED``, as ``make book``).
Results that do not depend on the trials (the thesis's own Complex runs, its multistarts and
the solver comparison of chapter 4) are kept in the per-version store of
:mod:`vaultlib.optimize.shared` (``VAULTBOOK_CACHE``, default ``~/.cache/vaultbook``): the
first build computes them, the next ones read them. Every warning of the build is an error
(``-W``, as ``make book``), with ``--keep-going``; every chapter runs even when one stops.
:func:`chapter_failures` turns the build's log into one line per failed page: the exception
that stopped a chapter (its traceback is written to ``OUT/reports/PAGE.err.log``), a cell
that printed on stderr, or the first other warning.

The build is quiet: its whole log goes to ``OUT/build.log`` (:data:`LOG_NAME`, kept also when
the build wrote no book), and the terminal gets one line per executed chapter
(:func:`progress_line`).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from vaultlib import film
from vaultlib.execute import KERNEL_THREADS, Execution, chapters
from vaultlib.execute import run as execute_chapters
from vaultlib.optimize.shared import CACHE_ENV, default_cache

REPO = Path(__file__).resolve().parent.parent
MARKER = ".vaultbook-book"  # written into OUT: a folder build_book may replace
LOG_NAME = "build.log"  # the whole jupyter-book log, in OUT
EXECUTED_VAR = "VAULTBOOK_EXECUTED"  # make's pre-executed chapters (book/_ext): never used here
ANSI = re.compile(r"\x1b\[[0-9;]*m")
WARNING = re.compile(
    r"^(?P<doc>\S+?\.(?:md|ipynb|rst))(?::(?P<line>\d+))?: (?:WARNING|ERROR|CRITICAL): "
    r"(?P<message>.*?)(?: \[[\w.]+\])?$"
)
GENERAL = re.compile(r"^(?:WARNING|ERROR|CRITICAL): (?P<message>.*)$")
EXCEPTION = re.compile(r"^[A-Za-z_][\w.]*(?::\s|:?$)")  # "KeyError: 'x'", "AssertionError"


@dataclass(frozen=True)
class PageFailure:
    """One page of the book that did not build cleanly.

    Attributes
    ----------
    page : str
        The page, relative to the repository without suffix (``"notebooks/03_smoothing"``),
        or ``"(build)"`` for a warning that names no page.
    message : str
        One line: what went wrong.
    log : Path or None
        The traceback file of a chapter that stopped (``OUT/reports/...err.log``).
    """

    page: str
    message: str
    log: Path | None = None

    def __str__(self) -> str:
        where = f" (traceback: {self.log})" if self.log is not None else ""
        return f"{self.page}: {self.message}{where}"


@dataclass(frozen=True)
class BookBuild:
    """What :func:`build_book` did.

    Attributes
    ----------
    data : Path
        The trial directory the chapters read (absolute).
    out : Path
        The folder holding the HTML book (absolute).
    failures : tuple of PageFailure
        One per page that failed; empty when the book built cleanly.
    returncode : int
        The exit code of ``jupyter-book build``.
    seconds : float
        Wall time of the build (s).
    """

    data: Path
    out: Path
    failures: tuple[PageFailure, ...]
    returncode: int
    seconds: float

    @property
    def log(self) -> Path:
        """The build's whole log, ``out/build.log``."""
        return self.out / LOG_NAME

    @property
    def index(self) -> Path:
        """The book's front page, ``out/index.html``."""
        return self.out / "index.html"

    @property
    def ok(self) -> bool:
        """True when the build exited 0 and no page failed."""
        return self.returncode == 0 and not self.failures


def default_output(data) -> Path:
    """Where the book on ``data`` goes unless told: ``data/_book``."""
    return Path(data) / "_book"


def check_output(out, *, repo: Path = REPO) -> Path:
    """``out`` made absolute, after refusing a folder the build must not replace.

    Raises
    ------
    ValueError
        If ``out`` is a file, lies inside the repository's ``_build`` (the default book), or
        is a non-empty folder this module did not write (no :data:`MARKER` in it).
    """
    out = Path(out).resolve()
    build = (Path(repo) / "_build").resolve()
    if out == build or build in out.parents:
        raise ValueError(
            f"output {out} is inside the repository's _build, where the default book lives; "
            "choose another folder with -o"
        )
    if out.exists() and not out.is_dir():
        raise ValueError(f"output {out} is a file, not a folder; choose another with -o")
    if out.is_dir() and any(out.iterdir()) and not (out / MARKER).is_file():
        raise ValueError(
            f"output folder {out} is not empty and was not written by 'vaultbook book'; "
            "nothing is overwritten: choose another folder with -o, or empty it"
        )
    return out


def jupyter_book() -> Path:
    """The ``jupyter-book`` script of the running environment (beside ``sys.executable``).

    Raises
    ------
    FileNotFoundError
        If this environment has no ``jupyter-book`` (install requirements.txt into it).
    """
    name = "jupyter-book.exe" if os.name == "nt" else "jupyter-book"
    script = Path(sys.executable).parent / name
    if not script.is_file():
        raise FileNotFoundError(
            f"jupyter-book is not installed in this environment ({sys.prefix}): install the "
            "book's requirements there (pip install -r requirements.txt), then run again"
        )
    return script


def build_command(stage: Path, *, repo: Path = REPO, command=None) -> list[str]:
    """The ``jupyter-book build`` command line that writes into ``stage/_build/html``."""
    exe = [str(jupyter_book())] if command is None else list(command)
    return [*exe, "build", str(repo), "--path-output", str(stage), "-W", "-n", "--keep-going"]


def _last_exception(log: Path) -> str:
    """The last line of a traceback file that names an exception (ANSI colours removed)."""
    lines = [ANSI.sub("", x).strip() for x in log.read_text(errors="replace").splitlines()]
    found = [x for x in lines if EXCEPTION.match(x)]
    return found[-1] if found else "an error (see the traceback)"


def _page(doc: str, repo: Path) -> str:
    path = Path(doc)
    try:
        path = path.resolve().relative_to(Path(repo).resolve())
    except ValueError:
        pass
    return path.with_suffix("").as_posix()


def chapter_failures(lines, html: Path, *, repo: Path = REPO) -> tuple[PageFailure, ...]:
    """One :class:`PageFailure` per page named by the build's warnings, in order of pages.

    Parameters
    ----------
    lines : iterable of str
        The output of ``jupyter-book build`` (ANSI colours allowed).
    html : Path
        The built HTML folder; a stopped chapter's traceback is ``html/reports/PAGE.err.log``.
    repo : Path, keyword-only
        The book's source folder (pages are named relative to it).
    """
    pages: dict[str, list[str]] = {}
    for raw in lines:
        line = ANSI.sub("", raw).rstrip()
        m = WARNING.match(line)
        if m:
            pages.setdefault(_page(m["doc"], repo), []).append(m["message"])
            continue
        g = GENERAL.match(line)
        if g:
            pages.setdefault("(build)", []).append(g["message"])
    out = []
    for page, messages in pages.items():
        log = Path(html) / "reports" / f"{page}.err.log"
        stderr = [x for x in messages if x.startswith("stderr was found")]
        if log.is_file():
            out.append(PageFailure(page, f"stopped: {_last_exception(log)}", log))
        elif stderr:
            out.append(PageFailure(page, f"a cell printed on stderr ({stderr[0]})"))
        else:
            more = f" (and {len(messages) - 1} more warnings)" if len(messages) > 1 else ""
            out.append(PageFailure(page, messages[0] + more))
    return tuple(out)


def _install(html: Path, out: Path, data: Path) -> None:
    """Move the built ``html`` folder to ``out`` (replacing a book written here before)."""
    (html / MARKER).write_text(f"vaultbook book built on {data}\n")
    if out.exists():
        shutil.rmtree(out)
    html.rename(out)


def progress_line(page: str, seconds: float, failure: str | None) -> str:
    """The terminal's line for one executed chapter.

    ``"book: notebooks/04_optimization executed (61 s)"``, or ``stopped`` when a cell raised.
    """
    state = "executed" if failure is None else "stopped"
    return f"book: {page} {state} ({seconds:.0f} s)"


def build_book(
    data, out=None, *, repo: Path = REPO, command=None, echo=None, jobs: int | None = None,
    cache: Path | None = None,
) -> BookBuild:  # fmt: skip
    """Build the whole book on the trials of ``data`` into ``out``.

    Parameters
    ----------
    data : path
        A trial directory; every ``*.json`` trial in it must load
        (:func:`vaultlib.film.load_trials`).
    out : path, optional
        Output folder; default :func:`default_output` (``data/_book``). The HTML lands
        directly in it (``out/index.html``).
    repo : Path, keyword-only
        The book's source folder (this repository).
    command : list of str, optional, keyword-only
        The program to run instead of this environment's ``jupyter-book`` (tests).
    echo : file-like, optional, keyword-only
        Where the build's progress goes, one line per executed chapter (default
        ``sys.stderr``); the whole log goes to ``out/build.log``.
    jobs : int, optional, keyword-only
        Chapters executed at once (default: one per core).
    cache : Path, optional, keyword-only
        The per-version store of the results that do not depend on the trials (default
        :func:`vaultlib.optimize.shared.default_cache`).

    Returns
    -------
    BookBuild
        With ``failures`` empty and ``returncode`` 0 when every page built cleanly.

    Raises
    ------
    FileNotFoundError, vaultlib.film.TrialFormatError, ValueError
        Before anything is built: no such directory, no trial, a trial that does not load,
        an output folder that must not be replaced (:func:`check_output`) or that holds the
        trial directory.
    """
    data = Path(data).resolve()
    if not data.is_dir():
        raise FileNotFoundError(f"trial directory not found: {data}")
    film.load_trials(data)  # every trial must load before anything is built
    out = check_output(default_output(data) if out is None else out, repo=repo)
    if out == data or out in data.parents:
        raise ValueError(f"output folder {out} holds the trials of {data}; choose another with -o")
    echo = sys.stderr if echo is None else echo
    jobs = jobs or os.cpu_count() or 1
    cache = Path(default_cache() if cache is None else cache).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{out.name}-building-", dir=out.parent))
    start = time.perf_counter()
    lines: list[str] = []

    def report(path: Path, seconds: float, failure: str | None) -> None:
        shown_line = progress_line(_page(str(path), repo), seconds, failure)
        lines.append(shown_line + "\n" + (failure + "\n" if failure else ""))
        echo.write(shown_line + "\n")
        echo.flush()

    try:
        executed = stage / "executed"
        kernels = {
            film.ENV_VAR: str(data),  # every chapter reads these trials
            CACHE_ENV: str(cache),  # the thesis's own results, once per vaultlib version
            EXECUTED_VAR: None,  # outputs executed earlier (on other data) are never used
            "MPLBACKEND": None,  # a non-inline backend (Agg) in the kernels draws no figure
        }
        ran = execute_chapters(
            chapters([], notebooks=Path(repo) / "notebooks"), out=executed, jobs=jobs,
            keep_going=True, env=kernels, report=report,
        )  # fmt: skip
        env = {**os.environ, **KERNEL_THREADS, film.ENV_VAR: str(data)}
        env[EXECUTED_VAR] = str(executed / "cache")  # render these executions
        env.pop("MPLBACKEND", None)
        cmd = build_command(stage, repo=repo, command=command)
        pipe = dict(stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, errors="replace")
        with subprocess.Popen(cmd, cwd=repo, env=env, **pipe) as proc:
            for line in proc.stdout:
                lines.append(line)
        html = stage / "_build" / "html"
        if not (html / "index.html").is_file():
            out.mkdir(parents=True, exist_ok=True)  # a folder of this module's: the log only
            (out / MARKER).write_text(f"vaultbook book (failed) on {data}\n")
            (out / LOG_NAME).write_text("".join(lines))
            raise RuntimeError(
                f"jupyter-book build exited with code {proc.returncode} and wrote no book; "
                f"its log is {out / LOG_NAME}"
            )
        (html / LOG_NAME).write_text("".join(lines))
        first: dict[str, PageFailure] = {}  # a stopped chapter's own line before its warnings
        for failure in _stopped(ran, html, repo) + chapter_failures(lines, html, repo=repo):
            first.setdefault(failure.page, failure)
        failures = tuple(first[p] for p in sorted(first, key=lambda p: (p == "(build)", p)))
        if proc.returncode != 0 and not failures:
            code = f"jupyter-book exited with code {proc.returncode}"
            failures = (PageFailure("(build)", code),)
        _install(html, out, data)
    finally:
        shutil.rmtree(stage, ignore_errors=True)
    failures = tuple(
        PageFailure(f.page, f.message, out / f.log.relative_to(html)) if f.log else f
        for f in failures
    )
    return BookBuild(data, out, failures, proc.returncode, time.perf_counter() - start)


def _stopped(ran: Execution, html: Path, repo: Path) -> tuple[PageFailure, ...]:
    """One failure per chapter that stopped, its traceback written to ``html/reports``."""
    found = []
    for name, traceback in ran.failed.items():
        page = _page(str(Path(repo) / "notebooks" / name), repo)
        log = html / "reports" / f"{page}.err.log"
        log.parent.mkdir(parents=True, exist_ok=True)
        log.write_text(traceback)
        found.append(PageFailure(page, f"stopped: {_last_exception(log)}", log))
    return tuple(found)
