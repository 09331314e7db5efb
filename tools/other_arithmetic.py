"""Check that NumPy's limited SIMD dispatch really gives other arithmetic on this machine.

``make test-arith`` runs the unit tests and executes the chapters with
``NPY_DISABLE_CPU_FEATURES`` set (:data:`DISABLED`), so that NumPy's ufuncs take their
baseline kernels instead of the AVX2/FMA3 (X86_V3) and AVX-512 (X86_V4) ones this machine
would pick: the last bits of their results move, as they do on a computer with another
processor. The check is worth nothing if the variable changes nothing, so this script first
hashes a few ufuncs' results in a fresh interpreter with and without it and exits with 1 when
the hashes agree (a machine without those features: nothing to disable), saying so.

Usage: ``python tools/other_arithmetic.py`` (prints the variable's value to use on stdout).
"""

from __future__ import annotations

import os
import subprocess
import sys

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
