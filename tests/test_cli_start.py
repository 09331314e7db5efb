"""The command line starts light: its parser, ``--help`` and usage errors import no numpy,
pandas, scipy or matplotlib (issue 29, item 6).

What is checked is what a fresh interpreter imported (``sys.modules``, or ``-X importtime``'s
report on stderr), never a time: the time is the benchmark's (``benchmarks/cli_start.py``).
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = ("numpy", "pandas", "scipy", "matplotlib")


def _run(args: list[str], cwd) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )


def _imported(stderr: str) -> set[str]:
    """Top-level names of the modules ``-X importtime`` reports on ``stderr``."""
    names = set()
    for line in stderr.splitlines():
        if line.startswith("import time:") and line.count("|") == 2:
            name = line.rsplit("|", 1)[1].strip()
            if name != "package":  # the report's header line
                names.add(name.split(".")[0])
    return names


def test_importtime_report_is_read():
    """The reader of ``-X importtime`` finds a heavy module when one is imported."""
    done = _run(["-X", "importtime", "-c", "import json"], cwd=None)
    assert "json" in _imported(done.stderr)
    assert not set(HEAVY) & _imported(done.stderr)


def test_building_the_parser_imports_nothing_heavy(tmp_path):
    code = (
        "import json, sys\n"
        "import vaultlib.cli as cli\n"
        "p = cli.parser()\n"
        "p.format_help(); p.format_usage()\n"
        f"print(json.dumps(sorted(m for m in {HEAVY!r} if m in sys.modules)))\n"
    )
    done = _run(["-c", code], cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.splitlines()[-1]) == []


@pytest.mark.parametrize(
    ("args", "code"),
    [
        (["--help"], 0),
        (["--version"], 0),
        ([], 2),  # no command
        (["frobnicate"], 2),  # an unknown command
        (["check"], 2),  # a command without its directory
        (["check", "--help"], 0),
        (["book", "--data"], 2),  # an option without its value
    ],
)
def test_help_and_usage_errors_import_nothing_heavy(tmp_path, args, code):
    done = _run(["-X", "importtime", "-m", "vaultlib", *args], cwd=tmp_path)
    assert done.returncode == code, done.stderr
    out = done.stdout if code == 0 else done.stderr
    assert "vaultbook" in out or "vaultlib" in out
    imported = _imported(done.stderr)
    assert "vaultlib" in imported  # the report was read
    assert not set(HEAVY) & imported, sorted(set(HEAVY) & imported)


def test_a_command_gets_its_arguments_when_chosen(tmp_path):
    """The lazily added arguments are there: ``import``'s formats and ``export``'s ``--to``."""
    from vaultlib import cli, importers
    from vaultlib.film.checks import DIRECTIONS
    from vaultlib.importers.writers import EXPORTS

    p = cli.parser()
    args = p.parse_args(["export", str(tmp_path), "--to", EXPORTS[0], "-o", str(tmp_path)])
    assert (args.command, args.to) == ("export", EXPORTS[0])
    args = p.parse_args(["import", "x.csv", "--mass", "60", "--horse-end-x", "3.6",
                         "--format", importers.FORMATS[-1]])  # fmt: skip
    assert (args.format, args.direction) == (importers.FORMATS[-1], DIRECTIONS[0])
    with pytest.raises(SystemExit) as stop:
        p.parse_args(["export", str(tmp_path), "--to", "no-such-format", "-o", str(tmp_path)])
    assert stop.value.code == 2
