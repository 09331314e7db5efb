"""Shared pytest configuration: the markers the tests use, one BLAS thread per test process,
and a per-version store (``VAULTBOOK_CACHE``) of the session's own, never the user's."""

import shutil

import pytest
from threadpoolctl import threadpool_limits

from vaultlib import film
from vaultlib.optimize.shared import CACHE_ENV

# Each pytest-xdist worker is one process per core already: OpenBLAS's own threads on top only
# wait on each other over the small matrices of these tests (on two shared cores the synthetic
# contact solve took 19 s of CPU with two BLAS threads, 1.7 s with one; it now runs on one
# itself, whatever its caller allows). Kept for the session.
_BLAS = None


def pytest_configure(config):
    global _BLAS
    config.addinivalue_line(
        "markers",
        "slow: builds the whole book on a trial directory (minutes each); "
        "run them alone with `pytest -m slow tests/test_own_data.py`",
    )
    if _BLAS is None:
        _BLAS = threadpool_limits(limits=1, user_api="blas")


@pytest.fixture(autouse=True)
def _session_store(tmp_path_factory, monkeypatch):
    """``vaultbook book`` builds of the tests share one store, fresh for each pytest run (the
    root of the run's temporary folders, shared by pytest-xdist's workers): the first build
    computes the thesis's own results, the others read them; ``~/.cache`` is never touched."""
    root = tmp_path_factory.getbasetemp()
    root = root.parent if root.name.startswith("popen-gw") else root
    monkeypatch.setenv(CACHE_ENV, str(root / "vaultbook-store"))


@pytest.fixture
def trials(tmp_path):
    """A trial directory holding a copy of the shipped trial1 (modules may define their own)."""
    directory = tmp_path / "trials"
    directory.mkdir()
    for ext in (".csv", ".json"):
        shutil.copy(film.data_dir() / f"trial1{ext}", directory / f"trial1{ext}")
    return directory
