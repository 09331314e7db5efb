"""The downloads page links every data file the book is built from, and only files that exist."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "book" / "downloads.md"
LINK = re.compile(r"\{download\}`[^<`]*<\.\./(?P<path>[^>]+)>`")


def test_every_data_file_is_linked_and_every_link_exists():
    linked = {m["path"] for m in LINK.finditer(PAGE.read_text(encoding="utf-8"))}
    folders = ("data/trials", "data/thesis", "data/template", "data/examples", "data/optimum")
    files = {
        p.relative_to(ROOT).as_posix()
        for folder in folders
        for p in (ROOT / folder).rglob("*")
        if p.is_file()
    }
    assert linked == files, (sorted(files - linked), sorted(linked - files))
