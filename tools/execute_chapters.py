"""Execute every chapter once per run, two at a time, for both the book build and nbval.

``make book``, ``make test`` and ``make test-arith`` call this script before they build the
book or run nbval; the engine is :mod:`vaultlib.execute` (``vaultbook book`` uses the same),
whose docstring says what lands in ``--out`` (default ``_build/executed``, made fresh). A cell
that raises stops the run with the chapter's name and the traceback, as the ``-W`` build would.
``VAULTBOOK_DATA`` reaches every chapter through the environment; ``VAULTBOOK_CACHE`` never
does (every result of ``make`` is computed by its own run, see :mod:`vaultlib.optimize.shared`).

Printed on stderr: one line per chapter and the total, ``N chapter(s): S s of execution in
W s`` (``benchmarks/build_time.py`` reads it).

Usage: ``python tools/execute_chapters.py [--jobs N] [--out DIR] [notebooks/NN_name.md ...]``
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from vaultlib import execute
from vaultlib.optimize.shared import CACHE_ENV

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_OUT = ROOT / "_build" / "executed"


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("chapters", nargs="*", help="notebooks/NN_name.md (default: all)")
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    args = parser.parse_args(argv)
    if args.jobs < 1:
        parser.error("--jobs must be at least 1")
    try:
        paths = execute.chapters(args.chapters)
        print(f"executing {len(paths)} chapter(s), {args.jobs} at a time", file=sys.stderr,
              flush=True)  # fmt: skip
        # every result computed by this run: never read from vaultbook book's per-version store
        done = execute.run(paths, out=args.out.resolve(), jobs=args.jobs, env={CACHE_ENV: None})
    except (execute.ChapterError, FileNotFoundError) as err:
        print(err, file=sys.stderr)
        return 1
    print(f"{len(paths)} chapter(s): {sum(done.times.values()):.1f} s of execution in "
          f"{done.seconds:.1f} s", file=sys.stderr, flush=True)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
