"""Modern solvers on the push-off problem: results are feasible or say why they were moved."""

import numpy as np
import pytest

from vaultlib.optimize import implicit, modern


@pytest.fixture(scope="module")
def slsqp_runs():
    kw = {"maxiter": 15}
    return (
        modern.solve_modern("slsqp", "physical", **kw),
        modern.solve_modern("slsqp", "physical", restore_feasibility=False, **kw),
    )


def test_slsqp_result_is_feasible_and_projection_is_reported(slsqp_runs):
    restored, raw = slsqp_runs
    bounds = implicit.ProblemBounds.thesis()
    assert implicit.violations(restored.x, bounds) == []
    if implicit.violations(raw.x, bounds):
        # The solver stopped outside a bound: the restored point says so and stays close.
        assert "projected" in restored.runs[-1].message
        assert np.max(np.abs(restored.x - raw.x) / np.maximum(np.abs(raw.x), 1)) < 0.05
    else:
        np.testing.assert_array_equal(restored.x, raw.x)


def test_unknown_method_is_refused():
    with pytest.raises(ValueError, match="method must be one of"):
        modern.solve_modern("nelder-mead")
