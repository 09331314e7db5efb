"""Check that NumPy's limited SIMD dispatch really gives other arithmetic on this machine.

``make test-arith`` runs the unit tests and executes the chapters with
``NPY_DISABLE_CPU_FEATURES`` set (:data:`DISABLED`), so that NumPy's ufuncs take their
baseline kernels instead of the AVX2/FMA3 (X86_V3) and AVX-512 (X86_V4) ones this machine
would pick: the last bits of their results move, as they do on a computer with another
processor. The check is worth nothing if the variable changes nothing, so this script first
hashes a few ufuncs' results in a fresh interpreter with and without it and exits with 1 when
the hashes agree (a machine without those features: nothing to disable), saying so.

It also names the arithmetic a process computes with (:func:`fingerprint`): chapters 4 and 5
(:data:`PROCESSOR_DEPENDENT`) do not reproduce on other arithmetic yet, so their stored
notebooks record the fingerprint of the machine that executed them (``tools/refresh_notebooks.py``)
and nbval compares their numbers only where the fingerprint is the same
(``tools/nbval_executed.py``).

Usage: ``python tools/other_arithmetic.py`` (prints the variable's value to use on stdout).
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

# Chapters whose results change with the processor's arithmetic: the optimum of eq 34 is not
# unique (flat directions: the angular momentum inside its band, the contact time, the
# coefficients) and the local searches end at other points of that set when the last bits
# differ; chapter 5 simulates that point. Issue 23's open part.
PROCESSOR_DEPENDENT = ("04_optimization", "05_simulation")
CPUINFO_KEYS = ("vendor_id", "cpu family", "model", "model name", "stepping", "flags")
DISABLED = "X86_V3 X86_V4"  # NumPy 2.4's groups; the single names (AVX2, FMA3) are refused
PROBE = """
import hashlib, numpy as np
x = np.linspace(-3.0, 3.0, 200001)
h = hashlib.sha256()
for f in (np.tanh, np.exp, np.sin, np.cos, np.log1p, np.arctan):
    h.update(f(x if f is not np.log1p else np.abs(x)).tobytes())
h.update(np.exp(x.astype(np.float32)).tobytes())
print(h.hexdigest())
"""


def digest(disabled: str | None) -> str:
    """Hash of the probe's results in a fresh interpreter (``disabled``: the variable's value)."""
    env = {k: v for k, v in os.environ.items() if k != "NPY_DISABLE_CPU_FEATURES"}
    if disabled:
        env["NPY_DISABLE_CPU_FEATURES"] = disabled
    run = subprocess.run([sys.executable, "-W", "error", "-c", PROBE], env=env,
                         capture_output=True, text=True, check=True)  # fmt: skip
    return run.stdout.strip()


def fingerprint() -> str:
    """A short name of this process's floating-point arithmetic (16 hex digits).

    Made of what chooses the kernels: the processor (architecture and, on Linux, its model and
    feature flags), the SIMD targets NumPy dispatches to (``NPY_DISABLE_CPU_FEATURES``
    changes them), the BLAS and its core type, and the versions of NumPy and SciPy.
    """
    import numpy as np
    import scipy
    import scipy.linalg  # noqa: F401  (loads SciPy's BLAS, so that both BLAS are always listed)
    from numpy._core import _multiarray_umath as umath
    from threadpoolctl import threadpool_info

    cpu = {}
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        for line in cpuinfo.read_text().split("\n\n")[0].splitlines():
            key, _, value = line.partition(":")
            if key.strip() in CPUINFO_KEYS:
                cpu[key.strip()] = value.strip()
    features = umath.__cpu_features__
    blas = sorted((i.get("internal_api"), i.get("version"), i.get("architecture"))
                  for i in threadpool_info() if i.get("user_api") == "blas")  # fmt: skip
    facts = {
        "machine": platform.machine(), "cpu": cpu, "numpy": np.__version__,
        "scipy": scipy.__version__, "blas": blas,
        "dispatch": [t for t in umath.__cpu_dispatch__ if features.get(t)],
    }  # fmt: skip
    text = json.dumps(facts, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def main() -> int:
    here = digest(None)
    try:
        other = digest(DISABLED)
    except subprocess.CalledProcessError as err:  # e.g. a NumPy that knows no such group
        last = (err.stderr or "").strip().splitlines()[-1:] or ["(no message)"]
        print(f"NumPy refuses NPY_DISABLE_CPU_FEATURES={DISABLED!r} ({last[0]}): no other "
              "arithmetic to test with", file=sys.stderr)  # fmt: skip
        return 1
    if here == other:
        print(f"NPY_DISABLE_CPU_FEATURES={DISABLED!r} does not change NumPy's results on this "
              "machine (none of those features to disable): no other arithmetic to test with",
              file=sys.stderr)  # fmt: skip
        return 1
    print(DISABLED)
    return 0


if __name__ == "__main__":
    sys.exit(main())
