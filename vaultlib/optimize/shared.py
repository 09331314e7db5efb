"""Searches computed once and reused: per book build, and (the thesis's) per vaultlib version.

Two stores, each a folder named by an environment variable; without the variable a call
simply computes (a chapter opened in Jupyter, a script, ``make book``'s defaults).

**Per build** (:data:`SHARED_ENV`). Chapters 4 and 5 both start from the best optimum of the
same search (``multistart(problem, starts=32, seed=0)``). When ``VAULTBOOK_SHARED`` names a
directory, :func:`shared_multistart` keeps each search it runs there as a file, and a later
call with the same arguments reads it instead of searching again. Every book build
(``make book``, ``make test``, ``vaultbook book``) sets it to a folder of its own that
:mod:`vaultlib.execute` makes fresh: a result never outlives the run that computed it.

**Per vaultlib version** (:data:`CACHE_ENV`). What does not depend on the trials (the
thesis's own Complex runs, the multistarts and the solver comparison on the thesis's problem)
is the same in every user's book. ``vaultbook book`` sets ``VAULTBOOK_CACHE``
(:func:`default_cache`, ``~/.cache/vaultbook`` unless told), and then
:func:`once_per_version` and :func:`shared_multistart` (for the thesis's problem only) keep
those results there: the first user build computes them, the next ones read them. ``make
book`` and ``make test`` never set it: CI computes every result.

A file's name is a SHA-256 of the call (the function, its arguments; a problem by its
:meth:`~vaultlib.optimize.pushoff.PushoffProblem.digest`) and of the source of ``vaultlib``:
other arguments, another body or other code is another file, and every result read is the one
the call computes on this machine. A file is written whole, then renamed, so a chapter running
beside never reads half of one.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import pickle
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from vaultlib.optimize.multistart import MultistartResult, multistart
from vaultlib.optimize.pushoff import as_problem

__all__ = [
    "CACHE_ENV",
    "SHARED_ENV",
    "Computed",
    "default_cache",
    "once_per_version",
    "shared_key",
    "shared_multistart",
]

SHARED_ENV = "VAULTBOOK_SHARED"
CACHE_ENV = "VAULTBOOK_CACHE"
_PACKAGE = Path(__file__).resolve().parents[1]
_SIGNATURE = inspect.signature(multistart)


@dataclass(frozen=True)
class Computed:
    """A result of :func:`once_per_version`.

    Attributes
    ----------
    value : object
        What the function returned.
    seconds : float
        Wall time of the computation (s), when it was computed (also for a cached result).
    cached : bool
        True when read from the per-version store rather than computed by this call.
    """

    value: Any
    seconds: float
    cached: bool


def _source_digest() -> bytes:
    """SHA-256 of every ``.py`` file of ``vaultlib`` (paths and contents, sorted)."""
    h = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        h.update(str(path.relative_to(_PACKAGE)).encode())
        h.update(path.read_bytes())
    return h.digest()


def default_cache() -> Path:
    """The per-version store ``vaultbook book`` uses: ``$VAULTBOOK_CACHE``, else
    ``$XDG_CACHE_HOME/vaultbook``, else ``~/.cache/vaultbook``. Safe to delete at any time."""
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "vaultbook"


def shared_key(formulation, **kwargs) -> str:
    """The file name of a search: a SHA-256 of its arguments and of ``vaultlib``'s source.

    The arguments are those :func:`~vaultlib.optimize.multistart` receives, defaults filled
    in and the problem resolved (``"physical"`` and ``PushoffProblem.thesis()`` are one search,
    and so are ``objective="full"`` and no ``objective``); ``jobs`` (the number of worker
    processes) and ``progress`` are left out: they do not change the result.
    """
    return f"multistart-{_search_key(formulation, kwargs)[0]}.pickle"


def _search_key(formulation, kwargs) -> tuple[str, bool]:
    """(hex key, whether the problem is the thesis's own) of a multistart call."""
    bound = _SIGNATURE.bind(formulation, **kwargs)
    bound.apply_defaults()
    args = dict(bound.arguments)
    problem = as_problem(args.pop("problem"), objective=args.pop("objective"),
                         bounds=args.pop("bounds"), inputs=args.pop("inputs"),
                         body=args.pop("body"))  # fmt: skip
    args = {k: v for k, v in sorted(args.items()) if k not in ("jobs", "progress")}
    args["problem"] = problem.digest()
    h = hashlib.sha256(_source_digest())
    h.update(pickle.dumps(args, protocol=5))
    return h.hexdigest()[:32], problem.is_thesis


def _read(path: Path):
    with path.open("rb") as f:
        return pickle.load(f)


def _write(path: Path, value) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.NamedTemporaryFile(dir=path.parent, suffix=".part", delete=False) as f:
        pickle.dump(value, f, protocol=5)
    os.replace(f.name, path)


def _version_store() -> Path | None:
    folder = os.environ.get(CACHE_ENV)
    return Path(folder) if folder else None


def shared_multistart(formulation, **kwargs) -> MultistartResult:
    """:func:`~vaultlib.optimize.multistart` run once per book build (see the module).

    Parameters
    ----------
    formulation : PushoffProblem or str
        The problem, or ``"as_printed"`` / ``"physical"`` (the thesis's problem in that
        reading).
    **kwargs
        Keyword arguments of :func:`~vaultlib.optimize.multistart`.

    Returns
    -------
    MultistartResult
        The search's result; read from the build's shared folder when an earlier call of this
        build ran the same search, or, for the thesis's problem, from the per-version store.
    """
    key, thesis = _search_key(formulation, kwargs)
    name = f"multistart-{key}.pickle"
    places = [Path(p) / name for p in (os.environ.get(SHARED_ENV),) if p]
    if thesis and (store := _version_store()) is not None:
        places.append(store / name)
    for path in places:
        if path.is_file():
            result = _read(path)
            break
    else:
        result = multistart(formulation, **kwargs)
    for path in places:
        if not path.is_file():
            _write(path, result)
    return result


def once_per_version(compute: Callable, /, *args, **kwargs) -> Computed:
    """``compute(*args, **kwargs)``, kept in the per-version store when one is set.

    Only for results that do not depend on the trials (the thesis's own problem): the key is
    the function's qualified name, its arguments (pickled) and ``vaultlib``'s source, never
    the data a book is built on.

    Parameters
    ----------
    compute : callable
        A deterministic function of vaultlib (its module and qualified name are the key's).
    *args, **kwargs
        Its arguments; they must pickle.

    Returns
    -------
    Computed
        The value, the seconds its computation took, and whether it was read from the store.
    """
    store = _version_store()
    if store is None:
        start = time.perf_counter()
        value = compute(*args, **kwargs)
        return Computed(value, time.perf_counter() - start, cached=False)
    h = hashlib.sha256(_source_digest())
    h.update(pickle.dumps((compute.__module__, compute.__qualname__, args, kwargs), protocol=5))
    path = store / f"{compute.__name__}-{h.hexdigest()[:32]}.pickle"
    if path.is_file():
        value, seconds = _read(path)
        return Computed(value, seconds, cached=True)
    start = time.perf_counter()
    value = compute(*args, **kwargs)
    seconds = time.perf_counter() - start
    _write(path, (value, seconds))
    return Computed(value, seconds, cached=False)
