"""`vaultbook book`: where the book goes, what it refuses, its exit codes and messages.

Stand-ins for the chapters' execution (a function) and for jupyter-book (a small script, which
writes the HTML folder and prints the build's warnings) make these tests run in seconds;
tests/test_own_data.py runs the real build, tests/test_execute.py the real execution.
"""

import shutil
import stat
import sys
import textwrap
from pathlib import Path

import pytest

from vaultlib import bookbuild, cli, execute
from vaultlib.optimize.shared import CACHE_ENV

ROOT = Path(__file__).resolve().parents[1]

FAKE = """\
#!{python}
# Stand-in for `jupyter-book build REPO --path-output STAGE ...`: writes STAGE/_build/html.
import os, sys
from pathlib import Path
stage = Path(sys.argv[sys.argv.index("--path-output") + 1])
html = stage / "_build" / "html"
(html / "reports" / "notebooks").mkdir(parents=True)
(html / "index.html").write_text("data=" + os.environ["VAULTBOOK_DATA"])
assert "MPLBACKEND" not in os.environ
assert Path(os.environ["VAULTBOOK_EXECUTED"]).name == "cache"  # it renders the executions
mode = {mode!r}
if mode == "fail":
    repo = sys.argv[2]
    print(f"{{repo}}/notebooks/01_assessment.md:109: ERROR: stderr was found in the cell "
          "outputs of cell 8 [mystnb.stderr]")
    print(f"{{repo}}/notebooks/03_smoothing.md:394: WARNING: No key 'x' found [mystnb.glue]")
    sys.exit(1)
if mode == "nothing":
    import shutil; shutil.rmtree(html); sys.exit(2)
print("\x1b[01mreading sources... \x1b[39;49;00m[ 50%] notebooks/00_body_model")
print("build succeeded.")
"""


STOPPED = ("\x1b[31mKeyError\x1b[39m                Traceback (most recent call last)\n"
           "Cell In[5], line 2\n\x1b[31mKeyError\x1b[39m: 'spectrum'\n")  # fmt: skip


def fake_jupyter_book(tmp_path, monkeypatch, mode="ok"):
    script = tmp_path / f"fake-jupyter-book-{mode}"
    script.write_text(FAKE.format(python=sys.executable, mode=mode))
    script.chmod(script.stat().st_mode | stat.S_IEXEC)
    monkeypatch.setattr(bookbuild, "jupyter_book", lambda: script)
    calls = []

    def run(paths, *, out, jobs, keep_going, env, report):
        """What vaultlib.execute.run does, as far as build_book sees it."""
        assert keep_going and jobs >= 1
        assert [p.name for p in paths] == [p.name for p in execute.chapters([])]
        calls.append({"out": out, "jobs": jobs, **env})
        times = {"00_body_model.md": 11.7, "01_assessment.md": 20.52}
        failed = {"03_smoothing.md": STOPPED} if mode == "fail" else {}
        for name, seconds in times.items():
            report(execute.NOTEBOOKS / name, seconds, None)
        for name, traceback in failed.items():
            report(execute.NOTEBOOKS / name, 3.2, traceback)
        return execute.Execution(times, failed, 40.0)

    monkeypatch.setattr(bookbuild, "execute_chapters", run)
    return calls


@pytest.fixture
def trials(tmp_path):
    directory = tmp_path / "mytrials"
    directory.mkdir()
    for suffix in (".csv", ".json"):
        shutil.copy(ROOT / "data" / "trials" / f"trial1{suffix}", directory)
    return directory


def test_book_builds_into_data_book_and_prints_its_index(trials, tmp_path, monkeypatch, capsys):
    calls = fake_jupyter_book(tmp_path, monkeypatch)
    monkeypatch.setenv("MPLBACKEND", "Agg")  # e.g. left by `vaultbook import --plot`
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "store"))
    assert cli.main(["book", "--data", str(trials)]) == 0
    out, err = capsys.readouterr()
    index = trials.resolve() / "_book" / "index.html"
    assert out.splitlines()[-1].startswith(f"book: {index} (built in ")  # the path, last
    # one line a chapter on the terminal; the whole log in _book/build.log
    assert err.splitlines() == [f"building the book on {trials.resolve()} into {index.parent}",
                                "book: notebooks/00_body_model executed (12 s)",
                                "book: notebooks/01_assessment executed (21 s)"]  # fmt: skip
    log = (index.parent / bookbuild.LOG_NAME).read_text()
    assert "build succeeded." in log and "notebooks/01_assessment executed (21 s)" in log
    # the kernels: these trials, the per-version store, inline figures, no earlier executions
    (call,) = calls
    assert call[cli.film.ENV_VAR] == str(trials.resolve())
    assert call[CACHE_ENV] == str(tmp_path / "store")
    assert call["MPLBACKEND"] is None and call[bookbuild.EXECUTED_VAR] is None
    assert call["out"].parent.name.startswith("._book-building-")  # the stage, removed after
    assert not call["out"].exists()
    assert index.read_text() == f"data={trials.resolve()}"  # VAULTBOOK_DATA reached the build
    assert (index.parent / bookbuild.MARKER).is_file()
    assert sorted(p.name for p in trials.iterdir()) == ["_book", "trial1.csv", "trial1.json"]
    assert cli.main(["book", "--data", str(trials)]) == 0  # a book written here is replaced


def test_book_output_folder_and_refusals(trials, tmp_path, monkeypatch, capsys):
    fake_jupyter_book(tmp_path, monkeypatch)
    out = tmp_path / "elsewhere" / "html"
    assert cli.main(["book", "--data", str(trials), "-o", str(out)]) == 0
    assert (out / "index.html").is_file()
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    capsys.readouterr()
    assert cli.main(["book", "--data", str(trials), "-o", str(mine)]) == 1
    assert "not empty and was not written by 'vaultbook book'" in capsys.readouterr().err
    assert (mine / "notes.txt").read_text() == "keep me" and len(list(mine.iterdir())) == 1
    assert cli.main(["book", "--data", str(trials), "-o", str(mine / "notes.txt")]) == 1
    assert "is a file" in capsys.readouterr().err
    (tmp_path / "old" / bookbuild.MARKER).parent.mkdir()
    (tmp_path / "old" / bookbuild.MARKER).write_text("a book written here before\n")
    shutil.move(trials, tmp_path / "old" / "trials")  # the trials moved into an old book
    inner = tmp_path / "old" / "trials"
    assert cli.main(["book", "--data", str(inner), "-o", str(tmp_path / "old")]) == 1
    assert "holds the trials of" in capsys.readouterr().err and (inner / "trial1.json").is_file()
    with pytest.raises(ValueError, match="repository's _build"):
        bookbuild.check_output(ROOT / "_build" / "html")


def test_book_refuses_missing_or_bad_trials_before_building(trials, tmp_path, monkeypatch, capsys):
    fake_jupyter_book(tmp_path, monkeypatch)
    assert cli.main(["book", "--data", str(tmp_path / "nowhere")]) == 1
    assert "error: trial directory not found" in capsys.readouterr().err
    bad = trials / "trial1.json"
    bad.write_text(bad.read_text().replace('"fps": 100.0', '"fps": -1'))
    assert cli.main(["book", "--data", str(trials)]) == 1
    out, err = capsys.readouterr()
    assert "FAIL trial1.json" in out and "do not load" in err
    assert not (trials / "_book").exists()


def test_failed_chapters_give_one_line_each_and_exit_1(trials, tmp_path, monkeypatch, capsys):
    fake_jupyter_book(tmp_path, monkeypatch, mode="fail")
    assert cli.main(["book", "--data", str(trials)]) == 1
    out, err = capsys.readouterr()
    book = trials.resolve() / "_book"
    log = book / "reports" / "notebooks" / "03_smoothing.err.log"
    assert "book: notebooks/03_smoothing stopped (3 s)" in err.splitlines()
    lines = [x for x in err.splitlines() if x.startswith("error: ")]
    assert lines == [
        "error: notebooks/01_assessment: a cell printed on stderr (stderr was found in the "
        "cell outputs of cell 8)",
        f"error: notebooks/03_smoothing: stopped: KeyError: 'spectrum' (traceback: {log})",
        f"error: 2 page(s) failed; the rest of the book is in {book}, the build's whole log "
        f"in {book / bookbuild.LOG_NAME}",
    ]
    whole = (book / bookbuild.LOG_NAME).read_text()
    assert "No key 'x' found" in whole and "Cell In[5], line 2" in whole
    assert f"book: {book / 'index.html'}" in out and log.read_text() == STOPPED


def test_a_build_that_writes_nothing_is_an_error(trials, tmp_path, monkeypatch, capsys):
    fake_jupyter_book(tmp_path, monkeypatch, mode="nothing")
    assert cli.main(["book", "--data", str(trials)]) == 1
    err = capsys.readouterr().err
    book = trials.resolve() / "_book"
    assert f"exited with code 2 and wrote no book; its log is {book / bookbuild.LOG_NAME}" in err
    # no stage left behind: only the log, in a folder the next build may replace
    assert sorted(p.name for p in trials.iterdir()) == ["_book", "trial1.csv", "trial1.json"]
    assert sorted(p.name for p in book.iterdir()) == sorted([bookbuild.MARKER, bookbuild.LOG_NAME])
    fake_jupyter_book(tmp_path, monkeypatch)
    assert cli.main(["book", "--data", str(trials)]) == 0  # the log's folder is replaced


def test_jupyter_book_must_be_in_this_environment(monkeypatch, tmp_path):
    monkeypatch.setattr(sys, "executable", str(tmp_path / "bin" / "python"))
    with pytest.raises(FileNotFoundError, match="jupyter-book is not installed"):
        bookbuild.jupyter_book()
    assert bookbuild.build_command(tmp_path, command=["jb"])[:3] == ["jb", "build", str(ROOT)]


def test_chapter_failures_reads_warnings_without_a_page():
    lines = textwrap.dedent("""\
        WARNING: html_static_path entry 'x' does not exist
        [IPKernelApp] WARNING | Kernel is running over TCP without encryption.
    """).splitlines()
    (failure,) = bookbuild.chapter_failures(lines, Path("/nowhere"))
    assert str(failure) == "(build): html_static_path entry 'x' does not exist"
