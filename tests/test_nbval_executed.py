"""nbval with tools/nbval_executed.py keeps nbval's strictness, and compares numbers as shown.

Small reference notebooks and "executed" twins are written by the test; nbval then runs in a
subprocess with the plugin, as ``make nbval`` runs it, and each case must pass or fail as nbval
itself would have on those outputs, except where numbers differ only in digits no reader sees
(``tools/nbval_numbers.py``): those cells pass, and every other change of a number fails.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pandas as pd
import pytest
from nbformat.v4 import new_code_cell, new_notebook, new_output

from vaultlib.views.report import TOLERANCES, table

ROOT = Path(__file__).resolve().parents[1]
SANITIZE = ROOT / "tests" / "nbval_sanitize.cfg"


def notebook(cells):
    """A notebook of (source, outputs) code cells, each marked as executed."""
    nb = new_notebook()
    for n, (source, outputs) in enumerate(cells, start=1):
        nb.cells.append(new_code_cell(source, execution_count=n, outputs=outputs))
    return nb


def result(text):
    return new_output("execute_result", data={"text/plain": text}, execution_count=1)


def stream(text, name="stdout"):
    return new_output("stream", name=name, text=text)


def glued(text, kind=None):
    """A glued value's output (``views.report.glue``), with its tolerance kind if not exact."""
    metadata = {"scrapbook": {"name": "x", "mime_prefix": "application/papermill.record/"}}
    if kind is not None:
        rtol, atol = TOLERANCES[kind] or (None, None)
        metadata["vaultbook"] = {"kind": kind, "rtol": rtol, "atol": atol}
    data = {"application/papermill.record/text/plain": text}
    return new_output("display_data", data=data, metadata=metadata)


def styled(values, *, decimals=3, counts=()):
    """A ``views.report.table`` result: its id hashes the full-precision values."""
    frame = pd.DataFrame(values, index=["a", "b"])
    html = table(frame, decimals=decimals, counts=counts).to_html()
    text = "<pandas.io.formats.style.Styler at 0x7f35661a6990>"
    return new_output("execute_result", data={"text/html": html, "text/plain": text})


def pairs(changes) -> tuple[list, list]:
    """Reference and executed cells, one cell per (reference output, executed output)."""
    cells = [(f"cell_{n}()", ref, new) for n, (ref, new) in enumerate(changes)]
    return [(s, [r]) for s, r, _ in cells], [(s, [n]) for s, _, n in cells]


# each cell's outputs differ only in digits no reader sees, or in counts: every cell passes
TOLERATED = [
    (glued("-0.2325283368798939"), glued("-0.2325283368798949")),  # 15th digit
    (glued("1.2345678", "search"), glued("1.2345679", "search")),
    (glued("10748", "count"), glued("10795", "count")),
    (glued("1e-08", "zero"), glued("-3e-09", "zero")),
    (styled({"x": [0.1234000, 2.0]}), styled({"x": [0.1234001, 2.0]})),  # other ids
    (styled({"x": [0.1234999, 2.5]}), styled({"x": [0.1235001, 2.5]})),  # 0.123 vs 0.124
    (
        styled({"x": [0.5, 2.5], "n": [10748, 3]}, counts=["n"]),
        styled({"x": [0.5, 2.5], "n": [10795, 3]}, counts=["n"]),
    ),
    (stream("J = 1.2345678901234\n"), stream("J = 1.2345678901235\n")),
]
# each cell's outputs differ in a number as shown, or in a word: every cell fails
CHANGED = [
    (glued("-0.2325283368798939"), glued("-0.2325383368798939")),  # 5th digit
    (glued("1.2345678", "search"), glued("1.2345778", "search")),
    (glued("1e-08", "zero"), glued("0.001", "zero")),
    (styled({"x": [0.123, 2.5]}), styled({"x": [0.125, 2.5]})),
    (styled({"x": [0.12, 2.5]}, decimals=2), styled({"x": [0.12, 2.5]}, decimals=3)),
    (stream("J = 0.125 m\n"), stream("J = 0.125 s\n")),
]


REFERENCE = [
    ("x = 1.2345\nx", [result("1.2345")]),
    ("print('J =', 0.125)", [stream("J = 0.125\n")]),
    ("repr(object())", [result("'<object object at 0x7f00deadbeef>'")]),
]


def run_nbval(
    directory: Path, cases: dict[str, tuple[list, list | None]], *, executed: bool = True
) -> str:
    """Write each case's reference and executed notebooks, run nbval, return its report.

    With ``executed=False`` nbval executes the reference notebooks in a kernel of its own.
    """
    (directory / "nb").mkdir(parents=True)
    (directory / "ex" / "notebooks").mkdir(parents=True)
    for name, (reference, executed) in cases.items():
        nbformat.write(notebook(reference), directory / "nb" / f"{name}.ipynb")
        if executed is not None:
            nbformat.write(notebook(executed), directory / "ex" / "notebooks" / f"{name}.ipynb")
    (directory / "pytest.ini").write_text("[pytest]\n")  # none of the project's options
    env = dict(os.environ, PYTHONPATH=str(ROOT / "tools"))
    args = ["-p", "nbval_executed", *(["--nbval-executed", "ex"] if executed else [])]
    args += ["--nbval", "--nbval-current-env"]
    args += ["--nbval-sanitize-with", str(SANITIZE), "-p", "no:cacheprovider", "-rfEs", "nb"]
    args += ["--rootdir", "."]  # not the common ancestor of the paths among the options
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-n", "0", *args],
        cwd=directory,
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    return run.stdout + run.stderr


def _cases() -> dict[str, tuple[list, list | None]]:
    digit = list(REFERENCE)
    digit[0] = ("x = 1.2345\nx", [result("1.2355")])  # 1.2346, one unit, would pass
    warned = list(REFERENCE)
    warned[1] = ("print('J =', 0.125)", [stream("J = 0.125\n"), stream("careful\n", "stderr")])
    error = new_output("error", ename="ValueError", evalue="bad", traceback=["ValueError: bad"])
    skip = [REFERENCE[0], ("# NBVAL_SKIP\nimport time", []), REFERENCE[1]]
    return {
        "same": (REFERENCE, REFERENCE),
        # another memory address: the sanitizer's 0xADDRESS
        "address": (
            REFERENCE[2:],
            [("repr(object())", [result("'<object object at 0x7f11ca0000>'")])],
        ),
        "digit": (REFERENCE, digit),
        "warned": (REFERENCE, warned),
        "err": (REFERENCE[:1], [("x = 1.2345\nx", [error])]),
        "other": (REFERENCE, [("x = 2\nx", [result("2")]), *REFERENCE[1:]]),
        "missing": (REFERENCE, None),
        "skip": (skip, skip),
        "tolerated": pairs(TOLERATED),
        "changed": pairs(CHANGED),
    }


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> str:
    """nbval's report on all the cases, run once (a pytest start-up costs seconds)."""
    return run_nbval(tmp_path_factory.mktemp("nbval"), _cases())


def test_the_cases_end_as_nbval_would_end_them(report):
    assert "9 failed, 18 passed, 1 skipped, 6 errors" in report, report


def test_equal_and_sanitized_outputs_pass(report):
    for name in ("same", "address", "skip"):
        assert f"nb/{name}.ipynb" not in report.split("short test summary")[-1], report


def test_a_changed_digit_or_a_new_stderr_line_fails_the_cell(report):
    assert "FAILED nb/digit.ipynb::Cell 0" in report, report
    assert "FAILED nb/warned.ipynb::Cell 1" in report, report


def test_an_error_in_the_executed_cell_fails_it(report):
    assert "FAILED nb/err.ipynb::Cell 0" in report, report
    assert "Cell execution caused an exception" in report


def test_a_notebook_executed_from_other_cells_or_not_at_all_is_an_error(report):
    assert "ERROR nb/other.ipynb::Cell 0" in report, report
    assert "was executed from other code cells than" in report
    assert "missing.ipynb was not executed in this run" in report


def test_cells_nbval_skips_are_passed_over(report):
    # the skipped cell is never sent to the replayed kernel; the cell after it still matches
    assert "SKIPPED [1]" in report, report


def test_numbers_that_differ_only_in_digits_no_reader_sees_pass(report):
    assert all(ref != new for ref, new in TOLERATED)  # each case does differ
    ref, new = (output.data["text/html"] for output in TOLERATED[4])
    assert re.findall(r"T_t\w{10}", ref)[0] != re.findall(r"T_t\w{10}", new)[0]
    assert re.sub(r"T_t\w{10}", "", ref) == re.sub(r"T_t\w{10}", "", new)
    assert "nb/tolerated.ipynb" not in report.split("short test summary")[-1], report


def test_a_number_changed_as_shown_or_a_changed_word_fails_with_its_reason(report):
    for n in range(len(CHANGED)):
        assert f"FAILED nb/changed.ipynb::Cell {n}" in report, report
    assert "Compared number by number (tools/nbval_numbers.py):" in report
    assert "-0.2325283368798939 vs -0.2325383368798939: differ by 1e-05 > 2.33e-10" in report
    assert "1.2345678 vs 1.2345778: differ by 1e-05 > 1.23e-06 allowed" in report
    assert "(glued value, kind 'zero': rtol 0, atol 1e-06)" in report
    assert "0.123 vs 0.125: differ by 0.002 > 0.001, one unit of the last written" in report
    assert "0.12 vs 0.120: written with other decimals" in report
    assert "'stdout': the text differs: 'J = 0.125 m\\n' vs 'J = 0.125 s\\n'" in report


def test_numbers_are_compared_the_same_way_when_nbval_executes_the_notebook(tmp_path):
    cells = [
        ("print(1 / 3)", [stream("0.3333333333333331\n")]),  # another machine's last digit
        ("print(0.125)", [stream("0.127\n")]),
    ]
    for attempt in range(3):  # a new kernel can lose its ports to another process (xdist)
        out = run_nbval(tmp_path / str(attempt), {"kernel": (cells, None)}, executed=False)
        if "Kernel died before replying to kernel_info" not in out:
            break
    assert "1 failed, 1 passed" in out, out
    assert "FAILED nb/kernel.ipynb::Cell 1" in out, out
    assert "0.127 vs 0.125: differ by 0.002 > 0.001" in out, out


def test_the_limited_simd_dispatch_really_changes_numpys_results():
    """tools/other_arithmetic.py (make test-arith) prints the setting only where it moves the
    probe's hash; elsewhere it says there is no other arithmetic to test with."""
    check = subprocess.run([sys.executable, str(ROOT / "tools" / "other_arithmetic.py")],
                           capture_output=True, text=True, check=False)  # fmt: skip
    if check.returncode != 0:
        assert "no other arithmetic to test with" in check.stderr, check.stderr
        pytest.skip("no SIMD features to disable on this machine")
    sys.path.insert(0, str(ROOT / "tools"))
    import other_arithmetic

    assert check.stdout.strip() == other_arithmetic.DISABLED
    assert other_arithmetic.digest(None) != other_arithmetic.digest(other_arithmetic.DISABLED)
