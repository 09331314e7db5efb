"""The command line's warnings (issue 29, items 5, 7): ``warning: MESSAGE`` lines on stderr, each
doubt once, never Python's ``FILE:LINE: PlausibilityWarning:`` form; ``--skip-check`` overrides.

The bad file is real: the shipped trial1 exported as a TRC and imported with a mass of 140 (a
63.5 kg gymnast's mass in pounds), or a trial directory holding it with that mass.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import warnings

import pytest

from vaultlib import cli, film
from vaultlib.importers import writers

POUNDS = "pounds typed as kilograms? 140 lb is 63.5 kg"


@pytest.fixture(scope="module")
def trial1():
    return film.load_trial(film.data_dir() / "trial1.json")


@pytest.fixture
def export(trial1, tmp_path):
    """trial1 as a TRC, with the import options that rebuild it (but the mass)."""
    path = writers.write_trc(trial1, tmp_path / "trial1.trc")
    events = ",".join(str(trial1.meta["events"][k]) for k in ("hand_contact", "takeoff", "landing"))
    options = ["--horse-end-x", str(trial1.meta["horse"]["end_x_m"]), "--plane", "XY",
               "--events", events]  # fmt: skip
    return path, options


def heavy_trials(trial1, directory, names=("trial1",)):
    """A trial directory whose trials say 'subject_mass_kg' = 140."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the warning under test, written on purpose
        for name in names:
            meta = dict(trial1.meta, subject_mass_kg=140.0, data_file=f"{name}.csv")
            trial = film.Trial(name, trial1.time, trial1.joints, trial1.frames, trial1.events,
                               trial1.fps, meta)  # fmt: skip
            film.save_trial(trial, directory)
    return directory


def warning_lines(err: str) -> list[str]:
    assert "PlausibilityWarning" not in err and "UserWarning" not in err, err
    assert ".py:" not in err, f"a warning in Python's raw form:\n{err}"
    return [line for line in err.splitlines() if line.startswith("warning: ")]


def test_import_prints_the_mass_warning_once_as_a_warning_line(export, tmp_path):
    path, options = export
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-m", "vaultlib", "import", str(path), "--mass", "140",
                           *options, "-o", str(out)], capture_output=True, text=True,
                          env=dict(os.environ, PYTHONWARNINGS=""), check=False)  # fmt: skip
    assert done.returncode == 0, done.stderr
    lines = warning_lines(done.stderr)
    assert len(lines) == 1, done.stderr  # the export's doubt, not again for the trial written
    assert lines[0].startswith(f"warning: {path}: 'subject_mass_kg' = 140 kg is outside"), lines
    assert POUNDS in lines[0] and "--skip-check mass" in lines[0], lines[0]
    assert done.stderr.strip() == lines[0]  # nothing else on stderr
    assert f"wrote {out / 'trial1.csv'}" in done.stdout


@pytest.mark.parametrize("command", ["check", "assess", "export"])
def test_each_command_prints_a_trials_warning_once(trial1, tmp_path, capsys, command):
    trials = heavy_trials(trial1, tmp_path / "trials")
    extra = {"export": ["--to", "csv", "-o", str(tmp_path / "out")]}.get(command, [])
    assert cli.main([command, str(trials), *extra]) == 0
    lines = warning_lines(capsys.readouterr().err)
    assert len(lines) == 1, lines
    assert lines[0].startswith(f"warning: {trials / 'trial1.json'}: 'subject_mass_kg' = 140 kg")
    assert POUNDS in lines[0]


def test_two_trials_with_the_same_doubt_are_both_named(trial1, tmp_path, capsys):
    trials = heavy_trials(trial1, tmp_path / "trials", names=("a", "b"))
    assert cli.main(["assess", str(trials)]) == 0
    lines = warning_lines(capsys.readouterr().err)
    assert [line.split(": ")[1] for line in lines] == [str(trials / "a.json"),
                                                      str(trials / "b.json")]  # fmt: skip


def test_skip_check_records_the_override_and_silences_the_warning(export, tmp_path, capsys):
    path, options = export
    out = tmp_path / "out"
    args = ["import", str(path), "--mass", "140", *options, "-o", str(out), "--skip-check", "mass"]
    assert cli.main(args) == 0
    assert warning_lines(capsys.readouterr().err) == []
    assert json.loads((out / "trial1.json").read_text())["skip_checks"] == ["mass"]
    assert cli.main(["check", str(out)]) == 0
    assert warning_lines(capsys.readouterr().err) == []


def test_skip_check_lets_a_refused_film_through(trial1, tmp_path, capsys):
    """A 100 frames/s film labelled 120 is refused (its g); --skip-check gravity imports it."""
    relabelled = film.Trial("fast", trial1.frames / 120.0, trial1.joints, trial1.frames,
                            trial1.events, 120.0, dict(trial1.meta))  # fmt: skip
    path = writers.write_trc(relabelled, tmp_path / "fast.trc")
    events = ",".join(str(trial1.meta["events"][k]) for k in ("hand_contact", "takeoff", "landing"))
    horse = str(trial1.meta["horse"]["end_x_m"])
    args = ["import", str(path), "--mass", "68.92", "--plane", "XY", "--events", events,
            "--horse-end-x", horse, "-o", str(tmp_path / "out")]  # fmt: skip
    assert cli.main(args) == 1
    err = capsys.readouterr().err
    assert "the CM falls at g = 14.0" in err and "--skip-check gravity" in err, err
    assert cli.main([*args, "--skip-check", "gravity"]) == 0
    capsys.readouterr()
    assert film.load_trial(tmp_path / "out" / "fast.json").meta["skip_checks"] == ["gravity"]


def test_an_unknown_check_is_a_usage_error(export, tmp_path, capsys):
    path, options = export
    args = ["import", str(path), "--mass", "68.92", *options, "--skip-check", "gravty"]
    assert cli.main(args) == 2
    assert "invalid choice: 'gravty'" in capsys.readouterr().err
