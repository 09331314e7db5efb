"""The package rules that import-linter cannot see: private names stay inside their package.

A module may import ``_name`` (or read ``module._name``) only from a module of its own package;
a top-level module (``vaultlib/kinematics.py``) is a package of its own. The chapters import
public names only. Layers, plotting and cycles are import-linter contracts (``make lint``).
"""

import ast
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LIB = ROOT / "vaultlib"


def package(module: str) -> str:
    """``vaultlib.film.io`` -> ``vaultlib.film``; ``vaultlib.kinematics`` -> itself."""
    return ".".join(module.split(".")[:2])


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def private_uses(tree: ast.AST, importer: str | None):
    """(line, imported module, name) for every private vaultlib name used from elsewhere."""
    aliases = {}  # local name -> vaultlib module it stands for
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if not node.module.startswith("vaultlib"):
                continue
            for a in node.names:
                target = f"{node.module}.{a.name}"
                if a.name.startswith("_") and not a.name.startswith("__"):
                    yield node.lineno, node.module, a.name
                elif _is_module(target):
                    aliases[a.asname or a.name] = target
        elif isinstance(node, ast.Import):
            for a in node.names:
                if a.name.startswith("vaultlib"):
                    aliases[a.asname or a.name] = a.name
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Attribute)
            and isinstance(node.value, ast.Name)
            and node.value.id in aliases
            and node.attr.startswith("_")
            and not node.attr.startswith("__")
        ):
            yield node.lineno, aliases[node.value.id], node.attr


def _is_module(dotted: str) -> bool:
    path = ROOT / Path(*dotted.split("."))
    return path.with_suffix(".py").exists() or (path / "__init__.py").exists()


def test_package_helper_names_the_right_package():
    assert package("vaultlib.film.io") == "vaultlib.film"
    assert package("vaultlib.kinematics") == "vaultlib.kinematics"


def test_a_private_import_across_packages_is_found():
    src = "from vaultlib.smoothing.filters import _as_signal\nfrom vaultlib import kinematics\n"
    src += "kinematics._hidden(1)\n"
    found = list(private_uses(ast.parse(src), "vaultlib.assessment"))
    assert [(m, n) for _, m, n in found] == [
        ("vaultlib.smoothing.filters", "_as_signal"),
        ("vaultlib.kinematics", "_hidden"),
    ]


@pytest.mark.parametrize("path", sorted(LIB.rglob("*.py")), ids=lambda p: str(p.relative_to(ROOT)))
def test_no_private_name_crosses_a_package_boundary(path):
    importer = module_name(path)
    bad = [
        f"{path.relative_to(ROOT)}:{line}: {mod}.{name}"
        for line, mod, name in private_uses(ast.parse(path.read_text()), importer)
        if package(mod) != package(importer)
    ]
    assert not bad, "private names used outside their package:\n" + "\n".join(bad)


@pytest.mark.parametrize("path", sorted((ROOT / "notebooks").glob("*.ipynb")), ids=lambda p: p.name)
def test_chapters_use_public_names_only(path):
    cells = json.loads(path.read_text())["cells"]
    code = "\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
    code = "\n".join(ln for ln in code.splitlines() if not ln.lstrip().startswith(("%", "!")))
    bad = [f"{path.name}:{line}: {m}.{n}" for line, m, n in private_uses(ast.parse(code), None)]
    assert not bad, "chapters use private vaultlib names:\n" + "\n".join(bad)
