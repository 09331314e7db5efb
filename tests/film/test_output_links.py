"""Links and names that point outside the output folder (issue 29, item 7), on real files.

Covered elsewhere: :func:`vaultlib.film.output.write_text` over a link
(``tests/film/test_atomic_writes.py``), ``assess -o`` over a link, ``export`` over a dangling
link, and a trial JSON named ``../../escaped`` or an absolute path refused by ``load_trial``,
``export`` and ``check`` (``tests/test_cli_outputs.py``). Here: ``export --force`` over a link
to an existing file, :func:`vaultlib.film.save_trial` over links at its CSV and JSON (live and
dangling), a link to a folder at an output file, a trial named ``../escaped`` (or another
non-plain name) given to ``save_trial`` and to ``import --name``, and the writer's own hidden
lock file planted as a link.
"""

from __future__ import annotations

import contextlib
import io
import os

import pytest
from trial_files import make_trial

from vaultlib import cli, film
from vaultlib.film import output
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers import writers

DATA = film.data_dir()
NOT_PLAIN = ["../escaped", "../../escaped", "/tmp/vaultbook-escaped", "a/b", "c\\d"]


def run_cli(*args) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main([str(a) for a in args])
    return code, out.getvalue() + err.getvalue()


@pytest.mark.parametrize("to", writers.EXPORTS)
def test_export_replaces_a_link_to_an_existing_file_and_never_writes_through_it(
    trials, tmp_path, to
):
    victim = tmp_path / "elsewhere" / f"precious.{to}"
    victim.parent.mkdir()
    victim.write_text("not yours\n")
    out = tmp_path / "out"
    out.mkdir()
    link = out / f"trial1.{to}"
    link.symlink_to(victim)
    code, text = run_cli("export", trials, "--to", to, "-o", out)
    assert code == 1 and "exists (a symbolic link)" in text, text
    assert link.is_symlink() and victim.read_text() == "not yours\n"
    code, text = run_cli("export", trials, "--to", to, "-o", out, "--force")
    assert code == 0, text
    assert not link.is_symlink() and len(link.read_text().splitlines()) > 6
    assert victim.read_text() == "not yours\n"
    assert sorted(p.name for p in out.iterdir()) == [link.name]


@pytest.mark.parametrize("which", ["csv", "json"])
@pytest.mark.parametrize("dangling", [False, True], ids=["live", "dangling"])
def test_save_trial_replaces_a_link_at_its_files_and_never_follows_it(tmp_path, which, dangling):
    outside = tmp_path / "outside"
    outside.mkdir()
    victim = outside / f"victim.{which}"
    if not dangling:
        victim.write_text("not yours\n")
    out = tmp_path / "out"
    out.mkdir()
    link = out / f"trialx.{which}"
    link.symlink_to(victim)
    with pytest.raises(FileExistsError, match="exists \\(a symbolic link\\)"):
        film.save_trial(make_trial(), out)
    assert link.is_symlink()
    film.save_trial(make_trial(), out, overwrite=True)
    assert not link.is_symlink()
    assert film.load_trial(out / "trialx.json").n_frames == 60
    assert sorted(p.name for p in out.iterdir()) == ["trialx.csv", "trialx.json"]
    assert [p.name for p in outside.iterdir()] == ([] if dangling else [victim.name])
    if not dangling:
        assert victim.read_text() == "not yours\n"


def test_a_link_to_a_folder_at_an_output_file_is_replaced_not_entered(tmp_path):
    folder = tmp_path / "folder"
    folder.mkdir()
    link = tmp_path / "table.csv"
    link.symlink_to(folder, target_is_directory=True)
    with pytest.raises(FileExistsError, match="exists \\(a symbolic link\\)"):
        output.write_text(link, "new\n")
    output.write_text(link, "new\n", force=True)
    assert not link.is_symlink() and link.read_text() == "new\n"
    assert folder.is_dir() and list(folder.iterdir()) == []


@pytest.mark.parametrize("name", NOT_PLAIN)
def test_save_trial_refuses_a_name_that_is_not_a_plain_file_name(tmp_path, name):
    base = make_trial()
    trial = film.Trial(name, base.time, base.joints, base.frames, base.events, base.fps,
                       dict(base.meta))  # fmt: skip
    out = tmp_path / "deep" / "out"
    with pytest.raises(TrialFormatError, match="must be a plain name"):
        film.save_trial(trial, out)
    assert not out.exists() or list(out.iterdir()) == []
    assert sorted(p.name for p in tmp_path.rglob("*") if p.is_file()) == []


@pytest.mark.parametrize("name", NOT_PLAIN[:3])
def test_import_refuses_a_name_outside_the_output(tmp_path, name):
    trial = film.load_trial(DATA / "trial1.json")
    export = writers.write_trc(trial, tmp_path / "trial1.trc")
    out = tmp_path / "deep" / "er" / "out"
    events = ",".join(str(trial.meta["events"][k]) for k in ("hand_contact", "takeoff", "landing"))
    code, text = run_cli("import", export, "--mass", "68.92", "--horse-end-x",
                         trial.meta["horse"]["end_x_m"], "--plane", "XY", "--events", events,
                         "--name", name, "-o", out)  # fmt: skip
    assert code == 1 and "must be a plain name" in text and "Traceback" not in text, text
    files = sorted(str(p.relative_to(tmp_path)) for p in tmp_path.rglob("*") if p.is_file())
    assert files == ["trial1.trc"], files
    assert not os.path.lexists("/tmp/vaultbook-escaped.csv")


def test_a_lock_file_planted_as_a_link_is_not_followed(tmp_path):
    outside = tmp_path / "outside"
    outside.mkdir()
    out = tmp_path / "out"
    out.mkdir()
    (out / ".trialx.lock").symlink_to(outside / "created.lock")
    with pytest.raises(OSError, match="lock file is a symbolic link"):  # refused, not followed
        film.save_trial(make_trial(), out)
    assert list(outside.iterdir()) == [], "a file was created outside the output folder"
