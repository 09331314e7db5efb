"""Load a script of the repository (tools/, book/_ext/) as a module, for the tests."""

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def load_script(relative: str):
    """The module of ``ROOT / relative``, named after its file and registered in sys.modules.

    Registered so that worker processes can unpickle its functions by reference (the chapter
    executor submits them to a process pool).
    """
    path = ROOT / relative
    if str(path.parent) not in sys.path:  # its sibling modules (tools/other_arithmetic.py)
        sys.path.insert(0, str(path.parent))
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module
