"""The own-data path, walked as a user walks it: trials in the public format, the whole book.

The two slow tests build every page of the book with `vaultbook book` (the real jupyter-book,
each chapter executed on the trials), on (a) the tutorial's one-trial import of
data/examples/saut.csv, running the commands of book/own-film.md as the page prints them, and
(b) two trials of another synthetic gymnast (tests/own_data_sets.py: another mass and body,
120 frames/s, no truth files). Each then checks every page of the built book. One build per
test, so that pytest-xdist can run the two at once. Run them with
``pytest -m slow tests/test_own_data.py``.
"""

import re
import shlex
import shutil
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pandas as pd
import pytest
from matplotlib.testing.compare import compare_images
from own_data_sets import write_other_gymnast
from PIL import Image

from vaultlib import assessment, cli, film

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_TRIALS = ROOT / "data" / "trials"
CHAPTERS = sorted(p.stem for p in (ROOT / "notebooks").glob("*.md"))
EXECUTED_PAGES = [f"notebooks/{c}" for c in CHAPTERS]
# Sentences written for the default data (or for known truth) only: none may reach a book
# built on a user's trials. One phrase from each such block of the chapters.
DEFAULT_ONLY = (
    "of the thesis's three vaults: a model gymnast",
    "With the default data this is a property of the thesis's own numbers",
    "The reconstruction's push-off is physically consistent",
    "On the synthetic film the variable furthest from its truth",
    "Cells in red are variables whose measured value",
    "As in the thesis, the raw velocities carry",
    "The truth alone already changes sign",
    "The thesis could not know which cut-off is best; with synthetic data we can",
    "The oracle velocity cut-offs range over",
    "With 6 Hz for every coordinate the RMS errors are",
    "the forearm over-counts by",
    "This is the thesis's observation that the predicted performance",
    "as the thesis found (larger take-off velocities",
    "What the simulated vault adds to them, on the default data",
    "On the default data the book's headline optimum stays the thesis's problem's",
)
NAN = re.compile(r"(?<![\w.])nan(?![\w])", re.IGNORECASE)
DEFAULT_NAMES = re.compile(r"\btrial[123]\b")


ONLY = re.compile(r"^::::\{only\} (?P<tag>[^\n]+)\n(?P<body>.*?)^::::$", re.S | re.M)


def test_each_default_only_phrase_sits_in_a_block_for_the_default_data_or_truth():
    """The phrases the slow tests look for exist, each inside an {only} block of a chapter
    that a user's film does not satisfy (so their absence from a user's book means something)."""
    blocks = []
    for path in sorted((ROOT / "notebooks").glob("*.md")):
        for m in ONLY.finditer(path.read_text()):
            if m["tag"].strip() in ("default_data", "truth", "truth and default_data"):
                blocks.append(re.sub(r"\s+", " ", m["body"]))
    for phrase in DEFAULT_ONLY:
        assert any(phrase in b for b in blocks), f"no default-data block says {phrase!r}"


def test_assessment_of_a_trial_written_in_the_public_format(tmp_path):
    (name,) = write_other_gymnast(tmp_path)[:1]
    loaded = film.load_trial(tmp_path / f"{name}.json")
    again = film.load_trial(film.save_trial(loaded, tmp_path / "again")[1])
    a, b = assessment.assess(loaded), assessment.assess(again)
    # The file stores 6 decimals (micrometres): the variables agree to that precision.
    pd.testing.assert_series_equal(a, b, check_names=False, atol=1e-3, rtol=1e-4)


class _Visible(HTMLParser):
    """The text the data make: no scripts, styles, code cells' input or inline code literals."""

    def __init__(self):
        super().__init__()
        self.parts, self.depth, self.hidden = [], 0, None

    def handle_starttag(self, tag, attrs):
        if tag in ("br", "img", "hr", "meta", "link", "input"):
            return
        self.depth += 1
        classes = (dict(attrs).get("class") or "").split()
        code = tag in ("script", "style", "code") or "cell_input" in classes  # not the data's
        if self.hidden is None and code:
            self.hidden = self.depth

    def handle_endtag(self, tag):
        if tag in ("br", "img", "hr", "meta", "link", "input"):
            return
        if self.hidden == self.depth:
            self.hidden = None
        self.depth -= 1

    def handle_data(self, data):
        if self.hidden is None:
            self.parts.append(data)


def visible_text(path: Path) -> str:
    parser = _Visible()
    parser.feed(path.read_text())
    text = " ".join(parser.parts).replace("\u2019", "'")  # Sphinx's smart apostrophes
    return re.sub(r"\s+", " ", text)


def execution_status(book: Path) -> dict[str, str]:
    """Page -> its status (succeeded or FAILED) in the execution page's table."""
    html = (book / "book" / "execution.html").read_text()
    status = {}
    for row in re.findall(r"<tr[^>]*>(.*?)</tr>", html, re.S):
        page, mark = (
            re.search(r'<span class="doc">([^<]+)</span>', row),
            re.search(r">(succeeded|FAILED)<", row),
        )
        if page and mark:
            status[page[1]] = mark[1]
    return status


def problems_of(book: Path, *, data: Path, names, reference: str) -> list[str]:
    """Everything wrong with a book built on ``data`` (empty: the book is as it should be)."""
    found = []
    status = execution_status(book)
    for page in EXECUTED_PAGES:
        if status.get(page) != "succeeded":
            found.append(f"{page}: execution status {status.get(page)!r}")
    logs = sorted((book / "reports").rglob("*.err.log"))
    if logs:
        found.append(f"tracebacks saved: {logs}")
    execution = visible_text(book / "book" / "execution.html")
    if f"{data.resolve().name} (named by VAULTBOOK_DATA" not in execution:  # not its full path
        found.append(f"the execution page does not name the data directory {data.name}")
    if str(data.resolve()) in execution:
        found.append(f"the execution page shows the absolute path {data.resolve()}")
    for page in sorted(book.rglob("*.html")):
        if "_static" in page.parts or page.name in ("search.html", "genindex.html"):
            continue
        rel = page.relative_to(book).as_posix()
        raw, text = page.read_text(), visible_text(page)
        if "Traceback" in raw or 'class="output traceback' in raw:
            found.append(f"{rel}: a traceback")
        if 'class="output stderr' in raw:
            found.append(f"{rel}: output on stderr")
        if rel.startswith("notebooks/") or rel == "book/execution.html":  # computed pages
            for m in NAN.finditer(text):
                found.append(f"{rel}: nan in {text[max(0, m.start() - 80) : m.end() + 40]!r}")
        if rel.startswith("notebooks/"):
            for phrase in DEFAULT_ONLY:
                if phrase in text:
                    found.append(f"{rel}: a default-data sentence: {phrase!r}")
            for m in DEFAULT_NAMES.finditer(text):
                context = text[max(0, m.start() - 60) : m.end() + 20]
                found.append(f"{rel}: the default data's trial name {m[0]!r}: {context!r}")
    chapter = {c[:2]: visible_text(book / "notebooks" / f"{c}.html") for c in CHAPTERS}
    for name in names:
        for number in ("01", "02"):  # the chapters that list every trial
            if name not in chapter[number]:
                found.append(f"chapter {number} does not name the trial {name!r}")
    for number in ("03", "04", "05"):  # the chapters that work on the reference trial
        if reference not in chapter[number]:
            found.append(f"chapter {number} does not name the reference trial {reference!r}")
    return found


def _build_state():
    """What of the repository's own book (the default one) a build could have touched."""
    build = ROOT / "_build"
    if not build.exists():
        return None
    return sorted((p.relative_to(build).as_posix(), p.stat().st_mtime_ns)
                  for p in build.iterdir())  # fmt: skip


TUTORIAL = re.compile(r"^## 2\. Import$(.*?)^## 6\. ", re.S | re.M)


def tutorial_commands() -> list[tuple[str, list[str]]]:
    """The `$ vaultbook ...` commands of sections 2-5 of book/own-film.md and their output."""
    text = TUTORIAL.search((ROOT / "book" / "own-film.md").read_text())[1]
    steps = []
    for block in re.findall(r"```console\n(.*?)```", text, re.S):
        for line in block.splitlines():
            if line.startswith("$ vaultbook "):
                steps.append((line[2:], []))
            elif steps:
                steps[-1][1].append(line)
    return steps


def _normal(line: str, home: Path) -> str:
    line = line.replace("/home/you", str(home))
    line = re.sub(r" \((built in )?\d+ s\)$", "", line)  # times vary from run to run
    return re.sub(r"\s+", " ", line).strip()


def run_tutorial(tmp_path, monkeypatch, capsys, *, build: bool) -> None:
    """Run the commands of book/own-film.md in a fresh folder; check what each prints.

    ``build=False`` skips the one command that builds the book (the others take seconds).
    """
    shutil.copy(ROOT / "data" / "examples" / "saut.csv", tmp_path)
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv(film.ENV_VAR, raising=False)
    monkeypatch.setenv("MPLBACKEND", "Agg")  # what --plot sets, undone after the test
    steps = tutorial_commands()
    builds = [c for c, _ in steps if c.startswith("vaultbook book") and "nowhere" not in c]
    assert builds == ["vaultbook book --data mytrials"], "the tutorial lost its build"
    for command, shown in steps:
        if command in builds and not build:
            continue
        code = cli.main(shlex.split(command)[1:])
        out, err = capsys.readouterr()
        got = {_normal(x, tmp_path) for x in (out + err).splitlines()}
        fails = bool(shown) and shown[0].startswith("error:")
        assert code == (1 if fails else 0), f"{command}: exit {code}\n{out}\n{err[-3000:]}"
        missing = [x for x in shown if x != "..." and _normal(x, tmp_path) not in got]
        assert not missing, f"{command}: the page shows {missing}, the command printed\n{out}"


SHOWN_EVENTS = ROOT / "book" / "figures" / "own-film-events.png"
# Largest RMS difference (0-255 scale, over every pixel and channel: matplotlib's
# compare_images) between the figure the page shows and the one `--plot` draws. Another CPU
# or library build moves the last bits of the curves, and a few anti-aliased pixels by 1/255:
# 5 pixels on a 700 x 500 figure, RMS 0.003. A real change is far above: one event one frame
# later moves two lines and a label, RMS 10. tol=1 lies between: ~400 times the first, a tenth
# of the second.
FIGURE_TOL = 1.0


def figure_difference(shown: Path, drawn: Path) -> dict | None:
    """None if ``drawn`` is ``shown`` within FIGURE_TOL, else compare_images' report (``rms``,
    ``diff``: an image of the difference written next to ``drawn``)."""
    assert mpimg.imread(drawn).shape == mpimg.imread(shown).shape, f"{drawn}: another size"
    return compare_images(str(shown), str(drawn), FIGURE_TOL, in_decorator=True)


def test_the_tutorial_commands_print_what_the_page_shows(tmp_path, monkeypatch, capsys):
    run_tutorial(tmp_path, monkeypatch, capsys, build=False)
    assert film.load_trial(tmp_path / "mytrials" / "saut.json").meta["import"]["events"] == "given"
    # the events plot the page shows is the one its --plot command draws (within FIGURE_TOL)
    drawn = tmp_path / "events.png"
    difference = figure_difference(SHOWN_EVENTS, drawn)
    assert difference is None, (
        f"{SHOWN_EVENTS} is not what `vaultbook import ... --plot events.png` draws now (RMS "
        f"{difference['rms']:.2f} > {FIGURE_TOL} of 255; the difference: {difference['diff']}): "
        f"copy {drawn} over it"
    )


def test_the_figure_comparison_passes_last_bits_and_fails_a_moved_event(tmp_path, monkeypatch):
    """A handful of pixels 1/255 off passes; the tutorial's --plot command with the take-off one
    frame later than the suggested one (two lines and a label moved) fails."""
    with Image.open(SHOWN_EVENTS) as image:
        pixels = np.array(image)
    for k in range(5):  # as another machine drew it: 5 anti-aliased pixels one level off
        x, y, c = 100 + 37 * k, 60 + 71 * k, k % 3
        level = int(pixels[y, x, c])
        pixels[y, x, c] = level + 1 if level < 255 else level - 1
    Image.fromarray(pixels).save(tmp_path / "bits.png")
    assert not np.array_equal(mpimg.imread(tmp_path / "bits.png"), mpimg.imread(SHOWN_EVENTS))
    assert figure_difference(SHOWN_EVENTS, tmp_path / "bits.png") is None
    shutil.copy(ROOT / "data" / "examples" / "saut.csv", tmp_path)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    command, shown = next((c, out) for c, out in tutorial_commands() if "--plot" in c)
    events = re.search(r"hand_contact=(\d+), takeoff=(\d+), landing=(\d+)", "\n".join(shown))
    moved = f"{events[1]},{int(events[2]) + 1},{events[3]}"
    args = shlex.split(command.replace("-o mytrials", "-o moved"))[1:]
    assert cli.main([*args, "--events", moved]) == 0
    difference = figure_difference(SHOWN_EVENTS, tmp_path / "events.png")
    assert difference is not None and difference["rms"] > 5 * FIGURE_TOL, difference


@pytest.mark.slow
def test_the_tutorial_builds_the_whole_book_on_the_example(tmp_path, monkeypatch, capsys):
    """book/own-film.md, command by command, on a fresh copy of the example export."""
    before = _build_state()
    run_tutorial(tmp_path, monkeypatch, capsys, build=True)
    assert _build_state() == before, "the build touched the repository's _build"
    book = tmp_path / "mytrials" / "_book"
    problems = problems_of(book, data=tmp_path / "mytrials", names=["saut"], reference="saut")
    assert not problems, "\n".join(problems)
    promised = {  # what the tutorial's section 6 says the book says about this trial
        "01_assessment": "applies to data with known truth",
        "03_smoothing": "apply to data with known truth",
        "04_optimization": "With one trial, fewer than the thesis's 3",
        "05_simulation": "The model cannot land the optimum's somersault with saut's tuck",
    }
    for chapter, phrase in promised.items():
        assert phrase in visible_text(book / "notebooks" / f"{chapter}.html"), (chapter, phrase)
    assert_limits_text_agrees_with_table(book)


def assert_limits_text_agrees_with_table(book: Path) -> None:
    """Chapter 4's limits sentence and its table name the same bounds of the gymnast's own."""
    text = visible_text(book / "notebooks" / "04_optimization.html")
    section = text[text.index("The thesis stops at the optimum. A coach asks") :]  # its start
    own_rows = re.findall(r"Table IV\.[45], (?:position|velocity|acceleration|t_c|x\d)", section)
    said_none = "None of the gymnast's own bounds (Tables IV.4 and IV.5, the contact time) is"
    assert (said_none in section) == (not own_rows), (said_none in section, own_rows)


@pytest.mark.slow
def test_two_trials_of_another_gymnast_build_the_whole_book(tmp_path, capsys):
    """Another mass and body, 120 frames/s, no truth; the book into a folder given by -o."""
    data = tmp_path / "lena"
    names = write_other_gymnast(data)
    reference = assessment.reference_trial(film.load_trials(data)).name
    before = _build_state()
    out = tmp_path / "books" / "lena"
    code = cli.main(["book", "--data", str(data), "-o", str(out)])
    stdout, stderr = capsys.readouterr()
    assert code == 0, f"{stdout}\n{stderr[-3000:]}"
    assert f"book: {out / 'index.html'}" in stdout
    assert _build_state() == before, "the build touched the repository's _build"
    problems = problems_of(out, data=data, names=names, reference=reference)
    assert not problems, "\n".join(problems)
    ch4 = visible_text(out / "notebooks" / "04_optimization.html")
    assert "With 2 trials, fewer than the thesis's 3" in ch4
    assert_limits_text_agrees_with_table(out)
    # the optimum, its simulation and the cues are this gymnast's (57.5 kg), not the thesis's
    ch5 = visible_text(out / "notebooks" / "05_simulation.html")
    assert "the optimum of this gymnast's own problem" in ch5 and "57.5 kg)" in ch5
    summary = visible_text(out / "notebooks" / "summary.html")
    assert "The optimum below is your gymnast's" in summary
    assert "default data only" not in summary and "still the thesis" not in summary


def _stored_output(chapter: str, needle: str) -> str:
    """The text/html (or text/markdown, or glued text) output of the stored chapter's cell
    whose source contains ``needle``, or of the glued value named ``needle``."""
    import json

    nb = json.loads((ROOT / "notebooks" / f"{chapter}.ipynb").read_text())
    for cell in nb["cells"]:
        for out in cell.get("outputs", []):
            data = out.get("data", {})
            name = out.get("metadata", {}).get("scrapbook", {}).get("name")
            if name == needle:
                text = data.get("application/papermill.record/text/markdown") or data.get(
                    "application/papermill.record/text/plain"
                )
                return "".join(text) if isinstance(text, list) else text
            if needle in "".join(cell.get("source", "")) and "text/html" in data:
                return "".join(data["text/html"])
    raise AssertionError(f"{chapter}: no output for {needle!r}")


def _same_as_shown(a: str, b: str) -> str | None:
    """None if two texts read the same, every number equal or one unit of its last shown digit
    apart (the book's reproducibility rule, tools/nbval_numbers.py)."""
    from scripts import load_script

    return load_script("tools/nbval_numbers.py").compare_texts(a, b)


@pytest.mark.slow
def test_the_default_trials_without_their_truth_are_optimized_like_any_gymnast(tmp_path, capsys):
    """The same path for everyone: the three default trials, their truth files removed, give a
    book whose headline optimum is the default book's `from_trials` optimum (chapter 4's table of
    that gymnast's optimum, and its J) and whose cues are the same sentences."""
    data = tmp_path / "trials"
    data.mkdir()
    for f in sorted(DEFAULT_TRIALS.glob("*.csv")) + sorted(DEFAULT_TRIALS.glob("*.json")):
        shutil.copy(f, data / f.name)  # truth/ left behind
    out = tmp_path / "book"
    code = cli.main(["book", "--data", str(data), "-o", str(out)])
    stdout, stderr = capsys.readouterr()
    assert code == 0, f"{stdout}\n{stderr[-3000:]}"
    ch4 = (out / "notebooks" / "04_optimization.html").read_text()
    # the take-off table of the gymnast's own problem: the default book's stored one
    stored = _stored_output("04_optimization", 'keys = ["HCMTO", "VVTO", "HVTO", "AHD"')
    table = re.search(r"<table[^>]*>.*?</table>", stored, re.S)[0]
    built = re.search(r'<table id="' + re.search(r'id="(T_t\w+)"', table)[1] + r'".*?</table>',
                      ch4, re.S)  # fmt: skip
    assert built, "the built chapter 4 has no table with the stored table's id (its content)"
    assert _same_as_shown(table, built[0]) is None, _same_as_shown(table, built[0])
    j = float(_stored_output("04_optimization", "own_best_physical"))
    text = visible_text(out / "notebooks" / "04_optimization.html")
    shown = re.search(r"The best value of this gymnast's problem is \S*J\S* = (\S+) \(physical",
                      text)  # fmt: skip
    assert shown and _same_as_shown(f"{j:.4f}", shown[1].replace("\u2212", "-")) is None
    # the headline is that problem: chapter 5 and the summary give its cues, word for word
    cues_md = _stored_output("04_optimization", "own_cues_md")
    summary = visible_text(out / "notebooks" / "summary.html")
    for line in filter(None, (re.sub(r"^\d+\. ", "", s).strip() for s in cues_md.splitlines())):
        assert line.rstrip(".") in summary, f"summary lacks the cue {line!r}"
