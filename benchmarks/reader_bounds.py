"""Cost of refusing a malformed C3D or DeepLabCut .h5 file, against the readers before (issue 29).

Each file is a valid export with its declared size changed (the bad files of
``tests/importers/test_c3d_bounds.py`` and ``test_h5_bounds.py``, built with their helpers):
a 14 kB C3D declaring 4.29e9 frames (with and without points), a C3D declaring 5 000 frames it
does not hold, 85 kB ``.h5`` tables declaring 5e6 rows (table and fixed format) and 1e6 rows
(the most a reader accepts, none written); and, for scale, a valid C3D of 1e5 frames (9.6 MB)
and a valid ``.h5``. Each is read in a fresh process, by today's reader and by the reader of
the baseline commit (``git show REV:vaultlib/importers/c3d_reader.py`` and ``h5.py``, run on
today's vaultlib), printing the wall time, the peak resident memory above the state after the
imports (Linux's VmHWM after resetting it) and the outcome. The baseline runs under a 4 GB
address-space limit and a 10 s timeout, so a blow-up shows as MemoryError or ``timeout``
rather than exhausting the machine. Target (issue 29): a file under 10 MB costs < 1 s and
< 200 MB before its error. Run: ``.venv/bin/python benchmarks/reader_bounds.py [--baseline REV]``
(about a minute).
"""

from __future__ import annotations

import json
import resource
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "483b47b"  # main before the reader bounds of issue 29
BASELINE_LIMIT = 4 * 2**30  # address space (bytes) of a baseline process
TIMEOUT_S = 10.0
TARGET_S, TARGET_MB, SMALL_BYTES = 1.0, 200.0, 10 * 2**20
MODULES = {"c3d": "c3d_reader", "h5": "h5"}
sys.path[:0] = [str(ROOT / "tests"), str(ROOT / "tests" / "importers")]


def write_files(directory: Path) -> dict:
    """name -> (kind, path) of the measured files."""
    import numpy as np
    from exports import ENGLISH, write_c3d
    from test_c3d_bounds import change, parameters
    from test_h5_bounds import extended, fixed, valid

    xyz = np.zeros((40, 6, 3))
    xyz[..., 0] = np.arange(40)[:, None] * 10.0
    xyz[..., 2] = 1000.0
    good = write_c3d(directory / "good.c3d", xyz, list(ENGLISH)).read_bytes()
    params = parameters(good)
    end = params[("TRIAL", "ACTUAL_END_FIELD")][1]
    used = params[("POINT", "USED")][1]
    files = {}

    def c3d(name, data):
        path = directory / f"{name}.c3d"
        path.write_bytes(data)
        files[name] = ("c3d", path)

    c3d("C3D 4.29e9 frames, 0 points", change(change(change(good, 2, b"\0\0"), used, b"\0\0"),
                                              end, b"\xff" * 4))  # fmt: skip
    c3d("C3D 4.29e9 frames", change(good, end, b"\xff" * 4))
    c3d("C3D 5000 frames declared", change(good, end, struct.pack("<HH", 5000, 0)))
    data_start = (good[16] + 256 * good[17] - 1) * 512
    block = good[data_start : data_start + 40 * 96]
    big = change(good[:data_start], end, struct.pack("<I", 100_000)) + block * 2500
    c3d("C3D valid, 1e5 frames", big)
    for name, path in (
        ("h5 5e6 rows (table)", extended(directory / "t.h5", 5_000_000)),
        ("h5 5e6 rows (fixed)", fixed(directory / "f.h5", 5_000_000, 18)),
        ("h5 1e6 rows unwritten", extended(directory / "s.h5", 1_000_000)),
        ("h5 valid, 130 rows", valid(directory / "v.h5")),
    ):
        files[name] = ("h5", path)
    return files


def extract_baseline(directory: Path) -> None:
    for kind, module in MODULES.items():
        show = ["git", "show", f"{BASELINE}:vaultlib/importers/{module}.py"]
        text = subprocess.run(show, cwd=ROOT, capture_output=True, text=True, check=True).stdout
        (directory / f"_baseline_{kind}.py").write_text(text)


def _status_kb(key: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    raise RuntimeError(f"no {key} in /proc/self/status: this benchmark needs Linux")


def worker(code: str, kind: str, path: str, extra: str) -> dict:
    """One read in this (fresh) process: seconds and peak RSS (MB) above the state after imports."""
    import importlib
    import warnings

    warnings.simplefilter("ignore")
    sys.path.insert(0, extra)
    name = f"_baseline_{kind}" if code == "baseline" else f"vaultlib.importers.{MODULES[kind]}"
    module = importlib.import_module(name)
    read = module.read_c3d if kind == "c3d" else module.read_deeplabcut_h5
    options = {"plane": "XZ"} if kind == "c3d" else {}
    if kind == "h5":
        import pandas  # noqa: F401  (imported by the reader on its first call)
        import tables  # noqa: F401
    if code == "baseline":
        resource.setrlimit(resource.RLIMIT_AS, (BASELINE_LIMIT, BASELINE_LIMIT))
    Path("/proc/self/clear_refs").write_text("5")  # VmHWM := VmRSS
    base = _status_kb("VmRSS")
    began = time.perf_counter()
    try:
        tracks = read(path, **options)
        outcome = f"read {tracks.xy.shape[0]} frames"
    except MemoryError:
        outcome = "MemoryError"
    except Exception as err:
        outcome = type(err).__name__
    seconds = time.perf_counter() - began
    return {"seconds": seconds, "mb": (_status_kb("VmHWM") - base) / 1024, "outcome": outcome}


def measure(code: str, kind: str, path: Path, extra: str) -> dict:
    cmd = [sys.executable, __file__, "--worker", code, kind, str(path), extra]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        return {"seconds": TIMEOUT_S, "mb": float("nan"), "outcome": f"timeout ({TIMEOUT_S:g} s)"}
    if done.returncode != 0:
        return {"seconds": float("nan"), "mb": float("nan"), "outcome": done.stderr[-60:]}
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        extract_baseline(tmp)
        files = write_files(tmp)
        print(f"reading a malformed export: today vs {BASELINE} (fresh process each; MB above "
              "the imports)")  # fmt: skip
        head = f"{'file':28s} {'kB':>7s} | {'today s':>7s} {'MB':>6s} {'outcome':18s} | "
        print(head + f"{'before s':>8s} {'MB':>6s} outcome  | time before/today")
        worst = 0.0, 0.0
        for name, (kind, path) in files.items():
            now, old = (measure(code, kind, path, str(tmp)) for code in ("today", "baseline"))
            size = path.stat().st_size
            ratio = old["seconds"] / now["seconds"] if now["seconds"] > 0 else float("inf")
            print(f"{name:28s} {size / 1024:7.0f} | {now['seconds']:7.3f} {now['mb']:6.1f} "
                  f"{now['outcome']:18s} | {old['seconds']:8.3f} {old['mb']:6.1f} "
                  f"{old['outcome']}  | {ratio:.0f}x")  # fmt: skip
            if size < SMALL_BYTES and now["outcome"] == "TrialFormatError":
                worst = max(worst[0], now["seconds"]), max(worst[1], now["mb"])
        ok = worst[0] < TARGET_S and worst[1] < TARGET_MB
        print(f"worst refusal of a file under {SMALL_BYTES / 2**20:g} MB today: {worst[0]:.3f} s, "
              f"{worst[1]:.1f} MB; target < {TARGET_S:g} s and < {TARGET_MB:g} MB: "
              f"{'met' if ok else 'NOT met'}")  # fmt: skip


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        print(json.dumps(worker(*sys.argv[2:6])))
    else:
        if "--baseline" in sys.argv:
            BASELINE = sys.argv[sys.argv.index("--baseline") + 1]
        main()
