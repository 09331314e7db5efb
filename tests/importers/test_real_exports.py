"""More files the tools wrote (tests/data/real/, see its PROVENANCE.md): DeepLabCut's .h5 beside
its CSV, OpenSim's .mot as the model of the one vaultlib writes, and Kinovea 0.8's tracks, each
timed from its own start and placed from its own first point."""

import re
from pathlib import Path

import numpy as np
import pytest
from signals import vault_motion

from vaultlib import film
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.import_trial import read_tracks
from vaultlib.importers.writers import write_mot

REAL = Path(__file__).resolve().parents[1] / "data" / "real"
H5 = sorted((REAL / "deeplabcut").glob("*.h5"))
MOT = sorted((REAL / "mot").glob("*.mot"))
KVA = REAL / "kinovea" / "kinovea_sample_complete.kva"
KVA_FPS = 59.94


def test_the_h5_and_mot_corpus_is_there():
    assert len(H5) >= 2 and len(MOT) >= 2
    assert {p.with_suffix(".csv").exists() for p in H5} == {True}  # each beside its CSV


@pytest.mark.parametrize("path", H5, ids=lambda p: p.name)
def test_real_deeplabcut_h5_is_read_as_its_table_says_and_as_its_csv(path):
    import pandas as pd

    with pd.HDFStore(path, mode="r") as store:
        assert store.keys() == ["/df_with_missing"]
        df = store["df_with_missing"]
    coords = df.columns.get_level_values("coords")
    labelled = "likelihood" not in set(coords)
    tracks = read_tracks(path)
    assert tracks.tool == "deeplabcut-h5" and tracks.units == "pixel" and tracks.y_down
    assert len(tracks.frames) == df.shape[0]
    assert len(tracks.names) == df.shape[1] // (2 if labelled else 3)
    if labelled:  # certain points; an unlabelled body part (NaN in the table) is a gap
        assert not tracks.low_confidence
        images = [i[-1] if isinstance(i, tuple) else i for i in df.index]
        want = sorted(int(re.search(r"img0*(\d+)\.png", str(i))[1]) for i in images)
        assert tracks.frames.tolist() == want
        assert 2 * int(np.isnan(tracks.xy).any(axis=-1).sum()) == int(df.isna().to_numpy().sum())
    else:
        assert tracks.frames.tolist() == df.index.tolist()
    csv = read_tracks(path.with_suffix(".csv"))
    assert csv.names == tracks.names
    keep = np.isin(tracks.frames, csv.frames)  # a trimmed CSV holds the first images only
    assert keep.sum() == len(csv.frames)
    np.testing.assert_array_equal(tracks.frames[keep], csv.frames)
    np.testing.assert_array_equal(tracks.xy[keep], csv.xy)  # NaN where NaN, else the same


def test_a_real_labelled_h5_with_a_frame_labelled_twice_is_refused(tmp_path):
    import pandas as pd

    df = pd.read_hdf(REAL / "deeplabcut" / "CollectedData_Pranav.h5")
    twice = pd.concat([df, df.iloc[[3]]])
    twice.to_hdf(tmp_path / "twice.h5", key="df_with_missing")
    with pytest.raises(TrialFormatError, match=r"twice\.h5: rows 4 and 117 of the table both "
                       r"label frame 3; keep one"):  # fmt: skip
        read_tracks(tmp_path / "twice.h5")


def mot_header(path: Path) -> dict:
    """An OpenSim motion file's header as OpenSim reads it: the lines up to ``endheader`` (a
    name, ``key=value`` lines, maybe blank or comment lines), then the column labels."""
    lines = path.read_text(encoding="utf-8").splitlines()
    end = next(i for i, line in enumerate(lines) if line.strip() == "endheader")
    head = lines[:end]
    pairs = [[c.strip() for c in line.split("=", 1)] for line in head if "=" in line]
    keys, values = [k for k, _ in pairs], dict(pairs)
    body = [line for line in lines[end + 1 :] if line.strip()]
    labels = [c.strip() for c in body[0].split("\t")]
    rows = [[float(c) for c in line.split()] for line in body[1:]]
    return {"name": head[0], "keys": keys, "values": values, "labels": labels, "rows": rows,
            "head": head}  # fmt: skip


def check_mot_layout(h: dict) -> None:
    """What OpenSim's readers need: a name line, nRows and nColumns (time counted) true to the
    table, inDegrees yes or no, no header line that looks like data (OpenSim 4 then stops:
    "Missing end of header block"), 'time' the first label, times increasing."""
    assert "=" not in h["name"] and h["name"].strip()
    assert {"nRows", "nColumns", "inDegrees"} <= set(h["keys"])
    assert int(h["values"]["nRows"]) == len(h["rows"])
    assert int(h["values"]["nColumns"]) == len(h["labels"]) == len(h["rows"][0])
    assert {len(r) for r in h["rows"]} == {len(h["labels"])}
    assert h["values"]["inDegrees"] in ("yes", "no")
    assert not any(re.fullmatch(r"[0-9][0-9. \t-]+", line) for line in h["head"])
    assert h["labels"][0] == "time"
    assert (np.diff([r[0] for r in h["rows"]]) > 0).all()


@pytest.mark.parametrize("path", MOT, ids=lambda p: p.name)
def test_real_opensim_mot_headers_are_as_opensim_writes_them(path):
    check_mot_layout(mot_header(path))


def test_the_mot_vaultlib_writes_has_opensims_header(tmp_path):
    t, joints, ev = vault_motion()
    trial = film.Trial("v", t, joints, np.arange(len(t)) + 11, ev, 100.0,
                       {"name": "v", "subject_mass_kg": 60.0, "events": ev})  # fmt: skip
    ours = mot_header(write_mot(trial, tmp_path / "v.mot"))
    check_mot_layout(ours)
    assert len(ours["rows"]) == trial.n_frames and ours["labels"][1:] == [
        f"x{k}" for k in range(1, 8)
    ]
    # the same keys, in the same order, as OpenSim's own minimal header and its IK output
    for path in MOT:
        theirs = mot_header(path)
        assert ours["keys"] == theirs["keys"] == ["version", "nRows", "nColumns", "inDegrees"]
        assert ours["values"]["version"] == theirs["values"]["version"] == "1"
    assert ours["values"]["inDegrees"] == "yes"


# Kinovea 0.8: a track's points are timed from its TimePosition and placed from its first point
# (Track.cs at 2d174eb: "time was stored in relative value"; TrackPointsToXml: "The coordinate
# system defaults to the first point, but can be specified by user")


def two_tracks(tmp_path, *, frames_later: float, moved=(10, 20), origin=None) -> Path:
    """A copy of the real .kva with a second track in Kinovea 0.8's own layout: the first
    track's XML with another name and TimePosition, its pixels moved by ``moved`` (its user
    coordinates, written from its own first point, are then unchanged)."""
    text = KVA.read_text(encoding="utf-8-sig")
    track = re.search(r"    <Track>.*?</Track>\n", text, flags=re.S)[0]
    start = int(re.search(r"<TimePosition>(\d+)</TimePosition>", track)[1])
    second = track.replace(f"<TimePosition>{start}<", f"<TimePosition>"
                           f"{start + round(frames_later * 1502)}<", 1)  # fmt: skip
    second = second.replace('Text="Traj"', 'Text="Traj2"')
    second = re.sub(r">(\d+);(\d+);(\d+)</TrackPoint>",
                    lambda m: f">{int(m[1]) + moved[0]};{int(m[2]) + moved[1]};{m[3]}</TrackPoint>",
                    second)  # fmt: skip
    text = text.replace(track, track + second)
    if origin is not None:
        text = text.replace("<CoordinatesOrigin>-1;-1<", f"<CoordinatesOrigin>{origin}<")
    path = tmp_path / "two.kva"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("later", [5, -3])
def test_two_real_kva_tracks_with_their_own_time_positions_share_one_time_axis(tmp_path, later):
    one = read_tracks(KVA, fps=KVA_FPS)
    two = read_tracks(two_tracks(tmp_path, frames_later=later), fps=KVA_FPS)
    assert two.names == ("Traj", "Traj2")
    seen = ~np.isnan(two.xy).any(axis=-1)
    f1, f2 = two.frames[seen[:, 0]], two.frames[seen[:, 1]]
    np.testing.assert_array_equal(f1, one.frames)
    np.testing.assert_array_equal(f2, one.frames + later)  # its TimePosition, in frames
    assert two.frames[0] == min(f1[0], f2[0]) and two.frames[-1] == max(f1[-1], f2[-1])
    assert (np.diff(two.frames) == 1).all()
    np.testing.assert_allclose(two.time, two.frames / KVA_FPS)
    np.testing.assert_array_equal(two.xy[seen[:, 0], 0], one.xy[:, 0])
    # the second track, written from its own first point, is moved onto the first's origin:
    # 10 px right, 20 px lower (y up)
    np.testing.assert_allclose(two.xy[seen[:, 1], 1], one.xy[:, 0] + [10, -20])
    assert any("moved onto the origin of track 'Traj'" in n for n in two.notes)
    assert sum("shifted by its TimePosition" in n for n in two.notes) == 2


def test_real_kva_tracks_with_a_coordinate_origin_set_are_not_moved(tmp_path):
    one = read_tracks(KVA, fps=KVA_FPS)
    two = read_tracks(two_tracks(tmp_path, frames_later=5, origin="100;400"), fps=KVA_FPS)
    seen = ~np.isnan(two.xy).any(axis=-1)
    # a user origin: Kinovea wrote both from it (here the copied values, as they are)
    np.testing.assert_array_equal(two.xy[seen[:, 1], 1], one.xy[:, 0])
    assert not any("moved onto the origin" in n for n in two.notes)


def test_a_real_kva_track_off_the_frames_of_the_others_is_refused(tmp_path):
    path = two_tracks(tmp_path, frames_later=5.5)
    words = r"timestamp \d+ is 324\.\d+ frames from the time origin 0, not a whole frame"
    with pytest.raises(TrialFormatError, match=r"two\.kva: track 'Traj2', point 1: " + words):
        read_tracks(path, fps=KVA_FPS)
