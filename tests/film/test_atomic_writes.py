"""A trial is one atomic unit: readers never see a mixed pair, writers never both win.

Real files in ``tmp_path``: a thread rewrites a trial in a loop while this one loads it, two
writers of one name race, a writer is "killed" between its renames, and old trials (without
``data_sha256``) still load.
"""

from __future__ import annotations

import json
import os
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from trial_files import make_trial

from vaultlib import film
from vaultlib.film import output, pair, save
from vaultlib.film.checks import TrialFileNotFoundError


def version(shift: float) -> film.Trial:
    """The test trial moved forward by ``shift`` m, its description saying so."""
    base = make_trial(description=f"SYNTHETIC RECONSTRUCTION shift {shift}")
    joints = base.joints.copy()
    joints[..., 0] += shift
    return film.Trial(base.name, base.time, joints, base.frames, base.events, base.fps, base.meta)


def test_the_json_records_the_csv_hash_and_old_trials_still_load(tmp_path):
    csv_path, json_path = film.save_trial(make_trial(), tmp_path)
    meta = json.loads(json_path.read_text())
    assert meta["data_sha256"] == pair.sha256(csv_path.read_bytes())
    del meta["data_sha256"]  # a trial written before the key existed
    json_path.write_text(json.dumps(meta))
    assert film.load_trial(json_path).n_frames == 60


def test_a_reader_never_sees_a_mixed_pair_while_a_writer_rewrites(tmp_path):
    versions = {shift: version(shift) for shift in (0.0, 0.5)}
    film.save_trial(versions[0.0], tmp_path)
    stop, errors = threading.Event(), []

    def writer():
        k = 0
        while not stop.is_set():
            try:
                film.save_trial(versions[0.5 * (k % 2)], tmp_path, overwrite=True)
            except Exception as err:  # noqa: BLE001 - reported by the test below
                errors.append(err)
                return
            k += 1

    thread = threading.Thread(target=writer)
    thread.start()
    mixed = missing = loads = 0
    start = time.monotonic()
    try:
        while loads < 300 and time.monotonic() - start < 8:
            try:
                got = film.load_trial(tmp_path / "trialx.json")
            except TrialFileNotFoundError:
                missing += 1
                continue
            loads += 1
            shift = float(got.meta["description"].split()[-1])
            mixed += not np.allclose(got.joints, versions[shift].joints, atol=1e-6)
    finally:
        stop.set()
        thread.join()
    assert not errors, errors
    assert loads >= 100, loads
    assert (mixed, missing) == (0, 0), f"{mixed} mixed and {missing} not found of {loads} loads"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trialx.csv", "trialx.json"]


def test_of_two_concurrent_writers_of_one_name_exactly_one_succeeds(tmp_path, monkeypatch):
    real = save._write_csv
    first_in, second_done = threading.Event(), threading.Event()

    def slow(path, trial, decimals):  # the first writer waits inside its write for the second
        if not first_in.is_set():
            first_in.set()
            second_done.wait(5)
        return real(path, trial, decimals)

    monkeypatch.setattr(save, "_write_csv", slow)
    results = {}

    def write(who, shift, overwrite):
        try:
            film.save_trial(version(shift), tmp_path, overwrite=overwrite)
            results[who] = "ok"
        except (FileExistsError, BlockingIOError) as err:
            results[who] = err
        finally:
            if who == "second":
                second_done.set()

    for overwrite in (False, True):
        results.clear()
        first_in.clear()
        second_done.clear()
        first = threading.Thread(target=write, args=("first", 0.0, overwrite))
        first.start()
        assert first_in.wait(5)
        write("second", 0.5, overwrite)
        first.join()
        assert results["first"] == "ok" and results["second"] != "ok", results
        assert "another process is writing trial 'trialx'" in str(results["second"])
        got = film.load_trial(tmp_path / "trialx.json")
        assert got.meta["description"].endswith("shift 0.0")  # the winner's trial, whole
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trialx.csv", "trialx.json"]


def test_a_writer_killed_between_its_renames_leaves_the_old_trial(tmp_path, monkeypatch):
    film.save_trial(version(0.0), tmp_path)
    real, dead = os.replace, []

    def killed(src, dst):
        if dead or str(dst).endswith("trialx.json"):
            dead.append(dst)
            raise KeyboardInterrupt  # stands for SIGKILL after the CSV's rename
        return real(src, dst)

    monkeypatch.setattr(os, "replace", killed)
    monkeypatch.setattr(Path, "unlink", lambda self, missing_ok=False: None)  # no clean-up
    with pytest.raises(KeyboardInterrupt):
        film.save_trial(version(0.5), tmp_path, overwrite=True)
    monkeypatch.undo()
    # on disk: the new CSV under the old JSON, the old CSV pinned beside it, temporaries
    assert (
        pair.sha256((tmp_path / "trialx.csv").read_bytes())
        != json.loads((tmp_path / "trialx.json").read_text())["data_sha256"]
    )
    assert any(p.name.endswith(".pin") for p in tmp_path.iterdir())
    got = film.load_trial(tmp_path / "trialx.json")
    assert got.meta["description"].endswith("shift 0.0")
    assert np.allclose(got.joints, version(0.0).joints, atol=1e-6)
    film.save_trial(version(0.5), tmp_path, overwrite=True)  # the next writer goes through
    assert film.load_trial(tmp_path / "trialx.json").meta["description"].endswith("shift 0.5")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trialx.csv", "trialx.json"]


def test_a_csv_edited_by_hand_is_read_as_it_is(tmp_path):
    csv_path, json_path = film.save_trial(make_trial(), tmp_path)
    lines = csv_path.read_text().splitlines()
    lines[5] = lines[5][:-1] + ("1" if lines[5][-1] != "1" else "2")  # one digit changed
    csv_path.write_text("\n".join(lines) + "\n")
    assert film.load_trial(json_path).n_frames == 60


def test_a_bad_hash_value_is_refused_naming_the_key(tmp_path):
    _, json_path = film.save_trial(make_trial(), tmp_path)
    meta = json.loads(json_path.read_text())
    meta["data_sha256"] = "abc"
    json_path.write_text(json.dumps(meta))
    with pytest.raises(film.TrialFormatError, match="'data_sha256' must be"):
        film.load_trial(json_path)


@pytest.mark.parametrize("name", ["../../escaped", "/tmp/abs", "a/b", "..", "c\\d"])
def test_a_name_that_is_not_a_plain_file_name_is_refused(tmp_path, name):
    _, json_path = film.save_trial(make_trial(), tmp_path)
    meta = json.loads(json_path.read_text())
    meta["name"] = name
    json_path.write_text(json.dumps(meta))
    with pytest.raises(film.TrialFormatError, match="'name' = .* must be a plain name"):
        film.load_trial(json_path)
    with pytest.raises(ValueError, match="not a plain file name"):
        output.plain_name(name, source="x.json")


def test_a_symlink_at_the_target_is_replaced_not_followed(tmp_path):
    outside = tmp_path / "outside.txt"
    outside.write_text("keep me")
    (tmp_path / "out").mkdir()
    link = tmp_path / "out" / "table.csv"
    link.symlink_to(outside)
    with pytest.raises(FileExistsError, match="exists \\(a symbolic link\\)"):
        output.write_text(link, "new\n")
    output.write_text(link, "new\n", force=True)
    assert not link.is_symlink() and link.read_text() == "new\n"
    assert outside.read_text() == "keep me"
