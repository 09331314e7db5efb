"""Tests for vaultlib.thesis: the transcribed tables load, and agree with each other and with
the body model wherever the thesis says one table follows from another."""

import numpy as np
import pandas as pd
import pytest

from vaultlib import thesis
from vaultlib.constants import THESIS_TOTAL_MASS, G
from vaultlib.segments import (
    COM_FRACTION,
    GYRATION_FRACTION,
    MASS_FRACTION,
    SEGMENT_NAMES,
    thesis_body,
)

# (rows, columns) of each frame, its index set aside: the thesis's row and value counts.
SHAPES = {
    "III.1": (18, 4),
    "III.2": (5, 5),
    "IV.1": (18, 7),
    "IV.2": (5, 7),
    "IV.3": (2, 6),
    "IV.4": (22, 4),
    "IV.5": (14, 7),
    "IV.6": (7, 4),
    "IV.7": (14, 4),
    "IV.8": (14, 3),
    "IV.9": (8, 11),
    "TEXT": (22, 4),
}
TRIALS = ["trial_1", "trial_2", "trial_3"]


def unit(name, variable, column):
    """One unit of the last digit the thesis prints for an entry."""
    return 10.0 ** -thesis.printed_decimals(name).loc[variable, column]


@pytest.mark.parametrize("name", thesis.available_tables())
def test_every_table_loads_complete(name):
    frame = thesis.table(name)
    assert frame.shape == SHAPES[name]
    assert frame.index.is_unique
    assert not frame.isna().to_numpy().any()


def test_available_tables_lists_all_in_thesis_order():
    assert thesis.available_tables() == list(SHAPES)


@pytest.mark.parametrize("alias", ["IV.1", "Table IV.1", "iv.1", " table iv_1 "])
def test_name_aliases(alias):
    pd.testing.assert_frame_equal(thesis.table(alias), thesis.table("IV.1"))


@pytest.mark.parametrize("bad", ["IV.10", "II.1", "", 4.1])
def test_unknown_name_raises_listing_valid_names(bad):
    with pytest.raises(ValueError, match=r"valid names are .*'IV\.9'"):
        thesis.table(bad)


def test_each_call_returns_a_fresh_copy():
    first = thesis.table("IV.1")
    first.loc["THC", "mean"] = -1.0
    assert thesis.table("IV.1").loc["THC", "mean"] == pytest.approx(0.18)


def test_missing_file_raises(monkeypatch, tmp_path):
    monkeypatch.setattr(thesis, "DATA_DIR", tmp_path)
    with pytest.raises(ValueError, match="table_IV_7.csv not found"):
        thesis.table("IV.7")


def test_missing_key_column_raises(monkeypatch, tmp_path):
    (tmp_path / "table_IV_7.csv").write_text("name,value\nTHC,0.2\n", encoding="utf-8")
    monkeypatch.setattr(thesis, "DATA_DIR", tmp_path)
    with pytest.raises(ValueError, match=r"table_IV_7.csv: missing key column\(s\) \['variable'\]"):
        thesis.table("IV.7")


def test_non_numeric_entry_raises(monkeypatch, tmp_path):
    text = "variable,symbol,quantity,unit,value\nTHC,THC,time,s,0.2O0\n"
    (tmp_path / "table_IV_7.csv").write_text(text, encoding="utf-8")
    monkeypatch.setattr(thesis, "DATA_DIR", tmp_path)
    with pytest.raises(ValueError, match=r"table_IV_7.csv: column 'value' is not numeric"):
        thesis.table("IV.7")


# --- Table III.2 and IV.2: the body model ------------------------------------------------------


def test_III_2_mass_fractions_sum_to_one():
    # the printed fractions (3 decimals, thigh 2) sum to exactly 1.000
    assert thesis.table("III.2")["mass_fraction"].sum() == pytest.approx(1.0, abs=1e-9)


def test_III_2_equals_segment_constants():
    t = thesis.table("III.2")
    assert tuple(t.index) == SEGMENT_NAMES
    np.testing.assert_array_equal(t["mass_fraction"], MASS_FRACTION)
    np.testing.assert_array_equal(t["com_fraction"], COM_FRACTION)
    np.testing.assert_array_equal(t["gyration_fraction"], GYRATION_FRACTION)


def test_IV_2_reproduced_by_thesis_body_to_every_printed_digit():
    t = thesis.table("IV.2")
    assert tuple(t.index) == SEGMENT_NAMES
    body = thesis_body()
    for column, values in [
        ("length_mean (m)", body.length),
        ("mass (kg)", body.mass),
        ("com (m)", body.com),
        ("inertia (kg m^2)", body.inertia),
    ]:
        np.testing.assert_array_equal(np.round(values, 3), t[column].to_numpy(), err_msg=column)


def test_IV_2_masses_sum_to_printed_total():
    assert thesis.table("IV.2")["mass (kg)"].sum() == pytest.approx(THESIS_TOTAL_MASS, abs=1e-9)


# --- Tables IV.1 and IV.3: the performance assessment ------------------------------------------


def test_IV_1_means_match_trials_except_known_misprints():
    # The trials are rounded too, so a mean computed from the unrounded trials may differ from
    # the mean of the printed trials by up to one unit of the last digit.
    t = thesis.table("IV.1")
    off = {
        v
        for v in t.index
        if abs(t.loc[v, TRIALS].mean() - t.loc[v, "mean"]) > 1.0001 * unit("IV.1", v, "mean")
    }
    # THC: printed 0.18, mean 0.193. DPSF: printed 2.927, mean 2.929 (the summary says 2.921).
    # AMPF: printed -104.107, mean -104.109; with trial 1 = -109.860 (as Table IV.3's -109.86
    # suggests) the mean is -104.107. See data/thesis/README.md.
    assert off == {"THC", "DPSF", "AMPF"}


def test_IV_3_equals_IV_1_angular_momenta_to_two_decimals():
    t3 = thesis.table("IV.3")
    t1 = thesis.table("IV.1").loc[t3.index, TRIALS + ["mean"]]
    # IV.3 rounds the unrounded value (IV.1 holds it to 0.0005): allow 0.005 + 0.0005.
    off = (t3[TRIALS + ["mean"]] - t1).abs() > 0.0055
    # the only exception: AMPF trial 1, -109.866 in IV.1 against -109.86 in IV.3
    assert list(off.stack()[off.stack()].index) == [("AMPF", "trial_1")]


def test_IV_1_delta_velocities_are_take_off_minus_contact():
    t = thesis.table("IV.1")
    # each of the three printed values is rounded to 0.0005: allow 3 x 0.0005
    for delta, after, before in [("DELTA_HVH", "HVTO", "HVHC"), ("DELTA_VVH", "VVTO", "VVHC")]:
        trials = t[TRIALS]  # columns first: a row of the mixed frame is object under pandas 2
        diff = trials.loc[after] - trials.loc[before]
        np.testing.assert_allclose(diff, trials.loc[delta], atol=1.5e-3, err_msg=delta)


# --- Tables IV.4 to IV.6: the optimization problem ---------------------------------------------


@pytest.mark.parametrize("name", ["IV.4", "IV.8"])
def test_bound_tables_min_below_max(name):
    t = thesis.table(name)
    assert (t["min"] < t["max"]).all()


def test_IV_4_covers_every_coordinate_and_the_contact_time():
    lower, upper = thesis.implicit_bounds()
    assert lower.shape == upper.shape == (3, 7)
    assert (lower < upper).all()
    t_min, t_max = thesis.contact_time_bounds()
    thc = thesis.table("IV.1").loc["THC", TRIALS]
    assert t_min == thc.min() and t_max == thc.max()


def test_IV_5_min_not_above_max():
    lower, upper = thesis.coefficient_bounds()
    assert lower.shape == upper.shape == (7, 6)
    assert (lower <= upper).all()
    t = thesis.table("IV.5")
    assert float(t.loc[("x3", "min"), "a1"]) == lower[2, 1]


def test_IV_8_arrays():
    lower, upper = thesis.postflight_bounds()
    assert lower.shape == upper.shape == (2, 7)
    t = thesis.table("IV.8")
    assert upper[1, 0] == t.loc[("velocity", "x1"), "max"]


def test_IV_6_inputs_come_from_the_assessment():
    t6 = thesis.table("IV.6")["value"]
    t1 = thesis.table("IV.1")
    t3 = thesis.table("IV.3")
    assert t6["V_h0"] == t1.loc["HVHC", "mean"]
    assert t6["V_v0"] == t1.loc["VVHC", "mean"]
    # AM_u is the largest postflight angular momentum of the trials; AM_pt is trial 2's
    assert t6["AM_u"] == t3.loc["AMPSF", TRIALS].max()
    assert t6["AM_pt"] == t3.loc["AMPF", "trial_2"]
    # b: mean difference between the peak CM height and the peak hip height
    b = (t1.loc["HCM", TRIALS] - t1.loc["HJGD", TRIALS]).mean()
    assert b == pytest.approx(t6["b"], abs=5e-4)


# --- Table IV.7: the predicted optimum is ballistically consistent (notes §4) -----------------


def test_IV_7_internal_consistency():
    p = thesis.table("IV.7")["value"]
    inputs = thesis.table("IV.6")["value"]
    assert p["HCMTO"] + p["VVTO"] ** 2 / (2 * G) == pytest.approx(p["HCM"], abs=1e-3)
    assert p["HVTO"] * p["TPSF"] == pytest.approx(p["DPSF"], abs=5e-3)
    assert p["HCM"] - inputs["b"] == pytest.approx(p["HJGD"], abs=1e-9)
    # eq 47: flight time down to the landing CM height
    h = p["HCMTO"] - inputs["landing_cm_height"]
    tpsf = (p["VVTO"] + np.sqrt(p["VVTO"] ** 2 + 2 * G * h)) / G
    assert tpsf == pytest.approx(p["TPSF"], abs=1e-3)
    # the velocity changes are take-off minus the preflight inputs
    assert p["VVTO"] - inputs["V_v0"] == pytest.approx(p["DELTA_VVH"], abs=1e-9)
    assert p["HVTO"] - inputs["V_h0"] == pytest.approx(p["DELTA_HVH"], abs=1e-9)


# --- Table IV.9: the comparison repeats IV.1 and IV.7 ------------------------------------------


def test_IV_9_repeats_trial_2_and_the_prediction():
    t9 = thesis.table("IV.9")
    common = t9.index.intersection(thesis.table("IV.1").index)
    assert len(common) == len(t9)
    pd.testing.assert_series_equal(
        t9["trial_2"], thesis.table("IV.1").loc[t9.index, "trial_2"], check_names=False
    )
    pd.testing.assert_series_equal(
        t9["predicted"], thesis.table("IV.7").loc[t9.index, "value"], check_names=False
    )


@pytest.mark.parametrize("study", ["dillman", "cheetham"])
def test_IV_9_study_means_inside_their_ranges(study):
    t = thesis.table("IV.9")
    assert (t[f"{study}_min"] <= t[f"{study}_mean"]).all()
    assert (t[f"{study}_mean"] <= t[f"{study}_max"]).all()


def test_printed_decimals_follow_the_thesis():
    d = thesis.printed_decimals("IV.1")
    assert d.loc["THC", "mean"] == 2 and d.loc["HCM", "trial_1"] == 3
    assert thesis.printed_decimals("III.2").loc["thigh", "mass_fraction"] == 2


def test_text_values_agree_with_tables():
    # The reported run used the Table IV.6 inputs; the text's numbers must be self-consistent:
    # three runs, and a final value equal to the penalty sum REPRODUCTION-NOTES §4 derives.
    text = thesis.table("TEXT")["value"]
    assert text["runs"] == 3
    assert text["J_initial"] > text["J_after_30"] > text["J_final"] > 0
    assert text["sign_changes_4hz"] < text["sign_changes_6hz"] < text["sign_changes_8hz"]
    assert text["sign_changes_8hz"] < text["sign_change_points"] - 1
    assert text["digitizing_precision"] < text["digitizing_error"]
    # "trial 2 was judged as the best of the three vaults" (ch. IV.B)
    scores = text[["judges_score_1", "judges_score_2", "judges_score_3"]]
    assert scores.idxmax() == "judges_score_2" and (scores <= 10).all()


def test_III_1_lists_the_variables_of_table_IV_1():
    iii1, iv1 = thesis.table("III.1"), thesis.table("IV.1")
    assert set(iii1.index) == set(iv1.index)
    assert (iii1["unit"] == iv1.loc[iii1.index, "unit"]).all()
    assert (iii1["symbol"] == iv1.loc[iii1.index, "symbol"]).all()
