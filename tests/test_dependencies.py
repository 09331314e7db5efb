"""The dependency declarations, read as a packager reads them, against the code and the locks.

* every outside module vaultlib imports (also inside functions) comes from a distribution that
  ``pyproject.toml`` declares in ``dependencies`` (so ``pip install -e .`` brings it), or, for
  an import guarded by ``try: ... except ImportError``, in one of its extras;
* ``requirements.lock`` (``make lock``) pins a version inside every declared range, of
  ``pyproject.toml`` and of ``requirements.txt``, with hashes, and nothing outside it;
* ``requirements-lowest.lock`` pins every direct dependency at exactly its lower bound, so the
  lowest-versions job (``make test-lowest``) tests the bounds as written;
* playwright is pinned exactly.
"""

import re
import tomllib
from importlib.metadata import packages_distributions
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version
from scripts import load_script

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^ \\;]+)", re.MULTILINE)


def _check_imports():
    return load_script("tools/check_imports.py")


def locked(path: Path) -> dict[str, Version]:
    """Name -> pinned version of a lock file written by ``uv pip compile``."""
    text = path.read_text()
    pins = {canonicalize_name(n): Version(v) for n, v in PIN.findall(text)}
    entries = re.split(r"\n(?=[A-Za-z0-9])", text.split("\n", 2)[-1])
    unhashed = [e.split()[0] for e in entries if "==" in e and "--hash=sha256:" not in e]
    assert not unhashed, f"{path.name}: pins without hashes: {unhashed}"
    return pins


def declared(*, extras: bool) -> list[Requirement]:
    reqs = [Requirement(r) for r in PYPROJECT["dependencies"]]
    if extras:
        for group in PYPROJECT["optional-dependencies"].values():
            reqs += [Requirement(r) for r in group]
    return reqs


def _undeclared(modules: dict[str, list[str]], reqs: list[Requirement]) -> dict[str, list[str]]:
    names = {canonicalize_name(r.name) for r in reqs}
    providers = packages_distributions()  # module -> distributions, of what is installed here
    return {
        module: sorted(set(importers))
        for module, importers in modules.items()
        # an optional module not installed here is known by its own name (c3d, kineticstoolkit)
        if not {canonicalize_name(d) for d in providers.get(module, [module])} & names
    }


def test_every_outside_module_vaultlib_needs_is_a_declared_dependency():
    needed = _check_imports().outside_imports(optional=False)
    missing = _undeclared(needed, declared(extras=False))
    assert not missing, f"imported by vaultlib but not in [project].dependencies: {missing}"


def test_every_optional_import_is_declared_in_an_extra():
    optional = _check_imports().outside_imports(optional=True)
    missing = _undeclared(optional, declared(extras=True))
    assert not missing, f"optional imports of vaultlib in no extra of pyproject.toml: {missing}"


def test_outside_imports_are_found_inside_functions_and_guards_are_told_apart(tmp_path):
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "m.py").write_text(
        "import os\nfrom . import x\nimport numpy.linalg\n"
        "def f():\n    from PIL import Image\n"
        "def g():\n    try:\n        import c3d\n    except ImportError:\n        raise\n"
        "    try:\n        import tqdm\n    except ValueError:\n        pass\n"
    )
    check = _check_imports()
    assert sorted(check.outside_imports(pkg)) == ["PIL", "c3d", "numpy", "tqdm"]
    assert sorted(check.outside_imports(pkg, optional=False)) == ["PIL", "numpy", "tqdm"]
    assert check.outside_imports(pkg, optional=True) == {"c3d": ["pkg/m.py"]}


@pytest.mark.parametrize("source", ["pyproject.toml", "requirements.txt"])
def test_the_lock_satisfies_every_declared_range(source):
    pins = locked(ROOT / "requirements.lock")
    if source == "pyproject.toml":  # the dependencies and the extras requirements.txt names
        text = (ROOT / "requirements.txt").read_text()
        (extras,) = re.findall(r"^-e \.\[([^\]]*)\]", text, re.MULTILINE)
        groups = PYPROJECT["optional-dependencies"]
        reqs = declared(extras=False)
        reqs += [Requirement(r) for x in extras.split(",") for r in groups[x.strip()]]
    else:
        lines = (ROOT / source).read_text().splitlines()
        reqs = [Requirement(x) for x in lines if x.strip() and not x.startswith(("#", "-"))]
    for req in reqs:
        name = canonicalize_name(req.name)
        assert name in pins, f"{req} ({source}) is not in requirements.lock: run `make lock`"
        assert req.specifier.contains(pins[name], prereleases=True), (
            f"requirements.lock pins {name}=={pins[name]}, outside {req} ({source}): "
            "run `make lock`"
        )


def test_vaultlib_itself_is_not_locked():  # installed editable, without dependencies
    assert "vaultlib" not in locked(ROOT / "requirements.lock")


def test_the_lowest_lock_pins_every_direct_dependency_at_its_lower_bound():
    path = ROOT / "requirements-lowest.lock"
    pins = locked(path)
    # the extras it was compiled with, from the command in its header (Makefile LOWEST_EXTRAS)
    extras = re.findall(r"--extra (\S+)", path.read_text().split("\n\n")[0])
    assert {"book", "test"} <= set(extras), extras
    groups = PYPROJECT["optional-dependencies"]
    reqs = declared(extras=False) + [Requirement(r) for x in extras for r in groups[x]]
    lowest: dict[str, Version] = {}  # a name in two groups: the higher of its lower bounds
    for req in reqs:
        lower = [Version(s.version) for s in req.specifier if s.operator in (">=", "==")]
        assert lower, f"{req}: no lower bound"
        name = canonicalize_name(req.name)
        lowest[name] = max([*lower, lowest.get(name, max(lower))])
    for name, bound in lowest.items():
        assert pins[name] == bound, (
            f"requirements-lowest.lock pins {name}=={pins[name]}, not its lower bound {bound}: "
            "run `make lock`"
        )


def test_every_dependency_has_an_upper_bound():
    for req in declared(extras=True):
        ops = {s.operator for s in req.specifier}
        assert ops & {"<", "=="}, f"{req}: no upper bound"


def test_playwright_is_pinned_exactly():
    (req,) = [r for r in declared(extras=True) if r.name == "playwright"]
    assert [s.operator for s in req.specifier] == ["=="]


def test_threadpoolctl_controls_numpys_blas():
    # vaultlib's one-thread limits (local searches, the Complex, the contact solve, the match of
    # Table IV.7) are no-ops if threadpoolctl does not find NumPy's BLAS (3.4 misses NumPy 2's
    # scipy-openblas): the numbers would then depend on the machine's cores
    import numpy  # noqa: F401
    from threadpoolctl import threadpool_info, threadpool_limits

    assert any(i["user_api"] == "blas" for i in threadpool_info()), threadpool_info()
    with threadpool_limits(limits=1, user_api="blas"):
        assert all(i["num_threads"] == 1 for i in threadpool_info() if i["user_api"] == "blas")
