"""vaultlib.views.cues: a cue only where the change exceeds twice the film's spread."""

import pandas as pd
import pytest

from vaultlib.views import cues, decide

FILM = pd.Series({"VVTO": 2.77, "HVTO": 3.20, "HCMTO": 2.30, "AMPSF": -75.5})
SPREAD = pd.Series({"VVTO": 0.05, "HVTO": 0.04, "HCMTO": 0.01, "AMPSF": 0.48})


def test_changes_beyond_twice_the_spread_are_cues_in_the_right_direction():
    optimum = pd.Series({"VVTO": 3.70, "HVTO": 3.10, "HCMTO": 2.37, "AMPSF": -75.9})
    t = cues.cues(optimum, FILM, SPREAD)
    assert list(t.index) == ["VVTO", "HVTO", "HCMTO", "AMPSF"]
    assert t.loc["VVTO", "given"] and "going up faster: 0.93 m/s faster" in t.loc["VVTO", "text"]
    assert "± 0.05 m/s" in t.loc["VVTO", "text"]
    assert t.loc["HVTO", "given"] and "forward slower" in t.loc["HVTO", "text"]  # 0.10 > 0.08
    assert t.loc["HCMTO", "given"]
    assert "higher centre of mass: 7.0 cm higher" in t.loc["HCMTO", "text"]
    # AMPSF is negative forward: -75.9 is more spin than -75.5, but 0.4 is within 2 x 0.48
    assert t.loc["AMPSF", "change"] == pytest.approx(0.4)
    assert not t.loc["AMPSF", "given"] and "within 2 times" in t.loc["AMPSF", "text"]
    text = cues.cue_text(t)
    assert text.startswith("1. Leave the horse going up faster") and "\n3. " in text
    assert text.endswith(
        "Not given as cues: AMPSF (the optimum differs from the film by 0.4 "
        "kg m²/s, within 2 times the film's spread (± 0.5 kg m²/s))."
    )
    inline = cues.cue_text(t, inline=True)
    assert inline.startswith("(1) Leave the horse going up faster") and "; (3) Leave from" in inline
    assert "\n" not in inline and inline.endswith(text.splitlines()[-1])


def test_more_spin_is_a_more_negative_momentum():
    optimum = FILM.copy()
    optimum["AMPSF"] = -80.0
    t = cues.cues(optimum, FILM, SPREAD)
    assert t.loc["AMPSF", "given"] and "Take more spin" in t.loc["AMPSF", "text"]
    assert t.loc["AMPSF", "change"] == pytest.approx(4.5)


def test_no_cue_at_all_is_said_so():
    t = cues.cues(FILM, FILM + 1e-3 * SPREAD, SPREAD)
    assert not t["given"].any()
    assert cues.cue_text(t).startswith("No change of the take-off exceeds")


def test_a_change_at_the_threshold_is_refused_not_decided():
    optimum = FILM.copy()
    optimum["VVTO"] = FILM["VVTO"] + 2 * SPREAD["VVTO"]
    with pytest.raises(decide.TooClose, match="VVTO"):
        cues.cues(optimum, FILM, SPREAD)


def test_bad_inputs_name_the_variable():
    with pytest.raises(ValueError, match="film has no finite HCMTO"):
        cues.cues(FILM, FILM.drop("HCMTO"), SPREAD)
    with pytest.raises(ValueError, match="spread of HVTO must be positive"):
        cues.cues(FILM, FILM, SPREAD.replace({0.04: 0.0}))


def test_a_flat_direction_is_never_a_cue():
    optimum = FILM.copy()
    optimum["AMPSF"] = -90.0  # far beyond the spread, but flat
    t = cues.cues(optimum, FILM, SPREAD, flat={"AMPSF"})
    assert not t.loc["AMPSF", "given"] and "flat along it" in t.loc["AMPSF", "text"]


def test_the_angular_momentum_is_flat_unless_its_penalty_binds():
    from dataclasses import replace

    from vaultlib import optimize

    r = optimize.multistart("physical", starts=2, maxiter=5).best
    inside = replace(r, terms=replace(r.terms, p_am=0.0))  # inside its band, or at an edge
    assert cues.flat_directions(inside) == frozenset({"AMPSF"})
    at_edge = replace(r, terms=replace(r.terms, p_am=1e-15))  # an edge reached to round-off
    assert cues.flat_directions(at_edge) == frozenset({"AMPSF"})
    beyond = replace(r, terms=replace(r.terms, p_am=0.25))  # 0.5 kg m^2/s past the band
    assert cues.flat_directions(beyond) == frozenset()


def test_on_data_with_a_truth_each_cue_quotes_the_change_against_the_true_motion():
    optimum = pd.Series({"VVTO": 3.70, "HVTO": 3.10, "HCMTO": 2.37, "AMPSF": -75.9})
    truth = pd.Series({"VVTO": 3.07, "HVTO": 3.25, "HCMTO": 2.30, "AMPSF": -76.0})
    t = cues.cues(optimum, FILM, SPREAD, truth=truth)
    # the film reads VVTO 0.30 m/s low: against the truth the cue is 0.63, not 0.93
    assert t.loc["VVTO", "film bias"] == pytest.approx(-0.30)
    assert t.loc["VVTO", "change against truth"] == pytest.approx(0.63)
    assert "0.93 m/s faster than the film" in t.loc["VVTO", "text"]
    assert t.loc["VVTO", "text"].endswith("against the true motion 0.63 m/s faster")
    # the film's bias can reverse a cue: slower than the film, and slower than the truth too
    assert t.loc["HVTO", "text"].endswith("against the true motion 0.15 m/s slower")
    assert "against the true" not in t.loc["AMPSF", "text"]  # not a cue: no comparison
    assert "change against truth" not in cues.cues(optimum, FILM, SPREAD).columns
    with pytest.raises(ValueError, match="truth has no finite HCMTO"):
        cues.cues(optimum, FILM, SPREAD, truth=truth.drop("HCMTO"))
