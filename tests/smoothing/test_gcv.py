"""Tests of vaultlib.smoothing.gcv: the GCV smoothing spline and its equivalent cut-off."""

import numpy as np
import pytest
from scipy import interpolate
from signals import FS, band_limited

from vaultlib.smoothing import cutoff, gcv
from vaultlib.smoothing.gcv import gcv_spline


def test_gcv_spline_reproduces_scipy_and_its_equivalent_cutoff():
    x, truth = band_limited(8, sigma=0.02)
    t = np.arange(len(x)) / FS
    res = gcv_spline(x, t)
    u = np.arange(len(x))  # scipy's own GCV in sample units
    assert np.allclose(res.smoothed, interpolate.make_smoothing_spline(u, x)(u), atol=1e-6)
    assert np.allclose(res.smoothed, res.spline(t))
    # the numerical half-gain point agrees with the continuous limit (lam dt)^(-1/4) / 2 pi
    assert res.cutoff == pytest.approx(res.cutoff_continuous, rel=0.03)
    assert res.gain[0] == pytest.approx(1.0, abs=1e-6)
    # smoothing helps: closer to the truth than the raw data
    assert np.sqrt(np.mean((res.smoothed - truth) ** 2)) < 0.7 * 0.02
    # time scaling: half the sampling rate halves the cut-off and multiplies lam by 2^3
    slow = gcv_spline(x, 2 * t)
    assert slow.cutoff == pytest.approx(res.cutoff / 2, rel=1e-5)
    assert slow.lam == pytest.approx(8 * res.lam, rel=1e-5)


def test_gcv_spline_bad_input():
    x, _ = band_limited(0)
    with pytest.raises(ValueError, match="t must"):
        gcv_spline(x, np.zeros(len(x)))
    with pytest.raises(ValueError, match="1-D"):
        gcv_spline(np.column_stack([x, x]), np.arange(len(x)) / FS)


def test_cutoff_re_exports_gcv():
    """cutoff.gcv_spline and cutoff.GCVSpline are gcv's."""
    for name in ["GCVSpline", "gcv_spline"]:
        assert getattr(cutoff, name) is getattr(gcv, name), name
