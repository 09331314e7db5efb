"""tools/nbval_numbers.py: outputs compared number by number, each at the precision it has.

The functions on small texts first (what is a number, what may differ by how much), then on
the stored outputs of every chapter: each agrees with itself, and one changed digit of a glued
value is found.
"""

import copy
import re
from pathlib import Path

import nbformat
import pytest
from nbval.plugin import coalesce_streams, get_sanitize_patterns
from scripts import load_script

from vaultlib.views.report import TOLERANCES

numbers = load_script("tools/nbval_numbers.py")

ROOT = Path(__file__).resolve().parents[1]
PATTERNS = get_sanitize_patterns((ROOT / "tests" / "nbval_sanitize.cfg").read_text())
# nbval's skip_compare when it does not use nbdime
SKIP = (
    "metadata", "traceback", "prompt_number", "output_type", "name", "execution_count",
    "application/vnd.jupyter.widget-view+json", "image/png", "image/jpeg",
)  # fmt: skip
GLUED = "application/papermill.record/text/plain"


def sanitize(value):
    """nbval's sanitizer with the project's patterns, in their order."""
    if not isinstance(value, str):
        return value
    for regex, replace in PATTERNS:
        value = re.sub(regex, replace, value)
    return value


def texts(text: str) -> list[str]:
    return [n.text for n in numbers.tokenize(text)[1]]


def test_numbers_are_decimals_standing_alone_and_identifiers_are_text():
    html = '<th id="T_t30b5dcb551_row0_col1">x5</th><td>−0.25</td> #T_abc_row0_col1 {width: 9px}'
    assert texts(html) == ["−0.25"]
    assert texts("J = -2.35e-05, 12.5 %, 1.5px, v1.2, IV.7, inf, nan, (3, +4)") == [
        "-2.35e-05",
        "12.5",
        "3",
        "+4",
    ]
    text = "a 1 b 2.5 c"
    between, found = numbers.tokenize(text)
    assert between == ["a ", " b ", " c"]
    assert between[0] + "".join(n.text + b for n, b in zip(found, between[1:], strict=True)) == text


def test_the_sanitizer_replaces_the_hashed_ids_of_styled_tables_only():
    html = '<table id="T_t30b5dcb551"><td id="T_t30b5dcb551_row0_col1">#T_table_row0 T_t12'
    assert sanitize(html) == '<table id="T_tID"><td id="T_tID_row0_col1">#T_table_row0 T_t12'


def test_numbers_inside_a_count_element_are_counts():
    html = '<td class="data"><span class="vaultbook-count">10748</span></td><td>0.5</td>'
    found = numbers.tokenize(html)[1]
    assert [(n.text, n.count) for n in found] == [("10748", True), ("0.5", False)]


@pytest.mark.parametrize(
    ("a", "b", "agree"),
    [
        ("0.123", "0.123", True),
        ("0.123", "0.124", True),  # one unit of the last shown digit: a rounding boundary
        ("0.123", "0.122", True),
        ("9.99", "10.00", True),
        ("1.00e-05", "9.99e-06", True),
        ("-0.001", "0.000", True),
        ("0.123", "0.125", False),
        ("0.12", "0.120", False),  # other decimals: a change of text
        ("1e-05", "1.0e-05", False),
        ("0.001", "1e-03", False),
        ("1.00e-05", "9.98e-06", False),
        ("10", "12", False),
        ("1.2345678901234", "1.2345678901235", True),  # full precision: within round-off
        ("0.3", "0.30000000000000004", True),  # a repr can be short on one side
        ("1.2345678901234", "1.2345679901234", False),
    ],
)
def test_shown_numbers_may_move_one_unit_and_full_precision_ones_by_round_off(a, b, agree):
    reason = numbers.compare_numbers(numbers.Number(a), numbers.Number(b))
    assert (reason is None) is agree, reason
    if not agree:
        assert a in reason and b in reason


def test_glued_numbers_agree_within_their_kind():
    def glued(kind, a, b, atol=None):
        rtol, default = TOLERANCES[kind] or (None, None)
        tolerance = numbers.Tolerance(kind, rtol, default if atol is None else atol)
        return numbers.compare_texts(a, b, glued=tolerance, key=GLUED)

    assert glued("exact", "-0.2325283368798939", "-0.23252833687989907") is None
    reason = glued("exact", "-0.2325283368798939", "-0.2325383368798939")
    assert reason.startswith(repr(GLUED)) and "kind 'exact'" in reason
    assert "-0.2325283368798939 vs -0.2325383368798939: differ by 1e-05" in reason
    assert glued("search", "1.2345678", "1.2345679") is None
    assert glued("search", "1.2345678", "1.2345778") is not None
    assert glued("zero", "1e-08", "-3e-09") is None
    assert glued("zero", "1e-08", "0.001") is not None
    assert glued("zero", "0.002", "-0.003", atol=0.01) is None
    assert glued("count", "10748", "10795") is None
    assert "integer" in glued("count", "10748", "10795.5")
    assert glued("path", "-2.022014828460804", "-1.834190263584813") is None  # never compared
    assert glued("path", "'never improves'", "'improves by 0.1'") is None
    assert glued("exact", "10748", "10749") is not None  # a glued integer is exact
    assert glued("search", "(1.2345678, 'a')", "(1.2345679, 'b')").startswith(
        f"{GLUED!r}: the text differs"
    )


def test_the_tolerance_comes_from_the_new_output_then_the_reference():
    scrap = {"scrapbook": {"name": "x"}}
    search = {**scrap, "vaultbook": {"kind": "search", "rtol": 1e-6, "atol": 0.0}}
    zero = {**scrap, "vaultbook": {"kind": "zero", "rtol": 0.0, "atol": 1e-3}}
    assert numbers.tolerance({}, {}) is None
    assert numbers.tolerance(scrap, scrap) == numbers.EXACT
    assert numbers.tolerance(search, zero).kind == "search"
    assert numbers.tolerance(scrap, zero) == numbers.Tolerance("zero", 0.0, 1e-3)
    assert numbers.tolerance({**scrap, "vaultbook": {"kind": "count"}}, scrap).rtol is None
    with pytest.raises(ValueError, match="'loose'"):
        numbers.tolerance({**scrap, "vaultbook": {"kind": "loose"}}, scrap)


def _glued(text, kind=None):
    tolerance = {} if kind is None else {"vaultbook": {"kind": kind}}
    return nbformat.from_dict(
        {
            "output_type": "display_data",
            "data": {GLUED: text},
            "metadata": {"scrapbook": {"name": "x", "mime_prefix": ""}, **tolerance},
        }
    )


def _stream(text):
    return nbformat.from_dict({"output_type": "stream", "name": "stdout", "text": text})


def test_outputs_are_compared_as_nbval_flattens_them():
    reference = [_stream("J = 0.123\n"), _glued("2.8184247764829466"), _glued("25", "count")]
    new = [_stream("J = 0.124\n"), _glued("2.8184247764829458"), _glued("27", "count")]
    assert numbers.compare_outputs(reference, new, skip=SKIP) is None
    new[1] = _glued("2.8194247764829466")
    new[0] = _stream("K = 0.124\n")
    reasons = numbers.compare_outputs(reference, new, skip=SKIP).splitlines()
    assert len(reasons) == 2 and reasons[0].startswith("'stdout': the text differs")
    assert "2.8184247764829466 vs 2.8194247764829466" in reasons[1]
    assert "other output fields" in numbers.compare_outputs(reference, reference[:1], skip=SKIP)
    assert "2 outputs stored, 1 new" in numbers.compare_outputs(reference, new[:2], skip=SKIP)
    png = nbformat.from_dict(
        {"output_type": "display_data", "data": {"image/png": "AAAA", "text/plain": "<Fig>"}}
    )
    other_png = copy.deepcopy(png)
    other_png.data["image/png"] = "BBBB"
    assert numbers.compare_outputs([png], [other_png], skip=SKIP) is None


def _outputs(path: Path):
    nb = nbformat.read(path, as_version=4)
    return [coalesce_streams(c.outputs) for c in nb.cells if c.cell_type == "code"]


@pytest.mark.parametrize("path", sorted((ROOT / "notebooks").glob("*.ipynb")), ids=str)
def test_every_stored_output_agrees_with_itself(path):
    for outputs in _outputs(path):
        assert numbers.compare_outputs(outputs, outputs, skip=SKIP, sanitize=sanitize) is None
        flat = numbers.flatten(outputs, skip=SKIP, sanitize=sanitize)
        for key, values in flat.items():
            for value, metadata in values:
                if isinstance(value, str):  # not only equal: every number agrees
                    glued = numbers.tolerance(metadata, metadata)
                    assert numbers.compare_texts(value, value, glued=glued, key=key) is None


def _sixth_digit_changed(text: str) -> str:
    """``text`` with its 6th significant digit moved by one (9 becomes 0)."""
    seen = 0
    for i, char in enumerate(text):
        if char.isdigit() and (seen or char != "0"):
            seen += 1
            if seen == 6:
                return text[:i] + str((int(char) + 1) % 10) + text[i + 1 :]
    raise ValueError(f"{text!r} has fewer than 6 significant digits")


def test_a_sixth_digit_changed_in_a_glued_value_of_a_chapter_fails():
    for outputs in _outputs(ROOT / "notebooks" / "01_assessment.ipynb"):
        floats = [
            n
            for n, output in enumerate(outputs)
            if re.fullmatch(r"-?\d+\.\d{8,}", output.get("data", {}).get(GLUED, ""))
        ]
        if floats:
            break
    text = outputs[floats[0]].data[GLUED]
    changed = copy.deepcopy(outputs)
    changed[floats[0]].data[GLUED] = _sixth_digit_changed(text)
    reason = numbers.compare_outputs(outputs, changed, skip=SKIP, sanitize=sanitize)
    assert reason == numbers.compare_texts(
        text, changed[floats[0]].data[GLUED], glued=numbers.EXACT, key=GLUED
    )
    assert f"{text} vs {_sixth_digit_changed(text)}: differ by" in reason, reason
    assert "(glued value, kind 'exact'" in reason, reason
