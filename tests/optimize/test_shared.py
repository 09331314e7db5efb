"""vaultlib.optimize.shared: one multistart search per book build, read back exactly."""

import numpy as np
import pytest

from vaultlib.optimize import PushoffProblem, multistart, shared
from vaultlib.optimize.shared import SHARED_ENV, shared_key, shared_multistart


def test_without_the_variable_it_is_the_search_itself(tmp_path, monkeypatch):
    monkeypatch.delenv(SHARED_ENV, raising=False)
    monkeypatch.chdir(tmp_path)
    got = shared_multistart("physical", starts=2, seed=3)
    want = multistart("physical", starts=2, seed=3)
    assert got.best.j_full == want.best.j_full
    np.testing.assert_array_equal(got.points, want.points)
    assert list(tmp_path.iterdir()) == []  # nothing written anywhere


def test_a_second_call_reads_the_first_calls_result_exactly(tmp_path, monkeypatch):
    monkeypatch.setenv(SHARED_ENV, str(tmp_path / "shared"))
    first = shared_multistart("physical", starts=2, seed=3, jobs=1)
    files = list((tmp_path / "shared").iterdir())
    assert [f.name for f in files] == [shared_key("physical", starts=2, seed=3)]

    def no_search(*args, **kwargs):
        raise AssertionError("searched again")

    monkeypatch.setattr(shared, "multistart", no_search)
    again = shared_multistart("physical", starts=2, seed=3, jobs=2)  # jobs: same result
    assert again.best.j_full == first.best.j_full
    np.testing.assert_array_equal(again.best.x, first.best.x)
    assert again.runs.drop(columns=["wall_s", "cpu_s"]).equals(
        first.runs.drop(columns=["wall_s", "cpu_s"])
    )
    with pytest.raises(AssertionError, match="searched again"):
        shared_multistart("physical", starts=2, seed=4)  # another seed: another search


def test_the_key_follows_arguments_and_code_not_jobs(monkeypatch):
    key = shared_key("physical", starts=32, seed=0)
    assert shared_key("physical", starts=32, seed=0, jobs=2) == key
    assert shared_key("physical", objective="full", starts=32, seed=0) == key  # the default
    assert shared_key(PushoffProblem.thesis(), starts=32, seed=0) == key  # the same problem
    others = {
        shared_key("as_printed", starts=32, seed=0),
        shared_key("physical", starts=32, seed=1),
        shared_key("physical", objective="penalties", starts=32, seed=0),
    }
    assert key not in others and len(others) == 3
    monkeypatch.setattr(shared, "_source_digest", lambda: b"other code")
    assert shared_key("physical", starts=32, seed=0) != key
