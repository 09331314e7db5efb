"""Every command that writes goes through one output path (issue 29, item 1), on real files.

An input is never written (even with --force), a link is replaced and never followed, a name
from a file's content stays inside -o, a bad target is refused before any work, and a failed
write (a full disk) leaves the previous state, no temporary file, and a rerun that works.
"""

from __future__ import annotations

import errno
import json
import os

import pytest

from vaultlib import cli, film, squad

DATA = film.data_dir()


def snapshot(directory):
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir())}


@pytest.fixture
def no_search(monkeypatch):
    def search(*args, **kwargs):
        raise AssertionError("the search ran before -o was checked")

    monkeypatch.setattr(squad, "optimize_squad", search)


@pytest.mark.parametrize("name", ["trial1.json", "trial1.csv", "new.csv"])
@pytest.mark.parametrize("command", ["assess", "optimize"])
def test_an_input_trial_is_never_written_even_with_force(trials, capsys, no_search, command, name):
    before = snapshot(trials)
    for force in ([], ["--force"]):
        assert cli.main([command, str(trials), "-o", str(trials / name), *force]) == 1
        assert "inside the input trial directory" in capsys.readouterr().err
    assert snapshot(trials) == before


def test_assess_replaces_a_symlink_and_leaves_its_target_alone(trials, tmp_path, capsys):
    outside = tmp_path / "elsewhere.csv"
    outside.write_text("not yours\n")
    link = tmp_path / "link.csv"
    link.symlink_to(outside)
    assert cli.main(["assess", str(trials), "-o", str(link)]) == 1
    assert "exists (a symbolic link)" in capsys.readouterr().err
    assert cli.main(["assess", str(trials), "-o", str(link), "--force"]) == 0
    assert not link.is_symlink() and "trial1" in link.read_text()
    assert outside.read_text() == "not yours\n"


def test_export_refuses_a_dangling_link_and_replaces_it_with_force(trials, tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    target = tmp_path / "created_outside.trc"
    (out / "trial1.trc").symlink_to(target)
    assert cli.main(["export", str(trials), "--to", "trc", "-o", str(out)]) == 1
    assert "exists (a symbolic link)" in capsys.readouterr().err
    assert not target.exists()
    assert cli.main(["export", str(trials), "--to", "trc", "-o", str(out), "--force"]) == 0
    assert not (out / "trial1.trc").is_symlink() and not target.exists()
    assert sorted(p.name for p in out.iterdir()) == ["trial1.trc"]


@pytest.mark.parametrize("name", ["../../escaped", "ESCAPED_ABS"])
def test_a_name_outside_the_output_is_refused_by_export_and_check(trials, tmp_path, capsys, name):
    name = str(tmp_path / "abs") if name == "ESCAPED_ABS" else name
    meta = json.loads((trials / "trial1.json").read_text())
    meta["name"] = name
    (trials / "trial1.json").write_text(json.dumps(meta))
    out = tmp_path / "deep" / "er" / "out"
    assert cli.main(["export", str(trials), "--to", "csv", "-o", str(out)]) == 1
    assert "must be a plain name" in capsys.readouterr().err
    assert not (tmp_path / "escaped.csv").exists() and not (tmp_path / "abs.csv").exists()
    assert not (tmp_path / "deep" / "escaped.csv").exists()
    assert cli.main(["check", str(trials)]) == 1
    assert "FAIL trial1.json" in capsys.readouterr().out


def read_only_dir(tmp_path):
    """A folder this process cannot write in: chmod 555, or /sys for root (a read-only mount)."""
    if os.geteuid() != 0:
        place = tmp_path / "ro"
        place.mkdir()
        place.chmod(0o555)
        return place
    if os.access("/sys", os.W_OK) and os.path.isdir("/sys") and _writable("/sys"):
        pytest.skip("running as root with a writable /sys: no read-only place to try")
    return "/sys"


def _writable(folder) -> bool:
    try:
        open(os.path.join(folder, ".vaultbook-probe"), "w").close()  # noqa: SIM115
    except OSError:
        return False
    os.unlink(os.path.join(folder, ".vaultbook-probe"))
    return True


@pytest.mark.parametrize("where", ["missing", "directory", "read-only"])
def test_optimize_checks_its_output_before_the_search(trials, tmp_path, capsys, no_search, where):
    target = {
        "missing": tmp_path / "no" / "such" / "rows.csv",
        "directory": tmp_path / "adir.csv",
        "read-only": os.path.join(str(read_only_dir(tmp_path)), "rows.csv"),
    }[where]
    if where == "directory":
        target.mkdir()
    assert cli.main(["optimize", str(trials), "-o", str(target), "--force"]) == 1
    err = capsys.readouterr().err
    assert {"missing": "does not exist", "directory": "is a directory",
            "read-only": "cannot write in the folder"}[where] in err  # fmt: skip
    assert str(target) in err


def full_disk(monkeypatch):
    """Every fsync fails as on a full disk (the data written so far never reaches it)."""

    def fsync(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", fsync)


def test_a_full_disk_leaves_the_previous_table_and_a_rerun_works(trials, tmp_path, capsys,
                                                                  monkeypatch):  # fmt: skip
    out = tmp_path / "tables"
    out.mkdir()
    table = out / "squad.csv"
    table.write_text("the previous table\n")
    with monkeypatch.context() as m:
        full_disk(m)
        assert cli.main(["assess", str(trials), "-o", str(table), "--force"]) == 1
    err = capsys.readouterr().err
    assert "No space left on device" in err and "was not written (left as it was" in err
    assert "Traceback" not in err
    assert sorted(p.name for p in out.iterdir()) == ["squad.csv"]  # no temporary left
    assert table.read_text() == "the previous table\n"
    assert cli.main(["assess", str(trials), "-o", str(table), "--force"]) == 0
    assert "trial1" in table.read_text()


def test_a_full_disk_during_export_leaves_nothing_and_a_rerun_works(trials, tmp_path, capsys,
                                                                    monkeypatch):  # fmt: skip
    out = tmp_path / "out"
    with monkeypatch.context() as m:
        full_disk(m)
        assert cli.main(["export", str(trials), "--to", "trc", "-o", str(out)]) == 1
    assert "No space left on device" in capsys.readouterr().err
    assert list(out.iterdir()) == []  # no half TRC, no temporary
    assert cli.main(["export", str(trials), "--to", "trc", "-o", str(out)]) == 0  # no --force
    assert sorted(p.name for p in out.iterdir()) == ["trial1.trc"]
    assert len((out / "trial1.trc").read_text().splitlines()) > 6


def test_a_full_disk_during_a_trial_rewrite_keeps_the_old_trial(trials, monkeypatch):
    before = snapshot(trials)
    trial = film.load_trial(trials / "trial1.json")
    with monkeypatch.context() as m:
        full_disk(m)
        with pytest.raises(OSError, match="No space left"):
            film.save_trial(trial, trials, overwrite=True)
    assert snapshot(trials) == before
    film.save_trial(trial, trials, overwrite=True)
    assert sorted(p.name for p in trials.iterdir()) == ["trial1.csv", "trial1.json"]
