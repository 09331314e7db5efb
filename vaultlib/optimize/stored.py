"""The book's optimum of the thesis's problem: one point of a flat optimal set, stored.

The optimum of eq 34 is not a point. Inside the angular momentum's band, along the contact
time and along most of the 42 coefficients, J does not change, and which point of that set a
local search ends at depends on its path. On another processor the last bits of the arithmetic
differ, every one of the 32 runs of :func:`vaultlib.optimize.multistart` ends elsewhere, and the
best J agrees to about 2e-7 while the contact time, the push-off's motion and the angular
momentum of the best point do not. Everything the book computes *from* the optimum (Table IV.7,
what limits it, the simulated vault, the coach's cues) would then change with the machine.

So the book fixes one point of the optimal set, stored in ``data/optimum/<formulation>.json``
by :func:`write` (``make optimum``: the best of ``multistart(formulation, starts=32, seed=0)``,
polished until a local search gains less than
:data:`vaultlib.optimize.limits.POLISH_TOL`), and every build checks that it is still an
optimum of the code it runs with (:func:`stored_optimum`): it meets every bound, and its J equals
the best J of that build's own search within :data:`REPRODUCE_RTOL` (the tolerance of a search
result in the book's reproducibility rule). A change of the objective, the bounds or the body
that moves the optimum therefore fails loudly, naming the file and the command that rewrites it.

Only the thesis's own problem is stored (Tables IV.4-IV.6 and the thesis's body, the default
data's gymnast): the optimum of a user's trials is the one their build's search finds.
"""

from __future__ import annotations

import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from vaultlib.optimize import implicit, ritz
from vaultlib.optimize import objective as obj
from vaultlib.optimize.limits import polished_point
from vaultlib.optimize.multistart import MultistartResult
from vaultlib.optimize.problem import make_result

__all__ = ["STORE_DIR", "SEARCH", "REPRODUCE_RTOL", "is_stored", "store_path", "stored_optimum",
           "write"]  # fmt: skip

STORE_DIR = Path(__file__).resolve().parents[2] / "data" / "optimum"
SEARCH = {"objective": "full", "starts": 32, "seed": 0}  # the search the stored point is from
REPRODUCE_RTOL = 1e-6  # the stored J and a build's best J agree within this (relative, >= 1)
COMMAND = "make optimum"


def store_path(formulation: str, *, folder: Path | None = None) -> Path:
    """``data/optimum/<formulation>.json`` (or the same name in ``folder``)."""
    obj._check_formulation(formulation)
    return (STORE_DIR if folder is None else Path(folder)) / f"{formulation}.json"


def is_stored(problem) -> bool:
    """Whether ``problem`` (a PushoffProblem) is one this module stores an optimum of: the
    thesis's own, with eq 34 (either reading)."""
    return problem.is_thesis and problem.objective == SEARCH["objective"]


def write(search: MultistartResult, *, folder: Path | None = None) -> Path:
    """Store the polished best point of ``search`` (the thesis's problem) as JSON.

    Parameters
    ----------
    search : MultistartResult
        A search of the thesis's problem; the book's is
        ``multistart(formulation, objective="full", starts=32, seed=0)`` (:data:`SEARCH`).
    folder : path, optional
        Default :data:`STORE_DIR`.

    Returns
    -------
    Path
        The file written: ``formulation``, the search's arguments, ``j`` (eq 34 at the point)
        and ``x`` (43 numbers: coefficients coordinate-major, then t_c in s), floats written
        so that they read back to the same bits.
    """
    if not is_stored(search.problem):
        raise ValueError("write: only the thesis's problem (Tables IV.4-IV.6, its body, eq 34) "
                         "is stored")  # fmt: skip
    p, z = polished_point(search)
    x = p.point(z)
    terms = obj.evaluate(x, p.inputs, p.body, formulation=p.formulation)  # p: the smooth problem
    path = store_path(p.formulation, folder=folder)
    path.parent.mkdir(parents=True, exist_ok=True)
    record = {
        "formulation": p.formulation,
        "search": f"multistart({p.formulation!r}, objective='full', starts={len(search.runs)}):"
        " the best point, polished (vaultlib.optimize.limits.polished_point)",
        "made_by": COMMAND,
        "j": float(terms.j),
        "x": [float(v) for v in x],
    }
    path.write_text(json.dumps(record, indent=1) + "\n")
    return path


def _read(path: Path) -> tuple[np.ndarray, float]:
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no stored optimum; `{COMMAND}` writes it")
    try:
        record = json.loads(path.read_text())
        x = np.array(record["x"], dtype=float)
        j = float(record["j"])
    except (ValueError, KeyError, TypeError) as e:
        raise ValueError(f"{path}: not a stored optimum ({e}); `{COMMAND}` rewrites it") from e
    if x.shape != (ritz.N_VARS,) or not np.all(np.isfinite(x)):
        raise ValueError(f"{path}: 'x' must hold {ritz.N_VARS} finite numbers, got shape "
                         f"{x.shape}; `{COMMAND}` rewrites it")  # fmt: skip
    return x, j


def stored_optimum(search: MultistartResult, *, folder: Path | None = None) -> MultistartResult:
    """``search`` with its best point replaced by the stored optimum, checked against it.

    Parameters
    ----------
    search : MultistartResult
        This build's ``multistart(formulation, objective="full", starts=32, seed=0)`` on the
        thesis's problem.
    folder : path, optional
        Default :data:`STORE_DIR`.

    Returns
    -------
    MultistartResult
        The same runs, starts and end points; ``best`` is the stored point (method
        ``"stored optimum"``, the search's evaluations and time).

    Raises
    ------
    ValueError
        ``search`` is not the thesis's problem; the file is not a stored optimum; its point
        violates a bound; or its J and the search's best J differ by more than
        :data:`REPRODUCE_RTOL` (the code or the problem changed: rerun ``make optimum``).
    """
    if not is_stored(search.problem):
        raise ValueError("stored_optimum: the stored optimum is the thesis's problem's; this "
                         "search has other bounds, inputs, body or objective")  # fmt: skip
    p = search.problem
    path = store_path(p.formulation, folder=folder)
    x, j_stored = _read(path)
    bad = implicit.violations(x, p.bounds)
    if bad:
        raise ValueError(f"{path}: the stored point violates " + "; ".join(bad)
                         + f"; `{COMMAND}` rewrites it")  # fmt: skip
    best = search.best
    result = make_result(x, runs=best.runs, nfev=best.nfev, wall=best.wall_time,
                         start=best.start, method="stored optimum", problem=p)  # fmt: skip
    tol = REPRODUCE_RTOL * max(1.0, abs(result.j_full))
    for what, j in (("the J it was stored with", j_stored), ("this build's best J", best.j_full)):
        if abs(result.j_full - j) > tol:
            raise ValueError(
                f"{path}: J at the stored point is {result.j_full:.9g}, {what} is {j:.9g}: "
                f"they differ by more than {REPRODUCE_RTOL:g} (relative), so the objective, "
                f"the bounds or the search changed; `{COMMAND}` rewrites the file"
            )
    return replace(search, best=result)


def main(argv=None) -> int:
    """``python -m vaultlib.optimize.stored``: search and store both readings (progress on
    stderr, the files written on stdout)."""
    from vaultlib.optimize.multistart import multistart

    for formulation in obj.FORMULATIONS:
        print(f"stored optimum: searching the {formulation} reading ...", file=sys.stderr)
        search = multistart(formulation, jobs=2, progress=True, **SEARCH)
        print(write(search))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
