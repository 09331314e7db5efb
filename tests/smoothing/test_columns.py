"""Tests of vaultlib.smoothing.columns: the selectors on every column at once."""

import numpy as np
import pytest
from signals import FS, band_limited

from vaultlib.smoothing import cutoff
from vaultlib.smoothing.columns import select_cutoffs


def _record(k=3, n=150):
    return np.column_stack([band_limited(s, n=n, sigma=0.01 * (s + 1))[0] for s in range(k)])


def _one_by_one(x, method, cutoffs):
    options = {"cutoffs": cutoffs} if cutoffs is not None and method in cutoff.GRID_METHODS else {}
    out = []
    for col in x.T:
        try:
            out.append(cutoff.select_cutoff(col, FS, method, **options))
        except ValueError:
            out.append(np.nan)
    return out


@pytest.mark.parametrize("cutoffs", [None, np.arange(1.0, 21.0), [1.0, 2.0]])
def test_select_cutoffs_is_select_cutoff_column_by_column(cutoffs):
    x = _record()
    chosen = select_cutoffs(x, FS, cutoff.METHODS, cutoffs=cutoffs)
    assert list(chosen) == list(cutoff.METHODS)
    for m, values in chosen.items():  # bit for bit, NaN where select_cutoff raises
        assert values.shape == (3,)
        np.testing.assert_array_equal(values, _one_by_one(x, m, cutoffs))
    if cutoffs is not None and len(cutoffs) == 2:
        assert np.isnan(chosen["sign_changes"]).all()  # the count never reaches (n - 1)/2


def test_batched_residuals_are_the_columns_residuals():
    x = _record(k=4)
    fc = np.array([3.0, 6.5, 12.0])
    batched = cutoff._residuals(x, FS, fc, 2, False)
    assert batched.shape == (4, 3, len(x))
    for j in range(4):
        assert batched[j].flags.c_contiguous
        np.testing.assert_array_equal(batched[j], cutoff._residuals(x[:, j], FS, fc, 2, False))


def test_select_cutoffs_refuses_bad_input():
    x = _record()
    for call, match in (
        (lambda: select_cutoffs(x, FS, ["eyeball"]), "methods"),
        (lambda: select_cutoffs(x[:, 0], FS), "shape"),
        (lambda: select_cutoffs(x[:5], FS), "samples"),
        (lambda: select_cutoffs(x, -1.0), "fs"),
        (lambda: select_cutoffs(x, FS, cutoffs=[5.0, 4.0]), "cutoffs"),
    ):
        with pytest.raises(ValueError, match=match):
            call()
