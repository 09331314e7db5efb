"""The thesis's redigitizing study, simulated (vaultlib.synthetic.redigitize), and the error
model calibrated on it (vaultlib.synthetic.noise.WHITE_M)."""

import numpy as np
import pytest

from vaultlib import thesis
from vaultlib.synthetic.noise import (
    PRECISION_M,
    REDIGITIZED_FRAMES,
    REDIGITIZING_MEAN_M,
    REDIGITIZING_SD_M,
    TOTAL_M,
    WHITE_M,
    white_from_redigitizing,
)
from vaultlib.synthetic.redigitize import redigitize, simulate_study

FS = 100.0


def _motion(n=60, shift=0.0):
    t = np.arange(n) / FS
    x = np.zeros((n, 6, 2))
    x[..., 0] = (3.0 * t + shift)[:, None]
    x[..., 1] = (1.5 + np.sin(4 * t))[:, None]
    return x


def test_the_constants_are_the_thesis_s():
    text = thesis.table("TEXT")["value"]
    assert REDIGITIZED_FRAMES == text["redigitized_frames"]
    assert 1000 * REDIGITIZING_MEAN_M == pytest.approx(text["redigitizing_mean_error"])
    assert 1000 * REDIGITIZING_SD_M == pytest.approx(text["redigitizing_error_sd"])
    assert 1000 * PRECISION_M == pytest.approx(text["digitizing_precision"])
    assert 1000 * TOTAL_M == pytest.approx(text["digitizing_error"])
    # the part drawn anew holds the board's precision and stays inside the stated total
    assert PRECISION_M < WHITE_M < TOTAL_M


def test_a_second_digitization_of_the_same_film_differs_by_the_white_parts_only():
    # the film's own error cancels: the distances depend neither on the motion nor on it
    a = redigitize(_motion(), np.random.default_rng(3), fs=FS)
    b = redigitize(_motion(shift=2.0), np.random.default_rng(3), fs=FS)
    np.testing.assert_allclose(a, b, atol=1e-12)
    assert a.shape == (REDIGITIZED_FRAMES * 6,)
    none = redigitize(_motion(), np.random.default_rng(3), fs=FS, white=0.0)
    np.testing.assert_allclose(none, 0.0, atol=1e-12)  # nothing drawn anew: no difference
    anew = redigitize(_motion(), np.random.default_rng(3), fs=FS, white=0.0, same_film=False)
    assert anew.mean() > 0.005  # another film error each time: they differ


def test_the_calibrated_model_gives_the_thesis_s_study():
    study = simulate_study(_motion(), fs=FS, studies=3000, seed=1)
    # the mean over studies: within 3 standard errors of the thesis's 1.305 cm
    se = study.means.std() / np.sqrt(len(study.means))
    assert abs(study.mean - REDIGITIZING_MEAN_M) < 3 * se
    # the Rayleigh distance predicts its s; the thesis's s lies inside one study's 90 % range
    assert study.sd == pytest.approx(np.sqrt(4 / np.pi - 1) * REDIGITIZING_MEAN_M, rel=0.03)
    lo, hi = study.range_of_sd()
    assert lo < REDIGITIZING_SD_M < hi
    lo, hi = study.range_of_mean()
    assert lo < REDIGITIZING_MEAN_M < hi


def test_the_board_s_precision_alone_cannot_give_the_thesis_s_study():
    before = simulate_study(_motion(), fs=FS, studies=1000, seed=1, white=PRECISION_M)
    assert before.range_of_mean()[1] < 0.5 * REDIGITIZING_MEAN_M


def test_white_from_redigitizing_is_the_rayleigh_mean_and_refuses_nonsense():
    rng = np.random.default_rng(0)
    s = 0.004
    d = np.linalg.norm(rng.normal(0, s, (200000, 2)) - rng.normal(0, s, (200000, 2)), axis=1)
    assert white_from_redigitizing(d.mean()) == pytest.approx(s, rel=0.01)
    with pytest.raises(ValueError, match="mean_distance"):
        white_from_redigitizing(0.0)
    with pytest.raises(ValueError, match="studies"):
        simulate_study(_motion(), fs=FS, studies=1)
    with pytest.raises(ValueError, match="truth_joints"):
        redigitize(np.zeros((3, 6, 2)), rng, fs=FS)
