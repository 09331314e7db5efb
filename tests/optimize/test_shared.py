"""vaultlib.optimize.shared: one multistart search per book build, read back exactly."""

import numpy as np
import pytest

from vaultlib.optimize import PushoffProblem, multistart, shared
from vaultlib.optimize.shared import (
    CACHE_ENV,
    SHARED_ENV,
    default_cache,
    once_per_version,
    shared_key,
    shared_multistart,
)


def test_without_the_variable_it_is_the_search_itself(tmp_path, monkeypatch):
    monkeypatch.delenv(SHARED_ENV, raising=False)
    monkeypatch.delenv(CACHE_ENV, raising=False)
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


CALLS = []


def slow_square(x, *, offset=0):
    """A stand-in for a deterministic computation of the thesis's problem."""
    CALLS.append(x)
    return x * x + offset


def test_once_per_version_computes_once_and_keeps_its_time(tmp_path, monkeypatch):
    monkeypatch.delenv(CACHE_ENV, raising=False)
    CALLS.clear()
    plain = once_per_version(slow_square, 3)
    assert (plain.value, plain.cached) == (9, False) and plain.seconds >= 0
    assert once_per_version(slow_square, 3).value == 9 and CALLS == [3, 3]  # no store: computed
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "store"))
    CALLS.clear()
    first = once_per_version(slow_square, 3)
    again = once_per_version(slow_square, 3)
    assert CALLS == [3] and not first.cached and again.cached
    assert again.value == 9 and again.seconds == first.seconds  # the computing run's time
    assert once_per_version(slow_square, 3, offset=1).value == 10 and CALLS == [3, 3]
    assert len(list((tmp_path / "store").glob("slow_square-*.pickle"))) == 2
    monkeypatch.setattr(shared, "_source_digest", lambda: b"another version")
    assert not once_per_version(slow_square, 3).cached and CALLS == [3, 3, 3]
    assert not list((tmp_path / "store").glob("*.part"))  # written whole, then renamed


def test_the_store_keeps_the_thesis_searches_only(tmp_path, monkeypatch):
    from vaultlib import film

    monkeypatch.delenv(SHARED_ENV, raising=False)
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "store"))
    thesis = shared_multistart("physical", starts=2, seed=3, jobs=1)
    assert [f.name for f in (tmp_path / "store").iterdir()] == [
        shared_key("physical", starts=2, seed=3)
    ]
    monkeypatch.delenv(film.ENV_VAR, raising=False)
    own = PushoffProblem.from_trials(film.load_trials())
    assert not own.is_thesis
    shared_multistart(own, starts=2, seed=3, jobs=1)  # depends on the trials: not kept
    assert len(list((tmp_path / "store").iterdir())) == 1

    def no_search(*args, **kwargs):
        raise AssertionError("searched again")

    monkeypatch.setattr(shared, "multistart", no_search)
    again = shared_multistart("physical", starts=2, seed=3, jobs=2)
    np.testing.assert_array_equal(again.best.x, thesis.best.x)
    assert default_cache() == tmp_path / "store"
    monkeypatch.delenv(CACHE_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_cache() == tmp_path / "xdg" / "vaultbook"
