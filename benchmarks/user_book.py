"""A user's whole book on the tutorial's trial: ``vaultbook book --data`` timed against a baseline.

Run ``python benchmarks/user_book.py [--baseline REV] [--keep]``. The trial is the one the
tutorial of ``book/own-film.md`` imports (``data/examples/saut.csv``, its final ``vaultbook
import`` command). Each side gets a fresh directory, as a clone would be: the baseline a clone
at ``REV`` (default b705aba, the main of issue 24), the candidate the working tree's files;
both run in this environment (``.venv``: the same locked packages) with ``PYTHONPATH`` naming
their directory, so each side's ``vaultlib`` and chapters are the ones built. Timed, one
after the other in the same run:

1. the baseline's ``vaultbook book --data`` (its chapters one after the other, inside
   jupyter-book);
2. the candidate's, with an empty per-version store (``VAULTBOOK_CACHE``: the first build
   after installing a version, which computes the thesis's own results too);
3. the candidate's again (the store filled by 2: what every later build of any user's data
   costs). Every build runs the full own-data multistart (32 starts, both readings).

Printed: seconds of each, the ratios to the baseline, the target of issue 24 (<= 150 s for the
whole book on 2 cores), and the load average before and after (on a shared machine compare
ratios). Progress goes to stderr, each build's output to a log in the work folder.
"""

from __future__ import annotations

import argparse
import os
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from build_time import clone, copy_worktree, log  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "b705aba"
TARGET_S = 150.0
IMPORT = ("import saut.csv --units cm --fill-gaps 3 --events 14,34,113 --mass 68.9 "
          "--horse-end-x 3.2 -o mytrials")  # fmt: skip


def vaultbook(side: Path, args: list[str], *, cwd: Path, env: dict, out) -> float:
    """Run ``python -m vaultlib ARGS`` with ``side``'s vaultlib; return its wall time (s)."""
    env = {**env, "PYTHONPATH": str(side)}
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "vaultlib", *args], cwd=cwd, env=env, check=True,
                   stdout=out, stderr=subprocess.STDOUT)  # fmt: skip
    return time.perf_counter() - start


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--baseline", default=BASELINE)
    parser.add_argument("--keep", action="store_true", help="keep the work folder")
    args = parser.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="vaultbook-user-book-"))
    sides = {"baseline": work / "baseline", "candidate": work / "candidate"}
    clone(args.baseline, sides["baseline"])
    copy_worktree(sides["candidate"])
    env = {k: v for k, v in os.environ.items() if k not in ("VAULTBOOK_DATA", "MPLBACKEND")}
    env["VAULTBOOK_CACHE"] = str(work / "store")  # fresh: the candidate's first build fills it
    load_before = os.getloadavg()
    seconds = {}
    runs = [("baseline", "baseline"), ("candidate, first build", "candidate"),
            ("candidate, later builds", "candidate")]  # fmt: skip
    for i, (label, side) in enumerate(runs):
        folder = work / f"run{i}"
        folder.mkdir()
        (folder / "saut.csv").write_bytes((ROOT / "data" / "examples" / "saut.csv").read_bytes())
        with (work / f"run{i}.log").open("w") as out:
            vaultbook(sides[side], shlex.split(IMPORT), cwd=folder, env=env, out=out)
            log(f"{label}: building the book ...")
            seconds[label] = vaultbook(sides[side], ["book", "--data", "mytrials"],
                                       cwd=folder, env=env, out=out)  # fmt: skip
        log(f"{label}: {seconds[label]:.0f} s")
    base = seconds["baseline"]
    print(f"vaultbook book --data (the tutorial's trial), {os.cpu_count()} cores")
    for label, s in seconds.items():
        ratio = "" if label == "baseline" else f"  ({s / base:.2f} x the baseline)"
        target = (
            ""
            if label == "baseline"
            else f"  target <= {TARGET_S:.0f} s: " + ("met" if s <= TARGET_S else "missed")
        )
        print(f"  {label:<24} {s:6.0f} s{ratio}{target}")
    print(f"  load average before {load_before[0]:.2f}, after {os.getloadavg()[0]:.2f}")
    if args.keep:
        print(f"  work folder: {work}")
    else:
        subprocess.run(["rm", "-rf", str(work)], check=False)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
