"""Small Sphinx fixes for building the book offline with Jupyter Book 1, and its data tags.

* sphinx-thebe 0.3 with Sphinx 7.4 registers its inline configuration script twice (once
  with filename None, once with an empty filename), which is a JavaScript SyntaxError on
  every page: keep only the first copy of each script.
* The chapters run on any trial directory (``VAULTBOOK_DATA``). Prose that holds only for
  some data sits in ``{only}`` blocks conditioned on the tags of
  :func:`vaultlib.synthetic.data_tags`, set here from the same directory the chapters read:
  ``truth`` (every trial has its noise-free truth) and ``default_data`` (the book's own
  synthetic reconstruction). A page written for known truth thus shows one sentence instead
  on a user's film, and no sentence about the default data reaches another gymnast's book.
* The execution page (``book/execution.md``) names what the build ran with: MyST substitutions
  ``v_<package>`` (installed versions), ``git_commit`` and ``data_dir``, set here when the
  build starts (the data directory relative to the checkout, or only its name when it lies
  outside: no page shows an absolute path of the building machine); and myst-nb's execution
  table says *succeeded* or *FAILED* in words, not with an emoji that some fonts draw as an
  empty box.
* Equations carry the thesis's numbers: an equation labelled ``eq-34`` is numbered 34, shown
  as (34) and referred to as (34) by ``{eq}`eq-34```, on whichever page it is written (with
  ``math_numfig: false`` in ``_config.yml``, Sphinx would otherwise count 1, 2, ... per page).
  Each label is written once in the book; a second ``eq-34`` is Sphinx's duplicate warning.
* The figures of a page outside the numbered chapters are numbered from 1 on that page.
* Figures have a phone layout (``vaultbook_narrow``: the narrow PNG each figure carries,
  served below 600 px with ``<picture>``).
* ``{pasted-figure} KEY`` with ``:doc:``, ``:alt:``, ``:name:`` and a caption as content: a
  figure glued on another page, shown here as a numbered figure with its own alt text
  (myst-nb's ``{glue:figure}`` reads only the page's own glue, and its ``{glue}`` with
  ``:doc:`` gives the image neither caption nor alt text).
"""

from __future__ import annotations

import re
import subprocess
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
# the packages the execution page lists (distribution names)
PACKAGES = ("vaultlib", "numpy", "scipy", "pandas", "matplotlib", "sympy", "jupyter-book",
            "myst-nb", "myst-parser", "sphinx", "nbclient", "ipykernel")  # fmt: skip


def _data_tags(app, config):
    from vaultlib import film, synthetic

    for tag in synthetic.data_tags(film.load_trials(), film.load_truths()):
        app.tags.add(tag)


THESIS_EQUATION = re.compile(r"eq-(\d+)")


def _thesis_numbers() -> None:
    from sphinx.domains.math import MathDomain

    counted = MathDomain.note_equation
    if getattr(counted, "thesis_numbers", False):
        return

    def note_equation(self, docname, labelid, location=None):
        counted(self, docname, labelid, location)  # its duplicate warning, then the number
        if m := THESIS_EQUATION.fullmatch(labelid):
            self.equations[labelid] = (docname, int(m[1]))

    note_equation.thesis_numbers = True
    MathDomain.note_equation = note_equation


def _pasted_figure_directive():
    from docutils import nodes
    from docutils.parsers.rst import directives
    from myst_nb.ext.glue.utils import create_pending_glue_ref
    from sphinx.util.docutils import SphinxDirective

    class PastedFigure(SphinxDirective):
        required_arguments = 1  # the glue key
        has_content = True  # the caption
        option_spec = {
            "doc": directives.unchanged_required,
            "alt": directives.unchanged_required,
            "name": directives.unchanged,
        }

        def run(self):
            source, line = self.get_source_info()
            ref = create_pending_glue_ref(
                self.state.document, source, line, self.options["doc"], self.arguments[0]
            )
            figure = nodes.figure("", ref)
            figure["pasted_alt"] = self.options["alt"]
            self.add_name(figure)
            if self.content:
                body = nodes.Element()
                self.state.nested_parse(self.content, self.content_offset, body)
                first = body[0]
                figure += nodes.caption(first.rawsource, "", *first.children)
            return [figure]

    return PastedFigure


def _pasted_alt(app, doctree, docname):
    from docutils import nodes

    for figure in doctree.findall(nodes.figure):
        if "pasted_alt" in figure:
            for image in figure.findall(nodes.image):
                image["alt"] = figure["pasted_alt"]


def _numbers_per_page(app, env):
    """Number the figures and tables of an unnumbered page from 1 on that page.

    Sphinx counts the figures of every page outside the numbered chapters with one counter,
    so the own-film page's first figure was "Fig. 2" (after the summary's). A page of the
    reference part now starts at 1, as a numbered chapter starts at N.1.
    """
    for numbers in env.toc_fignumbers.values():
        for kind, ids in numbers.items():
            if ids and all(len(n) == 1 for n in ids.values()):
                order = sorted(ids, key=lambda i: ids[i])
                numbers[kind] = {i: (k + 1,) for k, i in enumerate(order)}
    return []


def _git_commit() -> str:
    """The commit the book is built from, and whether the work tree differs from it."""
    try:
        run = {"cwd": ROOT, "capture_output": True, "text": True, "check": True, "timeout": 20}
        head = subprocess.run(["git", "rev-parse", "HEAD"], **run).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], **run)
    except (OSError, subprocess.SubprocessError):
        return "unknown (not built from a git checkout)"
    return head + (" with uncommitted changes" if dirty.stdout.strip() else "")


def shown_dir(path: Path) -> str:
    """``path`` as the execution page shows it: relative to the checkout, else by its name."""
    path = path.resolve()
    try:
        return path.relative_to(ROOT).as_posix()
    except ValueError:
        return f"{path.name} (named by VAULTBOOK_DATA, outside the book's source)"


def _build_facts(app, config):
    from vaultlib import film

    facts = {f"v_{name.replace('-', '_')}": metadata.version(name) for name in PACKAGES}
    facts |= {"git_commit": _git_commit(), "data_dir": shown_dir(film.data_dir())}
    config.myst_substitutions = {**(config.myst_substitutions or {}), **facts}


def _status_in_words(app):
    from myst_nb.ext import execution_tables

    execution_tables._key2transform["succeeded"] = lambda ok: "succeeded" if ok else "FAILED"


def _dedupe_scripts(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return
    seen: set[str] = set()
    unique = []
    for script in scripts:
        key = f"{script.filename or ''}|{script.attributes.get('body', '')}"
        if key in seen:
            continue
        seen.add(key)
        unique.append(script)
    context["script_files"] = unique


def setup(app):
    app.setup_extension("vaultbook_offline")
    app.setup_extension("vaultbook_narrow")
    _thesis_numbers()
    app.connect("config-inited", _data_tags)
    app.connect("config-inited", _build_facts)
    app.connect("builder-inited", _status_in_words)
    app.add_directive("pasted-figure", _pasted_figure_directive())
    app.connect("doctree-resolved", _pasted_alt)
    app.connect("env-get-updated", _numbers_per_page, priority=900)
    app.connect("html-page-context", _dedupe_scripts, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
