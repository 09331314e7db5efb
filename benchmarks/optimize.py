"""Benchmark of the push-off optimization: the thesis's Complex procedure beside scipy solvers.

Run ``python benchmarks/optimize.py [--formulation as_printed|physical] [--seed N]``. Every
solver starts from the same LP start (tables alone, largest t_c) and solves the same scaled
problem (eq 34, 168 implicit constraints); printed: J (eq 34), the penalty-only part, the
number of objective evaluations (points), wall time, and each ratio to the Complex run.
"""

from __future__ import annotations

import argparse
import time

from vaultlib.optimize import implicit, reproduce_thesis
from vaultlib.optimize.modern import solve_modern


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--formulation", default="as_printed", choices=("as_printed", "physical"))
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    t0 = time.perf_counter()
    ref = reproduce_thesis(args.formulation, seed=args.seed)
    total = time.perf_counter() - t0
    rows = [("complex x3 (thesis)", ref, total)]
    for method in ("slsqp", "trust-constr", "differential_evolution"):
        t0 = time.perf_counter()
        res = solve_modern(method, formulation=args.formulation, seed=args.seed)
        rows.append((method, res, time.perf_counter() - t0))
    print(f"formulation: {args.formulation}, seed {args.seed}")
    head = f"{'solver':22s} {'J':>10s} {'J_pen':>10s} {'nfev':>9s} {'wall s':>8s}"
    print(head + f" {'nfev/Cx':>8s} {'wall/Cx':>8s} {'feasible':>8s}")
    for name, res, wall in rows:
        ok = not implicit.violations(res.x, tol=1e-6)
        print(
            f"{name:22s} {res.j_full:10.4f} {res.j_penalties:10.4g} {res.nfev:9d} {wall:8.2f} "
            f"{res.nfev / ref.nfev:8.2f} {wall / total:8.2f} {str(ok):>8s}"
        )


if __name__ == "__main__":
    main()
