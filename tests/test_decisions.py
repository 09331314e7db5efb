"""No sentence, table row or choice of a chapter flips on round-off.

Every chapter that reads the trials (1 to 5 and the summary page) is executed on a copy of
``data/trials`` whose every measured coordinate is moved by 1e-9 of itself (a random sign per
value, seeded): far more than the last-bit differences between two machines' arithmetic, far
less than anything a reader sees. Their words must not change: every glued text, yes/no and
integer (counts of evaluations excepted, ``report.glue(kind="count")``) equals the stored
notebook's, and every output reads the same once its numbers are masked (a table keeps its
rows, columns and words). Each decision those words come from is taken through
:mod:`vaultlib.views.decide` with a margin of 1e-6 (relative): a decision closer than that
stops the chapter instead of printing a word that round-off chose.

Chapters 4 and 5 show the stored point of the flat optimal set of eq 34
(:mod:`vaultlib.optimize.stored`), the same on every machine; what their pages call this
build's own (glued with the kind "path", and the cells nbval ignores) is left out here too.
"""

import ast
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from nbval.plugin import get_sanitize_patterns
from scripts import load_script

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_DATA = ROOT / "data" / "trials"
CHAPTERS = ["01_assessment", "02_deterministic_model", "03_smoothing", "04_optimization",
            "05_simulation", "summary"]  # fmt: skip
PERTURBATION = 1e-9  # relative, on every measured coordinate
GLUE = "application/papermill.record/text/plain"
WHERE = {"data_source"}  # glued: the directory the trials were read from (here a copy)
IGNORED = {"application/vnd.jupyter.widget-view+json"}  # widget model ids: random, as in nbval
SANITIZE = ROOT / "tests" / "nbval_sanitize.cfg"  # nbval's: images, table ids, addresses
VOLATILE = [(re.compile(regex), replace)
            for regex, replace in get_sanitize_patterns(SANITIZE.read_text())]  # fmt: skip
numbers = load_script("tools/nbval_numbers.py")  # the numbers nbval compares


def perturbed_copy(target: Path, *, seed: int = 0) -> Path:
    """data/trials with each measured coordinate x written as x (1 +- 1e-9), full precision."""
    shutil.copytree(DEFAULT_DATA, target)
    rng = np.random.default_rng(seed)
    for csv in sorted(target.glob("*.csv")):  # the measured trials; truth/ stays the truth
        frame = pd.read_csv(csv)
        coords = [c for c in frame.columns if c.endswith(("_x", "_y"))]
        assert coords, csv
        values = frame[coords].to_numpy(dtype=float)
        moved = values * (1 + PERTURBATION * rng.choice([-1.0, 1.0], size=values.shape))
        assert np.all(moved != values)
        frame[coords] = moved
        frame.to_csv(csv, index=False, float_format="%.17g")
    return target


def words(text: str) -> str:
    """An output's text, sanitized as nbval sanitizes it, with every number masked."""
    for pattern, replacement in VOLATILE:
        text = pattern.sub(replacement, text)
    return "#".join(numbers.tokenize(text)[0])


def said(nb: dict) -> tuple[dict, list]:
    """The glued non-float values (name -> text) and the masked text of every other output."""
    glued, shown = {}, []
    for cell in nb["cells"]:
        if cell["cell_type"] != "code" or "nbval-ignore-output" in cell["metadata"].get("tags", []):
            continue
        for out in cell.get("outputs", []):
            scrap = out.get("metadata", {}).get("scrapbook")
            if scrap:
                kind = out["metadata"].get("vaultbook", {}).get("kind", "exact")
                text = out["data"].get(GLUE)
                if text is None or kind in ("count", "path") or scrap["name"] in WHERE:
                    continue
                try:
                    value = ast.literal_eval(text)
                except (ValueError, SyntaxError):
                    value = text
                if not isinstance(value, float):
                    glued[scrap["name"]] = text
                continue
            data = out.get("data", {"text/plain": out.get("text", "")})
            for mime, text in sorted(data.items()):
                if mime.startswith("image/") or mime in IGNORED:
                    continue
                text = "".join(text) if isinstance(text, list) else text
                shown.append((mime, words(text if isinstance(text, str) else json.dumps(text))))
    return glued, shown


@pytest.mark.slow
def test_words_do_not_change_when_the_trials_move_by_1e_9(tmp_path):
    data = perturbed_copy(tmp_path / "trials")
    out = tmp_path / "executed"
    env = dict(os.environ, VAULTBOOK_DATA=str(data))
    run = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "execute_chapters.py"), "--jobs", "2", "--out",
         str(out), *(str(ROOT / "notebooks" / f"{c}.md") for c in CHAPTERS)],
        env=env, capture_output=True, text=True, timeout=1200,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-4000:]
    changed = []
    for chapter in CHAPTERS:
        stored = json.loads((ROOT / "notebooks" / f"{chapter}.ipynb").read_text())
        rebuilt = json.loads((out / "notebooks" / f"{chapter}.ipynb").read_text())
        (g0, s0), (g1, s1) = said(stored), said(rebuilt)
        changed += [
            f"{chapter}: glue {k}: {g0[k]!r} -> {g1.get(k)!r}" for k in g0 if g1.get(k) != g0[k]
        ]
        changed += [f"{chapter}: output {i} ({a[0]}) reads differently"
                    for i, (a, b) in enumerate(zip(s0, s1, strict=False)) if a != b]  # fmt: skip
        if len(s0) != len(s1):
            changed.append(f"{chapter}: {len(s0)} outputs stored, {len(s1)} rebuilt")
    assert not changed, "\n".join(changed)


def test_the_perturbed_copy_moves_every_coordinate_by_1e_9_only(tmp_path):
    data = perturbed_copy(tmp_path / "trials")
    for csv in sorted(DEFAULT_DATA.glob("*.csv")):
        a, b = pd.read_csv(csv), pd.read_csv(data / csv.name)
        coords = [c for c in a.columns if c.endswith(("_x", "_y"))]
        rel = np.abs(b[coords].to_numpy() / a[coords].to_numpy() - 1)
        assert np.allclose(rel, PERTURBATION, rtol=1e-6), csv.name
        assert a.drop(columns=coords).equals(b.drop(columns=coords))
    assert (data / "truth").is_dir()


def test_words_masks_numbers_but_not_names():
    assert words("J = -2.3857, x5 at 57 % (T_t30b5dcb551)") == "J = #, x5 at # % (T_tID)"
    assert words("1.5e-06 m") == "# m" and words("trial2") == "trial2"
