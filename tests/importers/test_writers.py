"""Writers of tool layouts: TRC and CSV markers read back, the .mot's x1..x7 in degrees."""

import errno
import os

import numpy as np
import pytest
from signals import VAULT_BODY, vault_motion

from vaultlib import film, importers, kinematics
from vaultlib.importers.trc import read_trc
from vaultlib.importers.writers import export_trial, write_csv, write_mot, write_trc
from vaultlib.segments import JOINT_NAMES


@pytest.fixture(scope="module")
def trial():
    t, joints, ev = vault_motion()
    frames = np.arange(len(t)) + 11
    meta = {"name": "v", "subject_mass_kg": 60.0, "events": ev}
    return film.Trial("v", t, joints, frames, ev, 100.0, meta)


def test_trc_reads_back_in_plane_xy(tmp_path, trial):
    path = write_trc(trial, tmp_path / "v.trc")
    tracks = read_trc(path, plane="XY")
    assert tracks.names == JOINT_NAMES and tracks.units == "mm"
    np.testing.assert_array_equal(tracks.frames, trial.frames)
    np.testing.assert_allclose(tracks.xy / 1000.0, trial.joints, rtol=1e-14, atol=1e-15)
    events = [int(trial.frames[trial.events[k]]) for k in trial.events]
    back = importers.import_trial(path, plane="XY", events=events)
    np.testing.assert_allclose(back.joints, trial.joints, atol=1e-12)
    assert back.events == trial.events
    with pytest.raises(FileExistsError, match=r"v\.trc exists: nothing is overwritten"):
        write_trc(trial, path)


def test_csv_columns_and_values(tmp_path, trial):
    import pandas as pd

    df = pd.read_csv(write_csv(trial, tmp_path / "v.csv"))
    assert list(df.columns[:4]) == ["frame", "time_s", "wrist_x_m", "wrist_y_m"]
    np.testing.assert_array_equal(df["frame"], trial.frames)
    np.testing.assert_array_equal(df.iloc[:, 2:].to_numpy(), trial.joints.reshape(-1, 12))


def test_mot_header_and_coordinates_rebuild_the_joints(tmp_path, trial):
    path = write_mot(trial, tmp_path / "v.mot")
    lines = path.read_text().splitlines()
    assert lines[1:6] == ["version=1", f"nRows={trial.n_frames}", "nColumns=8",
                          "inDegrees=yes", "endheader"]  # fmt: skip
    assert lines[6].split("\t") == ["time"] + [f"x{k}" for k in range(1, 8)]
    table = np.array([ln.split("\t") for ln in lines[7:]], dtype=float)
    np.testing.assert_array_equal(table[:, 0], trial.time)
    q = table[:, 1:].copy()
    q[:, 2:] = np.radians(q[:, 2:])
    # The vault is rigid-bodied in VAULT_BODY: its coordinates rebuild the joints exactly.
    np.testing.assert_allclose(kinematics.q_to_joints(q, VAULT_BODY), trial.joints, atol=1e-12)
    # and a 90-degree forearm turn is 90 in the file: degrees, not radians
    span = np.ptp(table[:, 3])
    assert np.isclose(span, np.degrees(np.ptp(kinematics.joints_to_q(trial.joints)[:, 2])))


def test_export_trial_names_the_file(tmp_path, trial):
    assert export_trial(trial, tmp_path, to="mot") == tmp_path / "v.mot"
    with pytest.raises(ValueError, match="to must be one of"):
        export_trial(trial, tmp_path, to="xls")


@pytest.mark.parametrize("writer", [write_trc, write_csv, write_mot])
def test_a_writer_replaces_a_file_only_with_force(tmp_path, trial, writer):
    path = writer(trial, tmp_path / "v.out")
    first = path.read_text()
    path.write_text("the previous file\n")
    with pytest.raises(FileExistsError, match="pass force=True"):
        writer(trial, path)
    assert path.read_text() == "the previous file\n"
    assert writer(trial, path, force=True) == path and path.read_text() == first
    assert sorted(p.name for p in tmp_path.iterdir()) == ["v.out"]  # no temporary left


@pytest.mark.parametrize("to", ["trc", "csv", "mot"])
def test_a_failed_write_leaves_the_previous_file_and_no_temporary(tmp_path, trial, to,
                                                                  monkeypatch):  # fmt: skip
    target = tmp_path / f"v.{to}"
    target.write_text("the previous export\n")

    def fsync(fd):  # a full disk: what was written never reaches it
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", fsync)
    with pytest.raises(OSError, match=r"No space left on device: .*v\.\w+ was not written"):
        export_trial(trial, tmp_path, to=to, force=True)
    assert target.read_text() == "the previous export\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == [target.name]


def test_export_trial_refuses_a_name_that_is_not_plain(tmp_path, trial):
    escaping = film.Trial("../v", trial.time, trial.joints, trial.frames, trial.events,
                          trial.fps, trial.meta)  # fmt: skip
    with pytest.raises(ValueError, match="not a plain file name"):
        export_trial(escaping, tmp_path / "out", to="csv")
    assert not (tmp_path / "v.csv").exists()
