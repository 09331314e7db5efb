"""Files the tools themselves wrote (tests/data/real/, see its PROVENANCE.md), read as a user
would get them: each file of the corpus is one test, its markers, frames and rate checked
against what its own header says; real files edited the way real files break are refused,
naming the line."""

import csv
import re
from pathlib import Path

import numpy as np
import pytest

from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.import_trial import read_tracks

REAL = Path(__file__).resolve().parents[1] / "data" / "real"
TRC = sorted((REAL / "trc").glob("*.trc"))
DLC = sorted((REAL / "deeplabcut").glob("*.csv"))


def trc_header(path: Path) -> dict:
    lines = path.read_text(encoding="latin-1").splitlines()
    keys, values = lines[1].split("\t"), lines[2].split("\t")
    return {k: v.strip() for k, v in zip(keys, values, strict=False) if k}


def test_the_corpus_is_there_and_every_file_has_its_provenance():
    listed = (REAL / "PROVENANCE.md").read_text()
    files = TRC + DLC
    assert len(TRC) >= 2 and len(DLC) >= 2
    for path in files:
        assert f"`{path.relative_to(REAL).as_posix()}`" in listed, f"{path.name}: no provenance"


@pytest.mark.parametrize("path", TRC, ids=lambda p: p.name)
def test_real_trc_files_are_read_as_their_header_says(path):
    head = trc_header(path)
    tracks = read_tracks(path, plane="XY")
    assert tracks.tool == "trc" and tracks.units == head["Units"]
    assert len(tracks.names) == int(head["NumMarkers"])
    assert len(tracks.frames) == int(head["NumFrames"])
    rate = float(head["DataRate"])
    span = (tracks.time[-1] - tracks.time[0]) * rate  # frames, from times written to 1 ms
    assert span == pytest.approx(tracks.frames[-1] - tracks.frames[0], abs=1e-3 * rate)
    assert (np.diff(tracks.frames) == 1).all()


def test_a_real_trc_with_a_dropped_frame_is_refused_at_its_line(tmp_path):
    # OpenSim's Hamner file writes 3-decimal times (0.017 s for frame 2 at 60 Hz): they pass;
    # remove one row and number the frames on, and the time column gives the loss away
    src = REAL / "trc" / "opensim_hamner_subject02_running.trc"
    lines = src.read_text(encoding="latin-1").splitlines()
    first = next(i for i in range(5, len(lines)) if lines[i].strip())
    rows = lines[first:]
    del rows[10]
    renumbered = [f"{k + 1}\t" + r.split("\t", 1)[1] for k, r in enumerate(rows)]
    bad = tmp_path / "dropped.trc"
    bad.write_text("\n".join(lines[:first] + renumbered) + "\n", encoding="latin-1")
    words = rf"dropped\.trc: line {first + 11}: time 0\.183 s and frame 11 disagree with DataRate"
    with pytest.raises(TrialFormatError, match=words + r" = 60.*a frame is missing"):
        read_tracks(bad, plane="XY")


def dlc_header(path: Path):
    with path.open(newline="") as f:
        rows = [r for r in csv.reader(f) if any(c.strip() for c in r)]
    labels = [r[0] for r in rows[:4]]
    n_head = labels.index("coords") + 1
    coords = rows[n_head - 1]
    n_index = next(k for k in range(1, len(coords)) if coords[k])
    levels = [rows[labels.index(x)][n_index:] for x in ("individuals", "bodyparts") if x in labels]
    keys = list(zip(*levels, strict=True))
    return rows, n_head, n_index, coords, list(dict.fromkeys(keys))


@pytest.mark.parametrize("path", DLC, ids=lambda p: p.name)
def test_real_deeplabcut_files_are_read_as_their_header_says(path):
    rows, n_head, n_index, coords, parts = dlc_header(path)
    data = rows[n_head:]
    tracks = read_tracks(path)
    assert tracks.tool == "deeplabcut" and tracks.units == "pixel" and tracks.y_down
    assert len(tracks.names) == len(parts) and len(tracks.frames) == len(data)
    labelled = "likelihood" not in coords
    if labelled:  # the frame of each image is the number in its name, rows in frame order
        want = sorted(int(re.search(r"img0*(\d+)\.png", r[n_index - 1])[1]) for r in data)
        assert tracks.frames.tolist() == want and not tracks.low_confidence
        # an unlabelled body part is a gap, a label a point
        empty = sum(c.strip() == "" for r in data for c in r[n_index:])
        assert 2 * int(np.isnan(tracks.xy).any(axis=-1).sum()) == empty
    else:
        assert tracks.frames.tolist() == [int(r[0]) for r in data]
        lk = np.array([[float(r[k]) for k, c in enumerate(coords) if c == "likelihood"]
                       for r in data])  # fmt: skip
        assert int(np.isnan(tracks.xy).any(axis=-1).sum()) == int((lk < 0.6).sum())


def test_real_labelled_files_refuse_two_videos_and_a_frame_labelled_twice(tmp_path):
    src = (REAL / "deeplabcut" / "CollectedData_shaokai.csv").read_text().splitlines()
    two = tmp_path / "two.csv"
    two.write_text("\n".join(src[:4] + [src[4].replace("golden_mouse", "other_video", 1)]
                             + src[5:]) + "\n")  # fmt: skip
    with pytest.raises(TrialFormatError, match=r"two\.csv: labelled frames of 2 videos"):
        read_tracks(two)
    twice = tmp_path / "twice.csv"
    twice.write_text("\n".join(src + [src[5]]) + "\n")
    with pytest.raises(TrialFormatError, match=r"twice\.csv: rows 6 and 16 both label frame 393"):
        read_tracks(twice)
    image = tmp_path / "image.csv"
    image.write_text("\n".join(src[:3] + [src[3].replace("img0067.png", "frame_a.png")]
                               + src[4:]) + "\n")  # fmt: skip
    with pytest.raises(TrialFormatError, match=r"image\.csv: row 4: 'frame_a\.png' is neither"):
        read_tracks(image)
