"""Write ``book/glossary.md``, the glossary of the Table III.1 variables, from its data.

Each entry joins the thesis's own definition and unit (``data/thesis/table_III_1.csv``, read
with :func:`vaultlib.thesis.table`) with the book's plain-language meaning, sign convention and
the chapters that compute the variable (``book/glossary.csv``). ``tests/test_glossary.py``
checks that the page is what this script writes and that it covers every variable
:data:`vaultlib.assessment.VARIABLES` lists; after editing either file, run
``python tools/make_glossary.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from vaultlib import thesis

ROOT = Path(__file__).resolve().parents[1]
TERMS = ROOT / "book" / "glossary.csv"
PAGE = ROOT / "book" / "glossary.md"
CHAPTERS = {
    "00": "00_body_model",
    "01": "01_assessment",
    "02": "02_deterministic_model",
    "03": "03_smoothing",
    "04": "04_optimization",
    "05": "05_simulation",
}
UNITS = {"kg m^2/s": "kg m²/s"}
HEAD = """\
# Glossary

The eighteen performance variables of the thesis's Table III.1 (defined on its Figure III.6),
which every chapter uses by their abbreviations. For each: what it means in plain words, its
unit, its sign convention, the thesis's own definition (quoted from Table III.1) and the
chapters that compute it. The coordinates follow {doc}`../notebooks/00_body_model`: $x$
horizontal in the direction of the run, $y$ up. Three words of the optimization come first.

<!-- Written by tools/make_glossary.py from data/thesis/table_III_1.csv and
book/glossary.csv: edit those, then run `python tools/make_glossary.py`. -->

```{glossary}
binds
  A bound *binds* at the optimum when the optimum lies on it: moving the bound would move the
  optimum. A bound that does not bind could be changed a little without changing the result.
  Used in {doc}`../notebooks/04_optimization`.

penalty band
  The range inside which a penalized quantity of eq 34 costs nothing (the vertical and
  horizontal take-off speeds, the flight distance, the angular momentum); outside it the
  penalty grows as the square of the excess. Inside its band the optimum is flat along that
  quantity. Used in {doc}`../notebooks/04_optimization`.

multiplier
  The Lagrange multiplier of a binding bound: how much the objective $J$ would improve per unit
  of that bound relaxed. The book checks each by relaxing the bound and optimizing again. Used
  in {doc}`../notebooks/04_optimization`.

CM
  The body's centre of mass: the point whose flight the judges' height and distance follow.
"""


def entries() -> pd.DataFrame:
    """Table III.1 joined with the book's columns, in Table III.1's order."""
    terms = pd.read_csv(TERMS, dtype=str, keep_default_na=False).set_index("variable")
    return thesis.table("III.1").join(terms, how="left")


def _chapters(codes: str) -> str:
    return ", ".join(f"{{doc}}`../notebooks/{CHAPTERS[c.strip()]}`" for c in codes.split(","))


def render() -> str:
    """The text of ``book/glossary.md``."""
    lines = [HEAD]
    for _, row in entries().iterrows():
        unit = UNITS.get(row["unit"], row["unit"])
        lines.append(
            f"{row['symbol']}\n"
            f"  {row['meaning']} Unit: {unit}; sign: {row['sign']}. Thesis: *{row['definition']}*"
            f" ({row['group']}). Computed in {_chapters(row['chapters'])}.\n"
        )
    return "\n".join(lines) + "```\n"


def main() -> int:
    PAGE.write_text(render(), encoding="utf-8")
    print(f"{PAGE.relative_to(ROOT)} written", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
