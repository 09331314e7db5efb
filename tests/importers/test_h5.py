"""DeepLabCut's .h5 (its default output), written here as analyze_videos writes it."""

import numpy as np
import pytest
from exports import ENGLISH, write_dlc_h5
from signals import vault_motion

from vaultlib import importers
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.h5 import read_deeplabcut_h5
from vaultlib.importers.registry import detect

pytest.importorskip("tables")
PARTS = tuple(n.lower() for n in ENGLISH)


@pytest.fixture(scope="module")
def pixels():
    t, joints, ev = vault_motion()
    px = np.stack([100.0 + joints[..., 0] / 0.004, 900.0 - joints[..., 1] / 0.004], axis=-1)
    return t, joints, ev, px


def test_single_animal_round_trip(tmp_path, pixels):
    t, joints, ev, px = pixels
    path = write_dlc_h5(tmp_path / "videoDLC_resnet50.h5", px, PARTS)
    assert detect(path) == "deeplabcut-h5"
    trial = importers.import_trial(path, fps=100.0, scale=0.004, origin=(100.0, 900.0),
                                   events=list(ev.values()))  # fmt: skip
    np.testing.assert_allclose(trial.joints, joints, atol=1e-9)
    assert trial.meta["import"]["tool"] == "deeplabcut-h5"


def test_multi_animal_names_individuals(tmp_path, pixels):
    _, _, _, px = pixels
    both = np.concatenate([px, px + 5.0], axis=1)
    inds = ["gymnast"] * 6 + ["coach"] * 6
    path = write_dlc_h5(tmp_path / "ma.h5", both, PARTS + PARTS, individuals=inds)
    tracks = read_deeplabcut_h5(path)
    assert tracks.names[:2] == ("gymnast/wrist", "gymnast/elbow")
    assert tracks.names[6] == "coach/wrist"
    np.testing.assert_allclose(tracks.xy[:, 6:], px + 5.0)
    one = write_dlc_h5(tmp_path / "ma1.h5", px, PARTS, individuals=["gymnast"] * 6)
    assert read_deeplabcut_h5(one).names == PARTS  # one individual: plain body parts


def test_low_likelihood_becomes_gaps_listed_by_frame(tmp_path, pixels):
    _, _, ev, px = pixels
    lk = np.ones(px.shape[:2])
    lk[60:63, 4] = 0.2
    path = write_dlc_h5(tmp_path / "lk.h5", px, PARTS, likelihood=lk)
    tracks = read_deeplabcut_h5(path)
    assert tracks.low_confidence == {"knee": [60, 61, 62]}
    with pytest.raises(TrialFormatError, match=r"knee \('knee'\): frames 60-62 \(some for a low"):
        importers.import_trial(path, fps=100.0, scale=0.004, events=list(ev.values()))


def test_broken_files(tmp_path, pixels):
    import pandas as pd

    _, _, _, px = pixels
    path = write_dlc_h5(tmp_path / "b.h5", px, PARTS)
    df = pd.read_hdf(path)
    df.drop(columns=df.columns[2]).to_hdf(tmp_path / "nolk.h5", key="df_with_missing")
    # one likelihood column dropped: neither predictions nor labels (which have none at all)
    with pytest.raises(TrialFormatError, match=r"nolk\.h5: some body parts have a likelihood and"):
        read_deeplabcut_h5(tmp_path / "nolk.h5")
    flat = df.copy()
    flat.columns = [f"c{k}" for k in range(flat.shape[1])]
    flat.to_hdf(tmp_path / "flat.h5", key="df_with_missing")
    with pytest.raises(TrialFormatError, match=r"flat\.h5: column levels \[None\]"):
        read_deeplabcut_h5(tmp_path / "flat.h5")
    df.to_hdf(tmp_path / "two.h5", key="a")
    df.to_hdf(tmp_path / "two.h5", key="b")
    with pytest.raises(TrialFormatError, match=r"two\.h5: the file holds 2 tables"):
        read_deeplabcut_h5(tmp_path / "two.h5")
    cut = tmp_path / "cut.h5"
    cut.write_bytes(path.read_bytes()[:4000])
    with pytest.raises(TrialFormatError, match=r"cut\.h5: not a pandas HDF5 table"):
        read_deeplabcut_h5(cut)
