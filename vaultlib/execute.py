"""Execute the book's chapters once, two at a time, for the book build and for nbval.

``make book``, ``make test`` (through ``tools/execute_chapters.py``) and ``vaultbook book``
(:mod:`vaultlib.bookbuild`) call :func:`run` before they build the book. Each chapter
``notebooks/NN_name.md`` is read as myst-nb reads it for the book (:func:`read_chapter`: its
reader is the only part of myst-nb imported here) and executed the way Jupyter Book's
``execute_notebooks: force`` executes it (jupyter-cache's ``single_nb_execution``: the
notebook's kernel, working directory ``notebooks/``, the ``timeout`` and ``allow_errors`` of
``_config.yml``), ``jobs`` chapters at a time, each in its own kernel. The results go to
``out``, which is deleted first, so nothing of an earlier run (older code, other data)
survives:

``cache/``
    a jupyter-cache holding the executed chapters. The book is then built with
    ``VAULTBOOK_EXECUTED`` naming it, and ``book/_ext/vaultbook_executed.py`` renders these
    outputs instead of executing every chapter a second time.
``notebooks/NN_name.ipynb``
    the executed notebooks, which nbval compares with the stored references
    (``tools/nbval_executed.py``).
``shared/``
    results one chapter computes and a later one reuses (:mod:`vaultlib.optimize.shared`: the
    multistart search of chapter 4 that chapter 5 starts from), named by the kernels'
    ``VAULTBOOK_SHARED``. A chapter listed in :data:`AFTER` starts once the chapters it reuses
    have finished; if they fail, it would compute the same results itself.
``times.json``
    seconds per chapter; the next run starts the slowest first.

The kernels are given CurveZMQ keys by their kernel manager (``transport_encryption="auto"``:
the kernelspec ipykernel installs declares ``curve`` support); without them ipykernel 7 logs
"Kernel is running over TCP without encryption" into the build log for every chapter. They use
one BLAS thread (:data:`KERNEL_THREADS`).

A cell that raises stops its chapter. By default the run stops too, naming the chapter with
its traceback (:class:`ChapterError`); with ``keep_going=True`` the other chapters still run,
the stopped one is cached as far as it ran, and :class:`Execution` lists it.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from pathlib import Path
from types import SimpleNamespace

from vaultlib.optimize.shared import SHARED_ENV

__all__ = [
    "AFTER",
    "KERNEL_THREADS",
    "ChapterError",
    "Execution",
    "chapters",
    "execute_one",
    "execute_settings",
    "read_chapter",
    "ready",
    "run",
    "slowest_first",
]

REPO = Path(__file__).resolve().parent.parent
NOTEBOOKS = REPO / "notebooks"
CONFIG = REPO / "_config.yml"
# The chapters' kernels use one BLAS thread: a threaded product rounds differently with the
# number of threads (chapter 4's glued match of Table IV.7 moved by 2e-12 between one and two
# OpenBLAS threads), so without this a book's numbers, and nbval against the stored outputs,
# would depend on the machine's cores; the products are small, so more threads only wait.
KERNEL_THREADS = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
# Passed to every NotebookClient: the kernel manager provisions CurveZMQ keys for kernels whose
# kernelspec declares support (ipykernel's does), so the kernel's transport is encrypted.
KERNEL_CONFIG = {"KernelManager": {"transport_encryption": "auto"}}
# A kernel binds the TCP ports its manager found free a moment before; another process (a
# test's kernel, a Dask cluster) can take one in between ("Address already in use") and the
# kernel dies before it replies. Nothing of the chapter has run then: it is started again.
KERNEL_START_FAILED = "Kernel died before replying to kernel_info"
KERNEL_STARTS = 3
# chapter -> the chapters whose shared results it reads (started only after they finish)
AFTER = {"05_simulation.md": ("04_optimization.md",)}


class ChapterError(RuntimeError):
    """A chapter failed to execute; the message names it and carries the traceback."""


@dataclass(frozen=True)
class Execution:
    """What :func:`run` did.

    Attributes
    ----------
    times : dict of str to float
        Seconds of execution per chapter file name (``"04_optimization.md"``), failed ones too.
    failed : dict of str to str
        Chapter file name -> the traceback of the cell that stopped it (``keep_going`` only).
    seconds : float
        Wall time of the whole run (s).
    """

    times: dict[str, float]
    failed: dict[str, str] = field(default_factory=dict)
    seconds: float = 0.0


def _book_tools() -> SimpleNamespace:
    """The book's packages this module runs on (the ``book`` extra, ``requirements.txt``)."""
    try:
        import nbformat
        import yaml
        from jupyter_cache import get_cache
        from jupyter_cache.base import CacheBundleIn
        from jupyter_cache.executors import utils
        from myst_nb.core.config import NbParserConfig
        from myst_nb.core.read import create_nb_reader
        from myst_parser.config.main import MdParserConfig
        from traitlets.config import Config
    except ImportError as err:
        raise ImportError(
            f"executing the chapters needs the book's packages ({err.name} is missing): "
            "pip install -r requirements.txt, or the 'book' extra of vaultlib"
        ) from err
    return SimpleNamespace(
        nbformat=nbformat, yaml=yaml, get_cache=get_cache, CacheBundleIn=CacheBundleIn,
        executor=utils, NbParserConfig=NbParserConfig, create_nb_reader=create_nb_reader,
        MdParserConfig=MdParserConfig, Config=Config,
    )  # fmt: skip


def chapters(paths: list[str], *, notebooks: Path = NOTEBOOKS) -> list[Path]:
    """The pages to execute: ``paths``, or every ``notebooks/*.md`` (chapters and summary)."""
    found = [Path(p).resolve() for p in paths] or sorted(Path(notebooks).glob("*.md"))
    for path in found:
        if path.suffix != ".md" or not path.is_file():
            raise FileNotFoundError(f"{path}: not a chapter source (notebooks/NN_name.md)")
    return found


def execute_settings(config: Path = CONFIG) -> dict:
    """``timeout`` (s) and ``allow_errors`` from the ``execute:`` section of ``_config.yml``."""
    execute = (_book_tools().yaml.safe_load(Path(config).read_text()) or {}).get("execute", {})
    return {
        "timeout": execute.get("timeout", 30),  # Jupyter Book's defaults
        "allow_errors": bool(execute.get("allow_errors", False)),
    }


def shown(path: Path) -> str:
    """``path`` relative to the repository when it lies inside it."""
    path = Path(path)
    return str(path.relative_to(REPO) if path.is_relative_to(REPO) else path)


def read_chapter(path: Path):
    """The chapter as myst-nb reads it for the book (same cells, sources and metadata)."""
    t = _book_tools()
    text = Path(path).read_text(encoding="utf-8")
    reader = t.create_nb_reader(str(path), t.MdParserConfig(), t.NbParserConfig(), text)
    if reader is None:
        raise ChapterError(f"{path}: not a MyST-markdown notebook (no jupytext top-matter)")
    return reader.read(text)


def execute_one(path: Path, settings: dict) -> tuple[str, float, str | None]:
    """Execute one chapter.

    Returns
    -------
    tuple
        The executed notebook (JSON text; up to the cell that stopped it), its run time (s),
        and the traceback of that cell (None when every cell ran).
    """
    t = _book_tools()
    for attempt in range(1, KERNEL_STARTS + 1):
        nb = read_chapter(path)
        try:
            result = t.executor.single_nb_execution(
                nb,
                cwd=str(Path(path).parent),
                timeout=settings["timeout"],
                allow_errors=settings["allow_errors"],
                meta_override=True,
                config=t.Config(KERNEL_CONFIG),
            )
            break
        except RuntimeError as err:  # the kernel, not a cell: cells' errors are in result.err
            if KERNEL_START_FAILED not in str(err) or attempt == KERNEL_STARTS:
                raise
            print(f"{shown(path)}: its kernel did not start ({err}); starting another",
                  file=sys.stderr, flush=True)  # fmt: skip
    # The live explorer's widget state (tens of kB per page): the book loads no widget manager
    # and its static explorer is plain HTML, so nothing in the page would ever read it.
    nb.metadata.pop("widgets", None)
    failure = None if result.err is None else result.exc_string
    return t.nbformat.writes(nb), result.time, failure


def slowest_first(paths: list[Path], times_file: Path) -> list[Path]:
    """Order ``paths`` by the times of the previous run (slowest first), else last chapter first.

    Among equal times (none recorded), a chapter that another waits for (:data:`AFTER`)
    starts before the others.

    Only the order changes, never what is executed: on two cores the slowest chapter, started
    first, runs beside all the others.
    """
    try:
        previous = json.loads(Path(times_file).read_text())
    except (OSError, ValueError):
        previous = {}
    rank = {p: -float(previous.get(p.name, 0.0)) for p in paths}
    # without times (a fresh clone), a chapter others wait for (AFTER) goes first
    awaited = {name for names in AFTER.values() for name in names}
    return sorted(reversed(paths), key=lambda p: (rank[p], p.name not in awaited))


def ready(waiting: list[Path], finished: set[str], running: set[str]) -> Path | None:
    """The first of ``waiting`` whose :data:`AFTER` chapters are neither waiting nor running."""
    pending = {p.name for p in waiting} | running
    for path in waiting:
        if not (set(AFTER.get(path.name, ())) & pending - finished):
            return path
    return None


def _default_report(path: Path, seconds: float, failure: str | None) -> None:
    state = "executed" if failure is None else "stopped"
    print(f"{shown(path)}: {state} in {seconds:.1f} s", file=sys.stderr, flush=True)


def run(
    paths: list[Path],
    *,
    out: Path,
    jobs: int,
    keep_going: bool = False,
    env: Mapping[str, str | None] | None = None,
    report: Callable[[Path, float, str | None], None] | None = None,
    times_file: Path | None = None,
) -> Execution:
    """Execute ``paths`` into a fresh ``out`` (see the module docstring).

    Parameters
    ----------
    paths : list of Path
        The chapter sources (``notebooks/NN_name.md``).
    out : Path, keyword-only
        The run's folder, deleted first.
    jobs : int, keyword-only
        Chapters executed at once, each in its own kernel.
    keep_going : bool, keyword-only
        Run every chapter even when one stops (listed in :attr:`Execution.failed`); else raise.
    env : mapping, optional, keyword-only
        More environment variables for the kernels (None removes one), on top of the run's
        shared folder and :data:`KERNEL_THREADS`; this process's environment is restored after.
    report : callable, optional, keyword-only
        Called as ``report(path, seconds, traceback_or_None)`` when a chapter finishes
        (default: one line on stderr).
    times_file : Path, optional, keyword-only
        The previous run's times, read to start the slowest chapter first (default
        ``out/times.json``); this run's are written to ``out/times.json``.

    Raises
    ------
    ChapterError
        A chapter stopped (unless ``keep_going``); the message names it, with the traceback.
    """
    out = Path(out)
    order = slowest_first(paths, out / "times.json" if times_file is None else times_file)
    settings = execute_settings()
    if out.exists():
        shutil.rmtree(out)
    (out / "notebooks").mkdir(parents=True)
    cache = _book_tools().get_cache(str(out / "cache"))
    execution = Execution(times={})
    start = time.perf_counter()
    # inherited by every chapter's kernel: the run's shared folder, one BLAS thread
    kernel_env = {SHARED_ENV: str(out / "shared"), **KERNEL_THREADS, **(env or {})}
    before = {name: os.environ.get(name) for name in kernel_env}
    _set_environment(kernel_env)
    try:
        _execute_all(order, out=out, jobs=jobs, settings=settings, cache=cache,
                     execution=execution, keep_going=keep_going,
                     report=report or _default_report)  # fmt: skip
    finally:
        _set_environment(before)
    (out / "times.json").write_text(json.dumps(execution.times, indent=1) + "\n")
    return Execution(execution.times, execution.failed, time.perf_counter() - start)


def _set_environment(values: Mapping[str, str | None]) -> None:
    for name, value in values.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value


def _execute_all(order, *, out, jobs, settings, cache, execution, keep_going, report) -> None:
    """Run the chapters ``jobs`` at a time, each once the chapters it reuses have finished."""
    t = _book_tools()
    waiting, running, finished = list(order), {}, set()
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        while waiting or running:
            while len(running) < jobs and (path := ready(waiting, finished, set(running))):
                waiting.remove(path)
                running[path.name] = (pool.submit(execute_one, path, settings), path)
            if not running:
                raise ChapterError(f"AFTER has a cycle among {[p.name for p in waiting]}")
            done, _ = wait([f for f, _ in running.values()], return_when=FIRST_COMPLETED)
            for future in done:
                path = next(p for f, p in running.values() if f is future)
                del running[path.name]
                if future.exception() is None:
                    text, seconds, failure = future.result()
                else:  # the kernel itself (not a cell) could not run the chapter
                    text, seconds, failure = None, 0.0, repr(future.exception())
                if failure is not None and not keep_going:
                    for other, _ in running.values():
                        other.cancel()
                    raise ChapterError(f"{shown(path)}: execution failed\n{failure}")
                finished.add(path.name)
                execution.times[path.name] = seconds
                if failure is not None:
                    execution.failed[path.name] = failure
                if text is not None:
                    nb = t.nbformat.reads(text, as_version=4)
                    t.nbformat.write(nb, out / "notebooks" / f"{path.stem}.ipynb")
                    cache.cache_notebook_bundle(
                        t.CacheBundleIn(nb, str(path), data={"execution_seconds": seconds}),
                        check_validity=False,
                        overwrite=True,
                    )
                report(path, seconds, failure)
