"""The book's Sphinx extension (book/_ext/vaultbook_sphinx.py), on a two-page Sphinx project.

Equations labelled ``eq-N`` carry the thesis's number N on their page and in references from
another page; other labels keep Sphinx's count. The execution table says its status in words,
and the build facts (versions, commit, data directory) reach the pages as substitutions, with
no absolute path of the building machine. Every page gets the sidebar toggles' script, the
search page its own, and the build writes each page's main content for the search from disk
(book/_ext/vaultbook_offline.py; the browser tests check what they do).
"""

import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

CONF = """
import sys
sys.path.insert(0, {ext!r})
extensions = ["myst_nb", "vaultbook_sphinx"]
myst_enable_extensions = ["dollarmath", "amsmath", "substitution"]
math_numfig = False
exclude_patterns = ["_build"]
"""
EQUATIONS = """# Equations

$$
H = y_0 + \\frac{v_y^2}{2g}
$$ (eq-19)

$$
a = b
$$ (other)

numpy {{ v_numpy }}, from {{ data_dir }}
"""
CITING = """# Citing

See {eq}`eq-19` and {eq}`other`.

```{toctree}
equations
```
"""


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    from sphinx.application import Sphinx

    src = tmp_path_factory.mktemp("book")
    (src / "conf.py").write_text(CONF.format(ext=str(ROOT / "book" / "_ext")))
    (src / "index.md").write_text(CITING)
    (src / "equations.md").write_text(EQUATIONS)
    out = src / "_build"
    app = Sphinx(str(src), str(src), str(out), str(out / ".doctrees"), "html",
                 status=None, warning=sys.stderr, freshenv=True)  # fmt: skip
    app.build()
    return out


def test_a_thesis_label_carries_the_thesis_number(built):
    page = (built / "equations.html").read_text()
    numbers = re.findall(r'<span class="eqno">\((\d+)\)', page)
    assert numbers[0] == "19" and numbers[1] != "19"  # "other" keeps Sphinx's own count
    citing = (built / "index.html").read_text()
    assert re.search(r'#equation-eq-19"[^>]*>\(19\)</a>', citing)


def test_the_build_facts_are_substituted(built):
    import numpy

    from vaultlib import film

    text = (built / "equations.html").read_text()
    assert f"numpy {numpy.__version__}" in text and "from data/trials" in text
    assert str(film.data_dir()) not in text and str(ROOT) not in text


def test_a_data_directory_is_shown_relative_to_the_checkout_or_by_its_name(tmp_path):
    sys.path.insert(0, str(ROOT / "book" / "_ext"))
    from vaultbook_sphinx import shown_dir

    assert shown_dir(ROOT / "data" / "trials") == "data/trials"
    outside = tmp_path / "my-film"
    assert shown_dir(outside).startswith("my-film ") and str(tmp_path) not in shown_dir(outside)


def test_the_reader_scripts_are_on_their_pages(built):
    index, search = (built / "index.html").read_text(), (built / "search.html").read_text()
    assert 'defer="defer" src="_static/vaultbook_toggles.js' in index
    assert "vaultbook_search.js" not in index
    assert 'defer="defer" src="_static/vaultbook_search.js' in search
    for name in ("vaultbook_toggles.js", "vaultbook_search.js", "vaultbook_pages.js"):
        assert (built / "_static" / name).is_file(), name


def test_each_page_main_content_is_written_for_the_search_from_disk(built):
    import json

    js = (built / "_static" / "vaultbook_pages.js").read_text()
    pages = json.loads(js.removeprefix("window.VAULTBOOK_PAGES = ").rstrip().removesuffix(";"))
    assert set(pages) == {"index", "equations"}
    equations = pages["equations"]
    assert equations.startswith('<div role="main">') and equations.endswith("</div>")
    assert '<section id="equations">' in equations and "numpy" in equations
    assert "<script" not in equations and "<img" not in equations and "headerlink" not in equations


def test_the_execution_status_is_words(built):  # the build installed the words
    from myst_nb.ext import execution_tables

    transform = execution_tables._key2transform["succeeded"]
    assert {transform(True), transform(False)} == {"succeeded", "FAILED"}
