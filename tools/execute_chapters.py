"""Execute every chapter once per run, two at a time, for both the book build and nbval.

``make book`` and ``make test`` call this script before they build the book. Each chapter
``notebooks/NN_name.md`` is read as myst-nb reads it for the book and executed the way Jupyter
Book's ``execute_notebooks: force`` executes it (jupyter-cache's ``single_nb_execution``: the
notebook's kernel, working directory ``notebooks/``, the ``timeout`` and ``allow_errors`` of
``_config.yml``), ``--jobs`` chapters at a time, each in its own kernel. The results go to
``--out`` (default ``_build/executed``), which is deleted first, so nothing of an earlier run
(older code, other data) survives:

``cache/``
    a jupyter-cache holding the executed chapters. ``make`` builds the book with
    ``VAULTBOOK_EXECUTED`` naming it, and ``book/_ext/vaultbook_executed.py`` then renders these
    outputs instead of executing every chapter a second time.
``notebooks/NN_name.ipynb``
    the executed notebooks, which nbval compares with the stored references
    (``tools/nbval_executed.py``).
``shared/``
    results one chapter computes and a later one reuses (``vaultlib.optimize.shared``: the
    multistart search of chapter 4 that chapter 5 starts from), named by the kernels'
    ``VAULTBOOK_SHARED``. A chapter listed in :data:`AFTER` starts once the chapters it reuses
    have finished; if they fail, it would compute the same results itself.
``times.json``
    seconds per chapter, also printed on stderr; the next run starts the slowest first.

The kernels are given CurveZMQ keys by their kernel manager (``transport_encryption="auto"``:
the kernelspec ipykernel installs declares ``curve`` support); without them ipykernel 7 logs
"Kernel is running over TCP without encryption" into the build log for every chapter.

A cell that raises stops the run with the chapter's name and the traceback, as the ``-W`` build
would. ``VAULTBOOK_DATA`` reaches every chapter through the environment, as before.

Usage: ``python tools/execute_chapters.py [--jobs N] [--out DIR] [notebooks/NN_name.md ...]``
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

import nbformat
import yaml

from vaultlib.bookbuild import KERNEL_THREADS
from vaultlib.optimize.shared import SHARED_ENV

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
CONFIG = ROOT / "_config.yml"
DEFAULT_OUT = ROOT / "_build" / "executed"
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


def chapters(paths: list[str]) -> list[Path]:
    """The pages to execute: ``paths``, or every ``notebooks/*.md`` (chapters and summary)."""
    found = [Path(p).resolve() for p in paths] or sorted(NOTEBOOKS.glob("*.md"))
    for path in found:
        if path.suffix != ".md" or not path.is_file():
            raise FileNotFoundError(f"{path}: not a chapter source (notebooks/NN_name.md)")
    return found


def execute_settings(config: Path = CONFIG) -> dict:
    """``timeout`` (s) and ``allow_errors`` from the ``execute:`` section of ``_config.yml``."""
    execute = (yaml.safe_load(config.read_text()) or {}).get("execute", {})
    return {
        "timeout": execute.get("timeout", 30),  # Jupyter Book's defaults
        "allow_errors": bool(execute.get("allow_errors", False)),
    }


def _shown(path: Path) -> Path:
    return path.relative_to(ROOT) if path.is_relative_to(ROOT) else path


def read_chapter(path: Path):
    """The chapter as myst-nb reads it for the book (same cells, sources and metadata)."""
    from myst_nb.core.config import NbParserConfig
    from myst_nb.core.read import create_nb_reader
    from myst_parser.config.main import MdParserConfig

    text = path.read_text(encoding="utf-8")
    reader = create_nb_reader(str(path), MdParserConfig(), NbParserConfig(), text)
    if reader is None:
        raise ChapterError(f"{path}: not a MyST-markdown notebook (no jupytext top-matter)")
    return reader.read(text)


def execute_one(path: Path, settings: dict) -> tuple[str, float]:
    """Execute one chapter; return the executed notebook (JSON text) and its run time (s)."""
    from jupyter_cache.executors.utils import single_nb_execution
    from traitlets.config import Config

    for attempt in range(1, KERNEL_STARTS + 1):
        nb = read_chapter(path)
        try:
            result = single_nb_execution(
                nb,
                cwd=str(path.parent),
                timeout=settings["timeout"],
                allow_errors=settings["allow_errors"],
                meta_override=True,
                config=Config(KERNEL_CONFIG),
            )
            break
        except RuntimeError as err:  # the kernel, not a cell: cells' errors are in result.err
            if KERNEL_START_FAILED not in str(err) or attempt == KERNEL_STARTS:
                raise
            print(f"{_shown(path)}: its kernel did not start ({err}); starting another",
                  file=sys.stderr, flush=True)  # fmt: skip
    if result.err is not None:
        raise ChapterError(f"{_shown(path)}: execution failed\n{result.exc_string}")
    # The live explorer's widget state (tens of kB per page): the book loads no widget manager
    # and its static explorer is plain HTML, so nothing in the page would ever read it.
    nb.metadata.pop("widgets", None)
    return nbformat.writes(nb), result.time


def slowest_first(paths: list[Path], times_file: Path) -> list[Path]:
    """Order ``paths`` by the times of the previous run (slowest first), else last chapter first.

    Among equal times (none recorded), a chapter that another waits for (:data:`AFTER`)
    starts before the others.

    Only the order changes, never what is executed: on two cores the slowest chapter, started
    first, runs beside all the others.
    """
    try:
        previous = json.loads(times_file.read_text())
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


def run(paths: list[Path], *, out: Path, jobs: int) -> dict[str, float]:
    """Execute ``paths`` into a fresh ``out`` (see the module docstring); return the times (s)."""
    from jupyter_cache import get_cache

    order = slowest_first(paths, out / "times.json")
    settings = execute_settings()
    if out.exists():
        shutil.rmtree(out)
    (out / "notebooks").mkdir(parents=True)
    cache = get_cache(str(out / "cache"))
    times: dict[str, float] = {}
    start = time.perf_counter()
    print(f"executing {len(order)} chapter(s), {jobs} at a time", file=sys.stderr, flush=True)
    # inherited by every chapter's kernel: the run's shared folder, one BLAS thread
    kernel_env = {SHARED_ENV: str(out / "shared"), **KERNEL_THREADS}
    before = {name: os.environ.get(name) for name in kernel_env}
    os.environ.update(kernel_env)
    try:
        _execute_all(order, out=out, jobs=jobs, settings=settings, cache=cache, times=times)
    finally:
        for name, value in before.items():
            if value is None:
                del os.environ[name]
            else:
                os.environ[name] = value
    print(
        f"{len(paths)} chapter(s): {sum(times.values()):.1f} s of execution in "
        f"{time.perf_counter() - start:.1f} s",
        file=sys.stderr,
        flush=True,
    )
    (out / "times.json").write_text(json.dumps(times, indent=1) + "\n")
    return times


def _execute_all(order, *, out, jobs, settings, cache, times) -> None:
    """Run the chapters ``jobs`` at a time, each once the chapters it reuses have finished."""
    from jupyter_cache.base import CacheBundleIn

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
                if future.exception() is not None:
                    for other, _ in running.values():
                        other.cancel()
                    raise future.exception()
                finished.add(path.name)
                text, seconds = future.result()
                nb = nbformat.reads(text, as_version=4)
                nbformat.write(nb, out / "notebooks" / f"{path.stem}.ipynb")
                cache.cache_notebook_bundle(
                    CacheBundleIn(nb, str(path), data={"execution_seconds": seconds}),
                    check_validity=False,
                    overwrite=True,
                )
                times[path.name] = seconds
                print(f"{_shown(path)}: executed in {seconds:.1f} s", file=sys.stderr, flush=True)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("chapters", nargs="*", help="notebooks/NN_name.md (default: all)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")
    try:
        run(chapters(args.chapters), out=args.out.resolve(), jobs=args.jobs)
    except (ChapterError, FileNotFoundError) as err:
        print(err, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
