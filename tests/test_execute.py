"""vaultlib.execute, tools/execute_chapters.py and book/_ext/vaultbook_executed.py: each
chapter executed once.

Small chapters written by the test are executed for real (a kernel each); the cache they land
in must be the one myst-nb matches when the book is built, and a failing cell must stop the
run naming its chapter (or, with keep_going, stop its chapter only). The Sphinx extension
renders that cache only when it is named, and reports a chapter the build had to execute again.
"""

import json
import re
from pathlib import Path
from types import SimpleNamespace

import nbformat
import pytest
from scripts import load_script

from vaultlib import execute as ex

ROOT = Path(__file__).resolve().parents[1]
HEADER = """---
jupytext:
  text_representation:
    extension: .md
    format_name: myst
kernelspec:
  display_name: Python 3
  language: python
  name: python3
---

# A chapter

"""


def chapter(directory: Path, name: str, *cells: str) -> Path:
    text = HEADER + "".join(f"```{{code-cell}} ipython3\n{c}\n```\n\n" for c in cells)
    path = directory / f"{name}.md"
    path.write_text(text)
    return path


def test_chapters_are_executed_once_into_a_cache_the_book_build_matches(tmp_path, capfd):
    a = chapter(tmp_path, "01_a", "import os\nprint(os.getcwd())", "6 * 7")
    b = chapter(tmp_path, "02_b", "sum(range(4))")
    stale = tmp_path / "out" / "notebooks" / "99_old.ipynb"
    stale.parent.mkdir(parents=True)
    stale.write_text("{}")
    times = ex.run([a, b], out=tmp_path / "out", jobs=2).times
    assert set(times) == {"01_a.md", "02_b.md"} and min(times.values()) > 0
    assert not stale.exists()  # the output directory is made fresh by every run
    nb = nbformat.read(tmp_path / "out" / "notebooks" / "01_a.ipynb", as_version=4)
    outputs = [c.outputs for c in nb.cells if c.cell_type == "code"]
    assert outputs[0][0].text == f"{tmp_path}\n"  # run in the chapter's directory
    assert outputs[1][0].data["text/plain"] == "42"
    from jupyter_cache import get_cache

    cache = get_cache(str(tmp_path / "out" / "cache"))
    for path in (a, b):  # what myst-nb looks up when it renders the chapter
        assert cache.match_cache_notebook(ex.read_chapter(path)) is not None
    assert not cache.list_project_records()  # nothing staged: nothing to execute again
    assert json.loads((tmp_path / "out" / "times.json").read_text()) == times
    err = capfd.readouterr().err
    assert "01_a.md: executed in" in err
    assert "without encryption" not in err  # the kernels' transport is encrypted


def test_a_failing_cell_stops_the_run_naming_the_chapter(tmp_path):
    good = chapter(tmp_path, "01_good", "1 + 1")
    bad = chapter(tmp_path, "02_bad", "raise ValueError('no such trial: trial9')")
    with pytest.raises(ex.ChapterError, match=r"02_bad\.md: execution failed(?s:.*)trial9"):
        ex.run([good, bad], out=tmp_path / "out", jobs=2)


def test_with_keep_going_a_failing_cell_stops_its_chapter_only(tmp_path):
    good = chapter(tmp_path, "01_good", "1 + 1")
    bad = chapter(tmp_path, "02_bad", "x = 5", "raise ValueError('no such trial: trial9')", "7")
    seen = []
    done = ex.run([good, bad], out=tmp_path / "out", jobs=2, keep_going=True,
                  report=lambda path, _, failure: seen.append((path.name, failure)))  # fmt: skip
    assert set(done.times) == {"01_good.md", "02_bad.md"} and list(done.failed) == ["02_bad.md"]
    assert "trial9" in done.failed["02_bad.md"] and "ValueError" in done.failed["02_bad.md"]
    assert sorted(n for n, f in seen if f is None) == ["01_good.md"]
    # the stopped chapter is cached as far as it ran (the book renders it, not executes it)
    from jupyter_cache import get_cache

    cache = get_cache(str(tmp_path / "out" / "cache"))
    assert cache.match_cache_notebook(ex.read_chapter(bad)) is not None
    nb = nbformat.read(tmp_path / "out" / "notebooks" / "02_bad.ipynb", as_version=4)
    assert [len(c.outputs) for c in nb.cells if c.cell_type == "code"] == [0, 1, 0]


def test_the_kernels_get_the_callers_variables_and_lose_the_ones_it_removes(tmp_path, monkeypatch):
    monkeypatch.setenv("VAULTBOOK_EXECUTED", "old")
    shown = "print(os.environ.get('VAULTBOOK_EXECUTED'), os.environ['VAULTBOOK_DATA'])"
    one = chapter(tmp_path, "01_one", "import os", shown)
    env = {"VAULTBOOK_EXECUTED": None, "VAULTBOOK_DATA": "d"}
    ex.run([one], out=tmp_path / "out", jobs=1, env=env)
    nb = nbformat.read(tmp_path / "out" / "notebooks" / "01_one.ipynb", as_version=4)
    assert nb.cells[-1].outputs[0]["text"].strip() == "None d"
    assert __import__("os").environ["VAULTBOOK_EXECUTED"] == "old"  # restored after the run


def test_the_script_prints_the_runs_total(tmp_path, capsys):
    script = load_script("tools/execute_chapters.py")
    one = chapter(tmp_path, "01_one", "1")
    assert script.main(["--jobs", "1", "--out", str(tmp_path / "out"), str(one)]) == 0
    err = capsys.readouterr().err
    assert "executing 1 chapter(s), 1 at a time" in err
    assert re.search(r"1 chapter\(s\): [\d.]+ s of execution in [\d.]+ s", err)
    bad = chapter(tmp_path, "02_bad", "1 / 0")
    assert script.main(["--jobs", "1", "--out", str(tmp_path / "out"), str(bad)]) == 1
    assert "02_bad.md: execution failed" in capsys.readouterr().err


def test_the_slowest_chapter_of_the_last_run_starts_first(tmp_path):
    paths = [tmp_path / f"0{n}_c.md" for n in range(4)]
    times = tmp_path / "times.json"
    assert ex.slowest_first(paths, times) == paths[::-1]  # no times yet: last chapter first
    times.write_text(json.dumps({"01_c.md": 50.0, "02_c.md": 3.0}))
    assert ex.slowest_first(paths, times) == [paths[1], paths[2], paths[3], paths[0]]


def test_without_times_a_chapter_others_wait_for_starts_first(tmp_path, monkeypatch):
    monkeypatch.setattr(ex, "AFTER", {"03_c.md": ("01_c.md",)})
    paths = [tmp_path / f"0{n}_c.md" for n in range(4)]
    order = ex.slowest_first(paths, tmp_path / "times.json")
    assert order == [paths[1], paths[3], paths[2], paths[0]]


def test_a_chapter_that_reuses_another_waits_for_it(tmp_path, monkeypatch):
    monkeypatch.setattr(ex, "AFTER", {"b.md": ("a.md",)})
    a, b, c = (tmp_path / n for n in ("a.md", "b.md", "c.md"))
    assert ex.ready([b, a, c], set(), set()) == a  # b is held back while a waits
    assert ex.ready([b, c], set(), {"a.md"}) == c  # ... and while a runs
    assert ex.ready([b], {"a.md"}, set()) == b  # then it may start
    assert ex.ready([b], set(), set()) == b  # a not in this run: nothing to wait for
    monkeypatch.setattr(ex, "AFTER", {"a.md": ("b.md",), "b.md": ("a.md",)})
    assert ex.ready([a, b], set(), set()) is None


def test_the_kernels_share_a_fresh_folder_of_the_run(tmp_path, monkeypatch):
    from vaultlib.optimize.shared import SHARED_ENV

    assert ex.SHARED_ENV == SHARED_ENV
    monkeypatch.delenv(SHARED_ENV, raising=False)
    one = chapter(tmp_path, "01_one", "import os, pathlib", f"print(os.environ['{SHARED_ENV}'])")
    out = tmp_path / "out"
    ex.run([one], out=out, jobs=1)
    nb = nbformat.read(out / "notebooks" / "01_one.ipynb", as_version=4)
    assert nb.cells[-1].outputs[0]["text"].strip() == str(out / "shared")
    assert SHARED_ENV not in __import__("os").environ  # restored after the run


def test_the_kernels_use_one_blas_thread_whatever_the_caller_set(tmp_path, monkeypatch):
    # the book's numbers must not depend on the machine's cores (vaultlib.bookbuild)
    monkeypatch.setenv("OPENBLAS_NUM_THREADS", "4")
    one = chapter(
        tmp_path, "01_one", "import numpy\nfrom threadpoolctl import threadpool_info",
        "print({i['user_api']: i['num_threads'] for i in threadpool_info()})",
    )  # fmt: skip
    out = tmp_path / "out"
    ex.run([one], out=out, jobs=1)
    nb = nbformat.read(out / "notebooks" / "01_one.ipynb", as_version=4)
    assert nb.cells[-1].outputs[0]["text"].strip() == "{'blas': 1}"
    assert __import__("os").environ["OPENBLAS_NUM_THREADS"] == "4"  # restored after the run


def test_only_chapter_sources_are_accepted(tmp_path):
    (tmp_path / "00_x.ipynb").write_text("{}")
    with pytest.raises(FileNotFoundError, match="00_x.ipynb: not a chapter source"):
        ex.chapters([str(tmp_path / "00_x.ipynb")])


def test_the_execution_settings_are_the_books(tmp_path):
    config = tmp_path / "_config.yml"
    config.write_text("execute:\n  timeout: 120\n  allow_errors: false\n")
    assert ex.execute_settings(config) == {"timeout": 120, "allow_errors": False}
    assert ex.execute_settings() == {"timeout": 300, "allow_errors": False}  # _config.yml


def _extension():
    return load_script("book/_ext/vaultbook_executed.py")


def test_the_build_renders_this_runs_executions_only_when_make_names_them(tmp_path, monkeypatch):
    from jupyter_cache import get_cache
    from sphinx.errors import ConfigError

    ext = _extension()
    config = SimpleNamespace(nb_execution_mode="force", nb_execution_cache_path="")
    monkeypatch.delenv(ext.ENV_VAR, raising=False)
    ext._use_executed(None, config)
    assert config.nb_execution_mode == "force"  # a plain jupyter-book build executes itself
    monkeypatch.setenv(ext.ENV_VAR, str(tmp_path / "nowhere"))
    with pytest.raises(ConfigError, match="no jupyter-cache there"):
        ext._use_executed(None, config)
    get_cache(str(tmp_path / "cache")).list_cache_records()  # creates the cache's database
    monkeypatch.setenv(ext.ENV_VAR, str(tmp_path / "cache"))
    ext._use_executed(None, config)
    assert config.nb_execution_mode == "cache"
    assert config.nb_execution_cache_path == str(tmp_path / "cache")


def test_a_chapter_the_build_executed_itself_is_a_warning(tmp_path, monkeypatch, caplog):
    from jupyter_cache import get_cache

    ext = _extension()
    cache = get_cache(str(tmp_path / "cache"))
    monkeypatch.setenv(ext.ENV_VAR, str(tmp_path / "cache"))
    ext._check_nothing_reexecuted(None, None)
    assert "executed again" not in caplog.text
    notebook = tmp_path / "03_x.ipynb"
    nbformat.write(nbformat.v4.new_notebook(), notebook)
    cache.add_nb_to_project(str(notebook))  # what myst-nb does before executing a chapter
    ext._check_nothing_reexecuted(None, None)
    assert f"{notebook}: executed again by the build" in caplog.text


def test_a_kernel_that_dies_before_starting_is_started_again(tmp_path, monkeypatch, capsys):
    # a port taken between the manager's choice and the kernel's bind kills the kernel before
    # any cell runs: the chapter is executed in a new kernel, at most KERNEL_STARTS times
    import jupyter_cache.executors.utils as utils

    real, calls = utils.single_nb_execution, []

    def flaky(nb, **kwargs):
        calls.append(1)
        if len(calls) < ex.KERNEL_STARTS:
            raise RuntimeError(ex.KERNEL_START_FAILED)
        return real(nb, **kwargs)

    monkeypatch.setattr(utils, "single_nb_execution", flaky)
    one = chapter(tmp_path, "01_one", "6 * 7")
    text, _, failure = ex.execute_one(one, ex.execute_settings())
    assert failure is None
    assert len(calls) == ex.KERNEL_STARTS
    assert nbformat.reads(text, as_version=4).cells[-1].outputs[0]["data"]["text/plain"] == "42"
    assert capsys.readouterr().err.count("its kernel did not start") == ex.KERNEL_STARTS - 1

    def dead(nb, **kwargs):
        calls.append(1)
        raise RuntimeError(ex.KERNEL_START_FAILED)

    calls.clear()
    monkeypatch.setattr(utils, "single_nb_execution", dead)
    with pytest.raises(RuntimeError, match=ex.KERNEL_START_FAILED):  # it gives up
        ex.execute_one(one, ex.execute_settings())
    assert len(calls) == ex.KERNEL_STARTS
