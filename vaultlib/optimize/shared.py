"""One multistart search per book build, shared by the chapters that need it.

Chapters 4 and 5 both start from the best optimum of the same search
(``multistart("physical", starts=32, seed=0)``, about 20 s of CPU). When the environment
variable :data:`SHARED_ENV` names a directory, :func:`shared_multistart` keeps each search it
runs there as a file, and a later call with the same arguments reads it instead of searching
again. ``make book`` and ``make test`` set it to a folder of the run's own execution
directory, which ``tools/execute_chapters.py`` deletes before each run: a result never
outlives the run that computed it, so a change of code or data cannot meet a stale one.
Without the variable (a chapter opened in Jupyter, a script) it is :func:`multistart` itself.

The file's name is a SHA-256 of the arguments (the problem by its
:meth:`~vaultlib.optimize.pushoff.PushoffProblem.digest`: body, bounds, inputs, reading and
objective) and of the source of ``vaultlib``: another argument, another body or another code is
another file.
The search is deterministic, so a result read from the file is the one the call would compute.
"""

from __future__ import annotations

import hashlib
import inspect
import os
import pickle
import tempfile
from pathlib import Path

from vaultlib.optimize.multistart import MultistartResult, multistart
from vaultlib.optimize.pushoff import as_problem

__all__ = ["SHARED_ENV", "shared_multistart", "shared_key"]

SHARED_ENV = "VAULTBOOK_SHARED"
_PACKAGE = Path(__file__).resolve().parents[1]
_SIGNATURE = inspect.signature(multistart)


def _source_digest() -> bytes:
    """SHA-256 of every ``.py`` file of ``vaultlib`` (paths and contents, sorted)."""
    h = hashlib.sha256()
    for path in sorted(_PACKAGE.rglob("*.py")):
        h.update(str(path.relative_to(_PACKAGE)).encode())
        h.update(path.read_bytes())
    return h.digest()


def shared_key(formulation, **kwargs) -> str:
    """The file name of a search: a SHA-256 of its arguments and of ``vaultlib``'s source.

    The arguments are those :func:`~vaultlib.optimize.multistart` receives, defaults filled
    in and the problem resolved (``"physical"`` and ``PushoffProblem.thesis()`` are one search,
    and so are ``objective="full"`` and no ``objective``); ``jobs`` (the number of worker
    processes) and ``progress`` are left out: they do not change the result.
    """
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
    return f"multistart-{h.hexdigest()[:32]}.pickle"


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
        The search's result; read from the shared directory when an earlier call of this
        build ran the same search.
    """
    folder = os.environ.get(SHARED_ENV)
    if not folder:
        return multistart(formulation, **kwargs)
    folder = Path(folder)
    path = folder / shared_key(formulation, **kwargs)
    if path.is_file():
        with path.open("rb") as f:
            return pickle.load(f)
    result = multistart(formulation, **kwargs)
    folder.mkdir(parents=True, exist_ok=True)
    # written whole, then renamed: a chapter running beside never reads half a file
    with tempfile.NamedTemporaryFile(dir=folder, suffix=".part", delete=False) as f:
        pickle.dump(result, f, protocol=5)
    os.replace(f.name, path)
    return result
