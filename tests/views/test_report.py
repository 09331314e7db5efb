"""vaultlib.views.report: tables for readers, cells flagged by rules, glue and its tolerances."""

import re

import numpy as np
import pandas as pd
import pytest

from vaultlib.views import report


def test_flag_cells_colours_only_the_named_cells_of_the_flagged_rows():
    frame = pd.DataFrame({"a": [1.0, 2.0, 3.0], "b": [0.1, 5.0, 0.2]}, index=list("xyz"))
    odd = pd.Series([True, False, True], index=frame.index)
    rules = {"red": (frame["b"] > 1, ["b"]), "gold": (odd, ["a"])}
    html = report.flag_cells(frame, rules, uuid="t", decimals=1).to_html()
    cells = {
        colour: set(re.findall(r"row\d_col\d", selectors))
        for selectors, colour in re.findall(r"([^{}]+)\{\s*background-color: (\w+);", html)
    }
    assert cells == {"red": {"row1_col1"}, "gold": {"row0_col0", "row2_col0"}}
    assert "5.0" in html and 'id="T_t' in html
    with pytest.raises(ValueError, match="'c'"):
        report.flag_cells(frame, {"red": (frame["a"] > 0, ["c"])})
    shifted = pd.Series([True, True, True], index=list("xyw"))  # would drop row z silently
    with pytest.raises(ValueError, match="index"):
        report.flag_cells(frame, {"red": (shifted, ["a"])})


def test_change_words_follow_the_sign():
    from vaultlib.views import report

    assert report.change_words(0.123, "higher", "lower", unit="cm", scale=100, decimals=0) == (
        "12 cm higher"
    )
    assert report.change_words(-0.5, "faster", "slower", unit="m/s") == "0.50 m/s slower"


def test_table_formats_every_cell_once_for_readers():
    frame = pd.DataFrame(
        {"v": [-0.0004, 1.23456, np.nan], "n": [1.0, 2.0, 3.0], "ok": [True, False, True]},
        index=["a", "b", "c"],
    )
    html = report.table(frame, decimals={"v": 2}, units={"v": "m/s"}).to_html()
    assert "v (m/s)" in html and ">-0.00<" not in html and ">0.00<" in html and ">1.23<" in html
    assert ">2<" in html and ">2.000<" not in html  # whole-number floats as integers
    assert ">yes<" in html and ">no<" in html and ">–<" in html
    assert html == report.table(frame, decimals={"v": 2}, units={"v": "m/s"}).to_html()


def test_table_renders_series_and_options_without_reprs_or_footers():
    series = pd.Series(np.arange(200.0), name="count")
    html = report.table(series).to_html()
    assert "dtype" not in html and "…" not in html and ">199<" in html
    options = report.table({"maxiter": 1500, "beta": 1e-05, "bounds": (0.1, 0.2)}).to_html()
    assert "{'" not in options and ">1500<" in options and ">0.1, 0.2<" in options


def test_table_prints_the_count_rows_of_a_transposed_table_as_integers():
    runs = pd.DataFrame({"J": [-2.35, 0.2], "evaluations": [20189.0, 14453.0]}, index=["a", "b"])
    html = report.table(runs.T, decimals=4).to_html()
    assert ">20189<" in html and ">-2.3500<" in html and "20189.0000" not in html


@pytest.fixture
def displayed(monkeypatch) -> list:
    """What myst-nb's glue hands IPython's display: (data, metadata) of each glued output."""
    import myst_nb.ext.glue

    shown = []
    monkeypatch.setattr(
        myst_nb.ext.glue, "ipy_display", lambda data, raw, metadata: shown.append((data, metadata))
    )
    return shown


def test_an_exact_glue_is_myst_nb_s_glue_of_the_plain_value(displayed):
    from myst_nb import glue

    report.glue("x", np.float64(-0.2325283368798939))
    report.glue("n", 10748, kind="exact")
    glue("x", -0.2325283368798939, display=False)
    glue("n", 10748, display=False)
    assert displayed[:2] == displayed[2:]
    data, metadata = displayed[0]
    assert data == {"application/papermill.record/text/plain": "-0.2325283368798939"}
    assert list(metadata) == ["scrapbook"]


def test_other_glue_kinds_carry_their_tolerance_and_the_same_text(displayed):
    value = -0.2325283368798939
    report.glue("plain", value)
    report.glue("s", np.float64(value), kind="search")
    report.glue("z", value, kind="zero", atol=0.01)
    report.glue("c", value, kind="count")
    report.glue("e", value, atol=1e-12)
    texts = {data["application/papermill.record/text/plain"] for data, _ in displayed}
    assert texts == {repr(value)}  # `{glue:text}` does literal_eval of it
    tolerances = [metadata.get("vaultbook") for _, metadata in displayed]
    assert tolerances == [
        None,
        {"kind": "search", "rtol": 1e-06, "atol": 0.0},
        {"kind": "zero", "rtol": 0.0, "atol": 0.01},
        {"kind": "count", "rtol": None, "atol": None},
        {"kind": "exact", "rtol": 1e-09, "atol": 1e-12},
    ]
    names = [metadata["scrapbook"]["name"] for _, metadata in displayed]
    assert names == ["plain", "s", "z", "c", "e"]


def test_glue_refuses_unknown_kinds_and_bad_absolute_tolerances(displayed):
    with pytest.raises(ValueError, match="'loose'"):
        report.glue("x", 1.0, kind="loose")
    for atol in (-1e-6, np.nan, np.inf):
        with pytest.raises(ValueError, match="atol"):
            report.glue("x", 1.0, kind="zero", atol=atol)
    with pytest.raises(ValueError, match="count"):
        report.glue("x", 3, kind="count", atol=1.0)
    assert displayed == []


def test_table_marks_the_cells_of_count_columns_for_nbval():
    runs = pd.DataFrame({"J": [-2.35, 0.2], "nfev": [20189, 14453], "nit": [12.0, np.nan]})
    html = report.table(runs, counts=["nfev", "nit"], units={"nit": "steps"}).to_html()
    assert '<span class="vaultbook-count">20189</span>' in html
    assert '<span class="vaultbook-count">12</span>' in html and ">–<" in html
    assert ">-2.350<" in html and "vaultbook-count" not in report.table(runs).to_html()
    # an all-float table's rows of whole numbers are integers; a count column's stay marked
    floats = pd.DataFrame({"x": [20.0, 1.5], "n": [30.0, 40.0]}, index=["r1", "r2"])
    html = report.table(floats, counts=["n"]).to_html()
    assert ">20<" in html and '<span class="vaultbook-count">30</span>' in html
    with pytest.raises(ValueError, match="'rounds'"):
        report.table(runs, counts=["nfev", "rounds"])
    with pytest.raises(ValueError, match="whole numbers"):
        report.table(runs, counts=["J"])


@pytest.mark.parametrize(
    "frame",
    [
        pd.DataFrame({"mass_fraction": [0.044]}),  # a snake_case column
        pd.DataFrame({"ΔHVH (m/s)": [0.1]}, index=["DELTA_HVH"]),  # an ALL_CAPS row label
        pd.DataFrame({"x (m)": [1.0]}, index=pd.Index(["a"], name="n_intervals")),  # index name
        pd.DataFrame([[1.0]], columns=pd.MultiIndex.from_tuples([("mc", "mc_sd")])),  # a level
    ],
)
def test_headers_that_read_as_code_are_refused(frame):
    with pytest.raises(ValueError, match="not identifiers"):
        report.check_headers(frame)


def test_a_users_trial_names_are_shown_as_they_are():
    """Labels from the data are the user's: a book on trials called lena_first builds (the
    browser test checks the book's own headers with check_headers, on its default data)."""
    frame = pd.DataFrame({"lena_first": [2.75], "lena_second": [2.70]}, index=["HCM (m)"])
    html = report.table(frame).to_html()
    assert "lena_first" in html and "lena_second" in html


def test_table_accepts_reader_words_and_thesis_symbols():
    frame = pd.DataFrame({"AM_pt (kg m^2/s)": [1.0], "J, full model": [2.0], "t_c (s)": [0.2]})
    html = report.table(frame, units={"J, full model": "–"}).to_html()
    assert "AM_pt (kg m²/s)" in html and "^" not in html  # powers as superscripts


def test_table_prints_float_labels_without_trailing_zeros():
    margins = pd.DataFrame([[0.1459, 0.1241]], columns=pd.Index([0.17, 0.18], name="t_c (s)"))
    html = report.table(margins, decimals=4).to_html()
    assert ">0.17<" in html and ">0.18<" in html and "0.170000" not in html
    cutoffs = pd.Series([0.86, 0.9], index=pd.Index([4.0, 6.0], name="cut-off (Hz)"), name="x")
    html = report.table(cutoffs).to_html()
    assert ">4<" in html and ">6<" in html and "4.000" not in html


def test_table_hides_a_bare_row_number_but_keeps_a_named_one():
    html = report.table(pd.DataFrame({"x (m)": [1.0, 2.0, 3.0]})).to_html()
    assert "row_heading" not in html and ">0<" not in html
    named = pd.DataFrame({"x (m)": [1.0, 2.0]}, index=pd.RangeIndex(2, name="start"))
    assert "row_heading" in report.table(named).to_html()


def _header_rows(html: str) -> list[list[str]]:
    head = html.split("<thead>")[1].split("</thead>")[0]
    return [re.findall(r"<th[^>]*>([^<]*)</th>", row) for row in head.split("</tr>")[:-1]]


def test_table_writes_the_index_name_in_the_corner_not_in_a_row_of_blanks():
    frame = pd.DataFrame(
        {"mass (kg)": [3.0, 3.9]}, index=pd.Index(["forearm", "arm"], name="segment")
    )
    assert _header_rows(report.table(frame).to_html()) == [["segment", "mass (kg)"]]
    index = pd.MultiIndex.from_tuples([("trial1", "THC"), ("trial1", "HCM")])
    two = pd.DataFrame({"thesis": [0.19, 2.7]}, index=index.set_names(["trial", "variable"]))
    assert _header_rows(report.table(two).to_html()) == [["&nbsp;", "trial / variable", "thesis"]]
    columns = pd.MultiIndex.from_tuples([("HVTO", "bias"), ("HVTO", "RMS")])
    grouped = pd.DataFrame([[0.1, 0.2]], columns=columns, index=pd.Index(["6 Hz"], name="strategy"))
    rows = _header_rows(report.table(grouped).to_html())
    assert len(rows) == 2 and rows[1][0] == "strategy" and all(c.strip() for c in rows[1])


def test_table_marks_long_tables_and_tables_wide_on_purpose():
    short = report.table(pd.DataFrame({"x (m)": np.arange(15.0)})).to_html()
    long = report.table(pd.DataFrame({"x (m)": np.arange(16.0)})).to_html()
    assert report.LONG_CLASS not in short and f"vaultbook-table {report.LONG_CLASS}" in long
    wide = report.table(pd.DataFrame({"x (m)": [1.0]}), wide=True).to_html()
    assert report.WIDE_CLASS in wide and report.WIDE_CLASS not in short
    flagged = report.flag_cells(pd.DataFrame({"x (m)": [1.0]}), {}, wide=True).to_html()
    assert report.WIDE_CLASS in flagged


def test_body_table_prints_kg_m2():
    from vaultlib.segments import thesis_body

    html = report.table(report.body_table(thesis_body())).to_html()
    assert "kg m²" in html and "kg m^2" not in html


def test_row_decimals_give_each_unit_its_decimals_but_named_columns_keep_theirs():
    index = pd.MultiIndex.from_tuples([("trial1", "THC (s)"), ("trial1", "AMPF (kg m^2/s)")])
    frame = pd.DataFrame({"measured": [0.19123, -109.8712], "z": [0.51, -2.34]}, index=index)
    html = report.table(frame, decimals={"z": 1}, row_decimals={"AMPF (kg m^2/s)": 1}).to_html()
    assert ">0.191<" in html and ">-109.9<" in html and ">0.5<" in html and ">-2.3<" in html
    assert "AMPF (kg m²/s)" in html
