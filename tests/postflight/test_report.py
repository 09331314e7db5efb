"""Table IV.8 beside other postflights' extrema (postflight.report.table_iv8_comparison)."""

import numpy as np
import pytest

from vaultlib import postflight as pf
from vaultlib import thesis


def _flight(seed, n=30):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, 7)), rng.normal(size=(n, 7))


def test_table_iv8_sits_beside_the_mean_extrema():
    a, b = _flight(0), _flight(1)
    table = pf.table_iv8_comparison({"trials": [a, b], "simulation": [a]})
    lo, hi = thesis.postflight_bounds()
    assert list(table.index.names) == ["kind", "coordinate", "unit"] and len(table) == 14
    assert table.index[7] == ("velocity", "x1", "m/s")
    np.testing.assert_array_equal(table[("Table IV.8", "min")], lo.ravel())
    np.testing.assert_array_equal(table[("Table IV.8", "max")], hi.ravel())
    # the thesis's rule: the mean over trials of each trial's extreme
    mean_min = (np.stack([a[0].min(0), a[1].min(0)]) + np.stack([b[0].min(0), b[1].min(0)])) / 2
    np.testing.assert_allclose(table[("trials", "min")], mean_min.ravel())
    np.testing.assert_allclose(table[("simulation", "max")], np.r_[a[0].max(0), a[1].max(0)])
    assert list(table.columns.get_level_values(0).unique()) == ["Table IV.8", "trials",
                                                                 "simulation"]  # fmt: skip


def test_table_iv8_comparison_bad_input_names_the_source():
    q, qd = _flight(0)
    with pytest.raises(ValueError, match="'sim'"):
        pf.table_iv8_comparison({"sim": [(q, qd[:, :6])]})
    with pytest.raises(ValueError, match="'sim'"):
        pf.table_iv8_comparison({"sim": []})
    with pytest.raises(ValueError, match="'sim'"):
        pf.table_iv8_comparison({"sim": [q]})
