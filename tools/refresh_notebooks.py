"""Write each chapter's reference notebook from its MyST-markdown source.

``notebooks/NN_name.md`` (jupytext "myst" format) is the chapter people read, edit and review,
and the file the book lists. ``notebooks/NN_name.ipynb`` is generated from it, only by this
script: its stored outputs are nbval's reference. After changing vaultlib or a chapter, run
``make notebooks`` (all chapters) or ``make notebooks NB=notebooks/NN_name.md`` and commit
the ``.md`` with its ``.ipynb``.

For each chapter the script reads the ``.md`` with jupytext, executes it (nbclient, kernel
``python3``, working directory ``notebooks/``), strips the metadata that changes on every run
(execution timestamps, widget state), gives every cell an id derived from its type and source
(an unchanged cell keeps its id when others change), and writes the ``.ipynb`` with nbformat.

So that re-running on unchanged sources writes identical files, a cell whose new outputs
differ from the stored ones only in what is volatile keeps the stored outputs: memory
addresses in reprs and widget model ids (any cell), and digits, with the column alignment
that depends on their count, in the cells nbval is told to ignore (``# NBVAL_IGNORE_OUTPUT``
or the ``nbval-ignore-output`` tag: the wall-clock timings). ``--fresh`` writes every output
from the new run. ``tests/test_notebook_sync.py`` checks that every ``.md`` and its
``.ipynb`` hold the same cells, with these ids.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import re
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import jupytext
import nbformat
from nbclient import NotebookClient

from vaultlib.execute import KERNEL_THREADS
from vaultlib.optimize.shared import CACHE_ENV, SHARED_ENV

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = ROOT / "notebooks"
TIMEOUT = 600  # seconds per cell; chapter 4's optimization is the slowest (about a minute)
ID_LENGTH = 8  # hex digits of a cell id (nbformat allows 1-64 of [a-zA-Z0-9-_])
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
KERNELSPEC = {"display_name": "Python 3", "language": "python", "name": "python3"}
MEMORY_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+>")  # <pandas...Styler at 0x7f...>
DIGITS = re.compile(r"[0-9]+")
SPACES = re.compile(r"(?:\\n|\s)+")  # whitespace and escaped newlines in the JSON text
IGNORE_OUTPUT = ("# NBVAL_IGNORE_OUTPUT", "nbval-ignore-output")


def _digest(*parts: str, length: int) -> str:
    return hashlib.sha256("\0".join(parts).encode()).hexdigest()[:length]


def cell_ids(cells) -> list[str]:
    """Deterministic ids: a short hash of cell type and source.

    The n-th repeat of an identical cell (same type and source) hashes its occurrence number
    too, so duplicates get distinct ids; an unchanged cell keeps its id when other cells
    change, are added or are removed (unless they are copies of it placed before it).
    """
    seen: Counter[tuple[str, str]] = Counter()
    ids: list[str] = []
    for cell in cells:
        key = (cell["cell_type"], cell["source"])
        ids.append(_digest(*key, str(seen[key]), length=ID_LENGTH))
        seen[key] += 1
    if len(set(ids)) != len(ids):  # a hash collision between different cells: never seen
        ids = [_digest(i, str(n), length=ID_LENGTH) for n, i in enumerate(ids)]
    return ids


def assign_ids(nb) -> None:
    """Replace the (random) cell ids of ``nb`` by :func:`cell_ids`."""
    nb.nbformat, nb.nbformat_minor = 4, max(5, nb.get("nbformat_minor", 5))
    for cell, cell_id in zip(nb.cells, cell_ids(nb.cells), strict=True):
        cell["id"] = cell_id


def strip_volatile(nb) -> None:
    """Remove the metadata that changes on every run: execution timestamps, widget state."""
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
        cell.metadata.pop("collapsed", None)
    nb.metadata.pop("widgets", None)
    jupytext_meta = {
        key: value
        for key, value in nb.metadata.get("jupytext", {}).items()
        if key not in ("text_representation", "formats")
    }
    if jupytext_meta:
        nb.metadata["jupytext"] = jupytext_meta
    else:
        nb.metadata.pop("jupytext", None)
    nb.metadata["kernelspec"] = dict(KERNELSPEC)
    nb.metadata["language_info"] = {"name": "python"}


def ignores_output(cell) -> bool:
    """Whether nbval is told not to compare this cell's outputs."""
    return IGNORE_OUTPUT[0] in cell["source"] or IGNORE_OUTPUT[1] in cell.metadata.get("tags", [])


def _volatile_masked(cell) -> str:
    """The cell's outputs as text with volatile parts masked (see the module docstring)."""
    outputs = copy.deepcopy(cell.get("outputs", []))
    for output in outputs:
        output.pop("execution_count", None)
        view = output.get("data", {}).get(WIDGET_VIEW)
        if view:
            view.pop("model_id", None)
    text = MEMORY_ADDRESS.sub(" at 0x>", json.dumps(outputs, sort_keys=True))
    if ignores_output(cell):  # digits and the alignment that follows their count
        text = SPACES.sub(" ", DIGITS.sub("0", text))
    return text


def keep_stable_outputs(nb, stored) -> int:
    """Give unchanged cells of ``nb`` the ``stored`` outputs where only volatile parts differ.

    Cells are matched by id (type and source). Returns the number of cells that kept theirs.
    """
    old = {cell["id"]: cell for cell in stored.cells if cell["cell_type"] == "code"}
    kept = 0
    for cell in nb.cells:
        previous = old.get(cell["id"]) if cell["cell_type"] == "code" else None
        if previous is None or cell["outputs"] == previous["outputs"]:
            continue
        if _volatile_masked(cell) == _volatile_masked(previous):
            cell["outputs"] = copy.deepcopy(previous["outputs"])
            for output in cell["outputs"]:
                if "execution_count" in output:
                    output["execution_count"] = cell["execution_count"]
            kept += 1
    return kept


def source_of(path: Path) -> Path:
    """The ``.md`` source of a chapter given as ``NN_name.md``, ``NN_name.ipynb`` or ``NN_name``."""
    source = Path(path).with_suffix(".md")
    if not source.is_file():
        raise FileNotFoundError(f"{source}: no MyST-markdown source for chapter {path}")
    return source


def build(source: Path):
    """Read ``source`` (a jupytext MyST-markdown chapter), execute it, return the notebook."""
    nb = jupytext.read(source)
    NotebookClient(
        nb, timeout=TIMEOUT, kernel_name="python3", resources={"metadata": {"path": str(NOTEBOOKS)}}
    ).execute()
    assign_ids(nb)
    strip_volatile(nb)
    return nb


def refresh(path: Path, *, fresh: bool = False) -> float:
    """Write the chapter's ``.ipynb`` from its ``.md``; return the time it took (s)."""
    source = source_of(path)
    target = source.with_suffix(".ipynb")
    start = time.perf_counter()
    nb = build(source)
    if target.is_file() and not fresh:
        keep_stable_outputs(nb, nbformat.read(target, as_version=4))
    nbformat.validate(nb)
    nbformat.write(nb, target)
    return time.perf_counter() - start


def main(argv: list[str]) -> int:
    fresh = "--fresh" in argv
    args = [a for a in argv if a != "--fresh"]
    paths = [Path(a) for a in args] or sorted(NOTEBOOKS.glob("*.md"))
    total = 0.0
    # the chapters of this run share their searches (vaultlib.optimize.shared) through a
    # folder that lives as long as the run; in order, chapter 5 reads chapter 4's
    with tempfile.TemporaryDirectory(prefix="vaultbook-shared-") as shared:
        os.environ[SHARED_ENV] = shared
        os.environ.update(KERNEL_THREADS)  # as tools/execute_chapters.py: one BLAS thread
        os.environ.pop(CACHE_ENV, None)  # the references: every result computed by this run
        for path in paths:
            seconds = refresh(path, fresh=fresh)
            total += seconds
            target = source_of(path).with_suffix(".ipynb")
            print(f"{target}: executed in {seconds:.1f} s", file=sys.stderr, flush=True)
    print(f"{len(paths)} chapter(s) in {total:.1f} s", file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
