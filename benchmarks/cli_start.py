"""Start-up of the command line, against the code before lazy imports (issue 29, item 6).

Times, in fresh processes, ``python -m vaultlib --help``, a usage error (``check`` without its
directory, exit code 2), ``check`` of a directory holding one shipped trial (``trial2``), and
a usage error of ``import`` (whose arguments need the importers' formats, so it still loads
them), each the best of ``REPEATS`` wall times, for the baseline commit and for the working
tree, printed side by side with their ratio and the issue's targets (0.5 s for help and usage
errors, 1.5 s for ``check`` of one trial).

The baseline is a temporary ``git worktree`` of ``BASELINE`` (removed at the end), run with the
same interpreter and ``PYTHONPATH`` pointing at it; the working tree runs with ``PYTHONPATH``
pointing here. Each process runs in a scratch directory, so the directory it starts in never
shadows either tree, and each tree checks its own shipped trial. Run: ``.venv/bin/python
benchmarks/cli_start.py [REPEATS]`` (about a minute).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "b705aba"  # main before the command line imported lazily
REPEATS = 5
TRIAL = "trial2"  # the shipped trial that ``check`` reads (data/trials/TRIAL.csv + .json)
# (label, arguments, expected exit code, target in s or None); {trials}: one trial's directory
CASES = (
    ("--help", ["--help"], 0, 0.5),
    ("usage error (check)", ["check"], 2, 0.5),
    ("check, one trial", ["check", "{trials}"], 0, 1.5),
    ("usage error (import)", ["import", "x.csv"], 2, None),
)


def _env(tree: Path) -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(tree)}


def _best(tree: Path, args: list[str], code: int, cwd: Path, repeats: int) -> float:
    """Best wall time (s) of ``repeats`` runs of ``python -m vaultlib ARGS`` on ``tree``."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "vaultlib", *args], cwd=cwd,
                              env=_env(tree), capture_output=True, text=True)  # fmt: skip
        best = min(best, time.perf_counter() - t0)
        if done.returncode != code:
            raise RuntimeError(f"{tree}: vaultlib {' '.join(args)} exited {done.returncode}, "
                               f"not {code}:\n{done.stdout}{done.stderr}")  # fmt: skip
    return best


def _check_tree(tree: Path, cwd: Path) -> None:
    """Make sure ``PYTHONPATH=tree`` imports that tree's vaultlib, not the installed one."""
    code = "import vaultlib; print(vaultlib.__file__)"
    out = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=_env(tree),
                         capture_output=True, text=True, check=True).stdout  # fmt: skip
    if Path(out.strip()).resolve().parent != (tree / "vaultlib").resolve():
        raise RuntimeError(f"PYTHONPATH={tree} imports vaultlib from {out.strip()}")


def main(repeats: int = REPEATS) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = tmp / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base),
                        BASELINE], check=True, capture_output=True)  # fmt: skip
        try:
            trees = {BASELINE: base, "now": ROOT}
            times: dict[str, dict[str, float]] = {label: {} for label, *_ in CASES}
            for name, tree in trees.items():
                cwd = tmp / f"run-{name}"
                trials = cwd / "trials"
                trials.mkdir(parents=True)
                for suffix in (".csv", ".json"):
                    shutil.copy(tree / "data" / "trials" / f"{TRIAL}{suffix}", trials)
                _check_tree(tree, cwd)
                for label, args, code, _ in CASES:
                    args = [a.format(trials=trials) for a in args]
                    times[label][name] = _best(tree, args, code, cwd, repeats)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)],
                           check=True, capture_output=True)  # fmt: skip
    print(f"python -m vaultlib, best of {repeats} wall times (s); {BASELINE} against the tree")
    print(f"{'':22} {BASELINE:>8} {'now':>8} {'now/base':>9} {'target':>7}")
    for label, _, _, target in CASES:
        old, new = times[label][BASELINE], times[label]["now"]
        goal = f"{target:.1f}" if target is not None else "-"
        print(f"{label:22} {old:8.3f} {new:8.3f} {new / old:9.3f} {goal:>7}")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:]))
