"""Tests of tests/numeric_files.py: within one unit of the last written decimal passes, two
units fail, and anything that is not a number must be equal (header, rows, text, JSON keys,
strings, booleans, list lengths)."""

import json
import shutil
from pathlib import Path

import pytest
from numeric_files import MAX_LINES, csv_differences, json_differences
from trial_files import FIRST_FRAME, edit_json, make_trial, read_rows, set_cell, write_rows

from vaultlib import film

UNIT = 1e-6  # save_trial's default: "%.6f"
FRAME = FIRST_FRAME + 7


@pytest.fixture
def pair(tmp_path):
    """(expected CSV, expected JSON, copy CSV, copy JSON) of a trial written by save_trial."""
    csv_path, json_path = film.save_trial(make_trial(), tmp_path / "expected")
    (tmp_path / "actual").mkdir()
    copies = [Path(shutil.copy(p, tmp_path / "actual")) for p in (csv_path, json_path)]
    return csv_path, json_path, *copies


def _shift(csv_path, column, units, frame=FRAME):
    header, rows = read_rows(csv_path)
    cell = rows[frame - FIRST_FRAME][header.index(column)]
    set_cell(csv_path, frame, column, f"{float(cell) + units * UNIT:.6f}")
    return cell


def test_identical_files_have_no_differences(pair):
    csv_path, json_path, csv_copy, json_copy = pair
    assert csv_differences(csv_copy, csv_path, atol=UNIT, exact=("frame",)) == []
    assert json_differences(json_copy, json_path) == []


@pytest.mark.parametrize("units", [1, -1])
def test_one_unit_of_the_last_decimal_passes(pair, units):
    csv_path, _, csv_copy, _ = pair
    for column in ("time", "wrist_x", "ankle_y"):
        _shift(csv_copy, column, units)
    assert csv_differences(csv_copy, csv_path, atol=UNIT) == []


@pytest.mark.parametrize("units", [2, -2])
def test_two_units_of_the_last_decimal_fail(pair, units):
    csv_path, _, csv_copy, _ = pair
    before = _shift(csv_copy, "hip_y", units)
    (line,) = csv_differences(csv_copy, csv_path, atol=UNIT)
    assert "column 'hip_y': 1 of 60 cells" in line and "(2 units of 1e-06)" in line
    assert f"line {FRAME - FIRST_FRAME + 2}:" in line and line.endswith(f"!= {before}")


def test_the_relative_tolerance_covers_round_off_of_a_value_written_in_full(tmp_path):
    rows = [["1.2345678901234567", "0"], ["-3.0000000000000004", "-0"]]
    write_rows(tmp_path / "a.csv", ["x", "y"], rows)
    write_rows(tmp_path / "b.csv", ["x", "y"], [["1.2345678901234569", "0"], ["-3", "0"]])
    assert csv_differences(tmp_path / "a.csv", tmp_path / "b.csv") == []
    write_rows(tmp_path / "c.csv", ["x", "y"], [["1.234567", "0"], ["-3", "0"]])
    (line,) = csv_differences(tmp_path / "a.csv", tmp_path / "c.csv")
    assert "column 'x'" in line


def test_a_changed_header_fails(pair):
    csv_path, _, csv_copy, _ = pair
    header, rows = read_rows(csv_copy)
    header[2], header[3] = header[3], header[2]  # two columns swapped: not the same file
    write_rows(csv_copy, header, rows)
    (line,) = csv_differences(csv_copy, csv_path, atol=UNIT)
    assert "header" in line and "wrist_y" in line


@pytest.mark.parametrize("change", ["drop", "add"])
def test_a_changed_row_count_fails(pair, change):
    csv_path, _, csv_copy, _ = pair
    header, rows = read_rows(csv_copy)
    write_rows(csv_copy, header, rows[:-1] if change == "drop" else rows + rows[-1:])
    (line,) = csv_differences(csv_copy, csv_path, atol=UNIT)
    assert f"{59 if change == 'drop' else 61} data rows != 60" in line


def test_text_cells_and_exact_columns_must_be_equal(pair):
    csv_path, _, csv_copy, _ = pair
    set_cell(csv_copy, FRAME, "elbow_x", "")  # a number became an empty cell
    header, rows = read_rows(csv_copy)
    rows[3][0] = str(int(rows[3][0]) + 1)  # a frame number within atol, but frames are exact
    rows[4] = rows[4][:-1]
    write_rows(csv_copy, header, rows)
    lines = csv_differences(csv_copy, csv_path, atol=1.0, exact=("frame",))
    assert len(lines) == 3
    assert "line 5, column 'frame': '104' != '103'" in lines[0]
    assert "line 6 has 13 cells != 14" in lines[1]
    assert "column 'elbow_x': '' != " in lines[2]


def test_every_column_is_reported_and_long_reports_are_capped(pair):
    csv_path, _, csv_copy, _ = pair
    header, rows = read_rows(csv_copy)
    rows = [[r[0]] + [f"{float(c) + 5 * UNIT:.6f}" for c in r[1:]] for r in rows]
    write_rows(csv_copy, header, rows)
    lines = csv_differences(csv_copy, csv_path, atol=UNIT)
    assert len(lines) == 13 and all("60 of 60 cells" in line for line in lines)
    for k in range(1, 60, 3):  # 20 text cells more: 33 differences, the last 13 counted
        rows[k][1] = "x"
    write_rows(csv_copy, header, rows)
    lines = csv_differences(csv_copy, csv_path, atol=UNIT)
    assert len(lines) == MAX_LINES + 1 and lines[-1].endswith("and 13 more differences")
    assert "column 'time': 40 of 60 cells" in lines[0] and "'x' != '2.010000'" in lines[13]


def test_a_changed_json_string_fails(pair):
    _, json_path, _, json_copy = pair
    edit_json(json_copy, description="SYNTHETIC RECONSTRUCTION for other tests")
    (line,) = json_differences(json_copy, json_path)
    assert line.startswith(f"{json_path.name}: description: 'SYNTHETIC RECONSTRUCTION for other")


def test_json_numbers_within_rtol_pass_and_beyond_fail(pair):
    _, json_path, _, json_copy = pair
    meta = json.loads(json_path.read_text())
    mass, lengths = meta["subject_mass_kg"], meta["segment_lengths_m"]
    edit_json(json_copy, subject_mass_kg=mass * (1 + 5e-10), fps=100)  # an int for 100.0 too
    assert json_differences(json_copy, json_path) == []
    edit_json(json_copy, segment_lengths_m=[*lengths[:2], lengths[2] * (1 + 5e-9), *lengths[3:]])
    (line,) = json_differences(json_copy, json_path)
    assert "segment_lengths_m[2]: " in line and "> 0 + 1e-09 |x|" in line


def test_json_numbers_rounded_when_written_take_one_unit_of_their_last_decimal(pair):
    _, json_path, _, json_copy = pair
    end = json.loads(json_path.read_text())["horse"]["end_x_m"]
    atol = {("horse", "end_x_m"): UNIT}
    for units, differs in ((1, False), (-1, False), (2, True)):
        edit_json(json_copy, horse={"height_m": 1.35, "end_x_m": round(end + units * UNIT, 6)})
        lines = json_differences(json_copy, json_path, atol=atol)
        assert bool(lines) == differs, (units, lines)
    assert "horse.end_x_m: " in lines[0] and "(2 units of 1e-06)" in lines[0]
    # a path's tolerance covers what lies below it, and nothing else
    assert json_differences(json_copy, json_path, atol={("horse",): 3 * UNIT}) == []
    assert json_differences(json_copy, json_path, atol={("events",): 3 * UNIT}) != []


def test_json_keys_types_booleans_and_list_lengths_must_be_equal(pair):
    _, json_path, _, json_copy = pair
    meta = json.loads(json_path.read_text())
    edit_json(json_copy, subject_mass_kg=70.0, synthetic=False, fps="100", origin=[0.0],
              truth=..., extra=None, horse={**meta["horse"], "height_m": True})  # fmt: skip
    lines = [line.split(": ", 1)[1] for line in json_differences(json_copy, json_path)]
    assert lines[-1].startswith("subject_mass_kg: 70.0 != 68.92")  # numbers after the rest
    assert sorted(lines[:-1]) == sorted([
        ".: key 'extra' only in the actual",
        ".: key 'truth' only in the expected",
        "synthetic: False != True",
        "fps: str '100' != number 100.0",
        "origin: list of 1 != 2",
        "horse.height_m: bool True != number 1.35",
    ])  # fmt: skip
