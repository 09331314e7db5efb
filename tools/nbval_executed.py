"""pytest plugin: nbval's checks on the chapters, with numbers compared at their precision.

Two changes to nbval, everything else unchanged (the same collection, cell markers and tags,
sanitizer, failure reports):

- **Numbers.** When nbval's exact comparison of a cell's outputs fails, ``nbval_numbers``
  compares the same sanitized outputs number by number: glued values within their tolerance
  kind (``views.report.TOLERANCES``), full-precision numbers within round-off, shown numbers to
  one unit of their last written digit, counts not at all, every other character exactly
  (the module states the rule). If it finds no difference the cell passes; otherwise nbval's
  report gains its reasons. This holds with or without ``--nbval-executed``.
- **Executed once.** ``make test`` executes every chapter once (``tools/execute_chapters.py``)
  and both the book build and nbval use that execution. With ``--nbval-executed DIR``, a cell's
  new outputs come not from a kernel that nbval starts but from a replay of the notebook
  ``DIR/notebooks/NN_name.ipynb`` executed in this run, which sends nbval the kernel messages
  (streams, display data, results, errors, then idle) that produced its outputs. The executed
  notebook must hold exactly the reference's code cells, in order; otherwise the chapter fails
  with a message saying so. Without the option nbval executes the notebooks itself.

Load it with ``PYTHONPATH=tools pytest -p nbval_executed --nbval ...`` (the Makefile does).
"""

from __future__ import annotations

import uuid
from collections import deque
from pathlib import Path
from queue import Empty

import nbformat
import nbval_numbers
import pytest
from nbval.plugin import IPyNbCell, IPyNbFile


def pytest_addoption(parser):
    parser.getgroup("nbval").addoption(
        "--nbval-executed",
        metavar="DIR",
        default=None,
        help="compare with the notebooks executed into DIR/notebooks (tools/execute_chapters.py) "
        "instead of executing them again",
    )


class NumericNbCell(IPyNbCell):
    """nbval's cell, whose outputs failing the exact comparison get a number-by-number one."""

    def compare_outputs(self, test, ref, skip_compare=None) -> bool:
        if super().compare_outputs(test, ref, skip_compare):
            return True
        reasons = nbval_numbers.compare_outputs(
            ref, test, skip=skip_compare or self.parent.skip_compare, sanitize=self.sanitize
        )
        if reasons is None:  # only digits that are not shown, within their tolerance
            self.comparison_traceback = []
            return True
        cc = self.colors
        self.comparison_traceback.append(
            f"{cc.OKBLUE}Compared number by number (tools/nbval_numbers.py):{cc.FAIL}"
        )
        self.comparison_traceback.extend(f"  {line}" for line in reasons.splitlines())
        self.comparison_traceback.append(cc.ENDC)
        return False


class NumericNbFile(IPyNbFile):
    """nbval's notebook collector, whose cells are :class:`NumericNbCell`."""

    def collect(self):
        for cell in super().collect():
            yield NumericNbCell.from_parent(
                self, name=cell.name, cell_num=cell.cell_num, cell=cell.cell, options=cell.options
            )


class ReplayKernel:
    """The part of nbval's ``RunningKernel`` that nbval's cells use, fed by executed cells."""

    def __init__(self, cells: list, path: Path):
        self._cells = deque(cells)
        self._path = path
        self._messages: deque = deque()
        self._alive = True

    def is_alive(self) -> bool:
        return self._alive

    def execute_cell_input(self, source: str, allow_stdin=None) -> str:
        # a cell nbval skips (NBVAL_SKIP) is never sent: pass over executed cells until the one
        # with this source
        while self._cells and self._cells[0].source != source:
            self._cells.popleft()
        if not self._cells:
            raise RuntimeError(f"{self._path}: no executed cell with the source\n{source}")
        cell = self._cells.popleft()
        msg_id = uuid.uuid4().hex
        parent = {"msg_id": msg_id}
        for output in cell.outputs:
            kind = output.output_type
            if kind == "stream":
                content = {"name": output.name, "text": output.text}
            elif kind in ("display_data", "execute_result"):
                content = {"data": output.data, "metadata": output.get("metadata", {})}
                if kind == "execute_result":
                    content["execution_count"] = output.execution_count
            elif kind == "error":
                content = {k: output[k] for k in ("ename", "evalue", "traceback")}
            else:
                raise RuntimeError(f"{self._path}: unknown output type {kind!r}")
            self._messages.append({"msg_type": kind, "content": content, "parent_header": parent})
        self._messages.append(
            {"msg_type": "status", "content": {"execution_state": "idle"}, "parent_header": parent}
        )
        return msg_id

    def get_message(self, stream="iopub", timeout=None) -> dict:
        if not self._messages:
            raise Empty
        return self._messages.popleft()

    def await_reply(self, msg_id, timeout=None) -> None:
        return None

    def await_idle(self, msg_id, timeout=None) -> None:
        while self._messages:
            self._messages.popleft()

    def interrupt(self) -> None:
        return None

    def stop(self) -> None:
        self._alive = False


def _code_sources(nb) -> list[str]:
    return [cell.source for cell in nb.cells if cell.cell_type == "code"]


class ExecutedNbFile(NumericNbFile):
    """The notebook collector, with the executed notebook in place of a kernel."""

    def setup(self):
        executed_dir = Path(self.config.getoption("nbval_executed"))
        executed = executed_dir / "notebooks" / self.path.name
        if not executed.is_file():
            raise FileNotFoundError(
                f"{executed}: {self.path.name} was not executed in this run "
                "(tools/execute_chapters.py writes it)"
            )
        ran = nbformat.read(executed, as_version=4)
        if _code_sources(ran) != _code_sources(self.nb):
            raise RuntimeError(
                f"{executed} was executed from other code cells than {self.path}: "
                f"run `make notebooks NB={self.path.with_suffix('.md')}`"
            )
        self.kernel = ReplayKernel([c for c in ran.cells if c.cell_type == "code"], executed)
        self.setup_sanitize_files()


@pytest.hookimpl(wrapper=True)
def pytest_collect_file(file_path, parent):
    collected = yield
    kind = ExecutedNbFile if parent.config.getoption("nbval_executed") else NumericNbFile
    return [
        kind.from_parent(parent, path=file_path) if type(node) is IPyNbFile else node
        for node in collected
    ]
