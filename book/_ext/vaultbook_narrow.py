"""Phone-width figures: serve the narrow layout each figure's PNG carries (issue #28).

The chapters' PNGs carry a second, narrow layout of the same figure in a private chunk
(:mod:`vaultlib.views.narrow`). When the HTML is written, each such image in ``_images`` is
split into the desktop PNG (the chunk removed) and ``<name>.narrow.png``, and every ``<img>``
of it on a page is wrapped in a ``<picture>`` whose ``<source>`` gives screens up to
:data:`~vaultlib.views.narrow.PHONE_MAX_PX` CSS px the narrow file. The ``<img>`` keeps its
alt text, classes and the desktop file, so a browser without ``<picture>`` and the desktop
page are as before.
"""

from __future__ import annotations

import html
import re
from pathlib import Path

IMG = re.compile(r'<img\b[^>]*?\bsrc="(?P<src>[^"]*?_images/(?P<name>[^"/]+)\.png)"[^>]*>')


def split_images(images: Path) -> set[str]:
    """Split every narrow-carrying PNG in ``images``; the names (stems) that have one."""
    from vaultlib.views.narrow import split

    found = set()
    for png in sorted(images.glob("*.png")):
        if png.name.endswith(".narrow.png"):
            continue
        wide, narrow = split(png.read_bytes())
        if narrow is None:
            continue
        png.write_bytes(wide)
        png.with_name(f"{png.stem}.narrow.png").write_bytes(narrow)
        found.add(png.stem)
    return found


def wrap(page: str, names: set[str]) -> str:
    """``page`` with each ``<img>`` of a narrow-carrying image inside a ``<picture>``."""
    from vaultlib.views.narrow import PHONE_MAX_PX

    def picture(m: re.Match) -> str:
        if m["name"] not in names:
            return m[0]
        narrow = html.escape(m["src"][: -len(".png")] + ".narrow.png", quote=True)
        media = f"(max-width: {PHONE_MAX_PX}px)"
        return f'<picture><source media="{media}" srcset="{narrow}">{m[0]}</picture>'

    return IMG.sub(picture, page)


def _finished(app, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    out = Path(app.outdir)
    names = split_images(out / "_images")
    if not names:
        return
    for page in out.rglob("*.html"):
        if {"_static", "_sources"} & set(page.relative_to(out).parts):
            continue
        text = page.read_text(encoding="utf-8")
        new = wrap(text, names)
        if new != text:
            page.write_text(new, encoding="utf-8")


def setup(app):
    app.connect("build-finished", _finished)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
