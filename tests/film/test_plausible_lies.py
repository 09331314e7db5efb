"""Plausible lies the film itself disproves (issue 29, item 5): files that parse and look like
a vault, but whose frame rate, scale, segment lengths, floor or mass the film contradicts.

Each bad file is a copy of the shipped ``trial2`` with one thing edited as a user could get it
wrong (a rate or a scale typed or measured wrong, another gymnast's lengths, an origin off the
floor, pounds typed as kilograms); each is refused (or warned about) with a message naming the
file and the way out, and the trial's ``"skip_checks"`` list overrides it.
"""

from __future__ import annotations

import json
import re
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
from trial_files import edit_json, read_rows, refuses, write_rows

from vaultlib import cli, film, kinematics
from vaultlib.constants import G
from vaultlib.film import plausibility
from vaultlib.film.checks import TrialFormatError
from vaultlib.film.plausibility import PlausibilityWarning

DATA = Path(__file__).resolve().parents[2] / "data" / "trials"


def copy_trial(tmp_path, name: str = "trial2") -> tuple[Path, Path]:
    """(csv, json) of a shipped trial copied into ``tmp_path``, its CSV hash removed (so that
    the tests may edit the CSV)."""
    for suffix in (".csv", ".json"):
        shutil.copy(DATA / f"{name}{suffix}", tmp_path / f"{name}{suffix}")
    csv_path, json_path = tmp_path / f"{name}.csv", tmp_path / f"{name}.json"
    edit_json(json_path, data_sha256=...)
    return csv_path, json_path


def relabel_rate(csv_path, json_path, fps: float) -> None:
    """The 100 frames/s film labelled ``fps``: the JSON and the time column both say so."""
    header, rows = read_rows(csv_path)
    for row in rows:
        row[1] = f"{int(row[0]) / fps:.6f}"
    write_rows(csv_path, header, rows)
    edit_json(json_path, fps=fps)


def loads_quietly(json_path) -> film.Trial:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        return film.load_trial(json_path)


def test_the_shipped_trials_and_their_truth_load_without_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(film.load_trials(DATA)) == 3
        assert len(film.load_truths(DATA)) == 3


@pytest.mark.parametrize("fps", [120.0, 80.0, 105.0])
def test_a_film_labelled_at_the_wrong_frame_rate_is_refused(tmp_path, fps):
    # 120 and 80 passed the 0.5 g free-flight check; 105 is a 5 % rate error (10 % in g)
    csv_path, json_path = copy_trial(tmp_path)
    relabel_rate(csv_path, json_path, fps)
    g = 9.774 * (fps / 100.0) ** 2  # trial2's fitted g, 9.774 m/s^2, times the rate squared
    message = refuses(
        json_path,
        str(csv_path),
        f"g = {g:.2f}",
        f"not {G:g} m/s^2",
        "the fall fits 100.2 frames/s",
        f"'fps' = {fps:g}",
        "--fps",
        "--scale",
        "'scale_m_per_unit'",
        '"gravity" to the trial JSON\'s "skip_checks"',
    )
    assert "frame rate" in message and "the scale" in message
    edit_json(json_path, skip_checks=["gravity"])  # the user knows better: loads
    assert loads_quietly(json_path).fps == fps


def to_pixels(csv_path, json_path, scale: float) -> None:
    """The film in pixels of 2 mm, its scale measured as ``scale`` (m per pixel)."""
    header, rows = read_rows(csv_path)
    for row in rows:
        row[2:] = [f"{float(v) / 0.002:.3f}" for v in row[2:]]
    write_rows(csv_path, header, rows)
    edit_json(json_path, units="pixel", scale_m_per_unit=scale)


@pytest.mark.parametrize("error", [0.10, 0.20, -0.10])
def test_a_pixel_scale_off_by_ten_per_cent_is_refused(tmp_path, error):
    csv_path, json_path = copy_trial(tmp_path)
    edit_json(json_path, segment_lengths_m="from film")  # the lengths scale with the film
    to_pixels(csv_path, json_path, 0.002)
    right = film.load_trial(json_path)  # the right scale: the trial of metres
    np.testing.assert_allclose(
        right.joints, film.load_trial(DATA / "trial2.json").joints, atol=1e-5
    )
    edit_json(json_path, scale_m_per_unit=0.002 * (1 + error))
    message = refuses(
        json_path,
        str(csv_path),
        "the CM falls at g = ",
        "--scale-from",
        f"the fall fits a scale {1 / (1 + error):.2f}",
        "'scale_m_per_unit'",
    )
    g = float(re.search(r"g = (\d+\.\d+) ", message)[1])
    to, ld = right.events["takeoff"], right.events["landing"]
    q = kinematics.joints_to_q(right.joints[to : ld + 1])
    cm = kinematics.center_of_mass(q, film.body_for(right))
    g_right = -plausibility.flight_fit(cm, right.fps)[0][1]
    assert g == pytest.approx(g_right * (1 + error), abs=0.01)  # g scales with the scale


def test_a_wrong_scale_with_measured_lengths_is_refused_at_the_lengths(tmp_path):
    csv_path, json_path = copy_trial(tmp_path)
    to_pixels(csv_path, json_path, 0.002 * 1.2)  # the film 20 % larger than the tape measure
    refuses(
        json_path, str(csv_path), "segment lengths given are not the film's", "or a wrong scale?"
    )


def test_another_gymnasts_segment_lengths_are_warned_or_refused(tmp_path):
    csv_path, json_path = copy_trial(tmp_path)
    given = np.array(json.loads(json_path.read_text())["segment_lengths_m"])
    edit_json(json_path, segment_lengths_m=(0.92 * given).round(4).tolist())  # 8 % smaller
    with pytest.warns(PlausibilityWarning) as caught:
        film.load_trial(json_path)
    message = str(caught[0].message)
    for words in (
        str(csv_path),
        "trunk+head+neck (shoulder-hip): segment_lengths_m[2] = 0.518 m",
        "the film's 0.564 m",
        "another gymnast",
        '"from film"',
        "--lengths",
    ):
        assert words in message, (words, message)
    edit_json(json_path, segment_lengths_m=(0.8 * given).round(4).tolist())  # 20 %: refused
    refuses(
        json_path,
        str(csv_path),
        "not the film's",
        "thigh (hip-knee)",
        "0.360 m",
        "the film's 0.451 m",
        "(-20.2%)",
        '"segment_lengths" to',
    )
    # overridden, the 8 % lengths load quietly (20 % would put the CM off any free flight)
    edit_json(
        json_path,
        segment_lengths_m=(0.92 * given).round(4).tolist(),
        skip_checks=["segment_lengths"],
    )
    loads_quietly(json_path)


@pytest.mark.parametrize("shift", [0.25, -0.25])
def test_a_floor_25_cm_off_is_refused_at_the_horse(tmp_path, shift):
    _, json_path = copy_trial(tmp_path)
    edit_json(json_path, origin=[0.0, shift])  # y = file y - shift: the floor 25 cm off
    refuses(
        json_path,
        "the hands must be on the horse",
        "within 0.15 m of its top",
        f"The wrist is {0.032 - shift:+.3f} m from the top",
        "the floor is not at y = 0",
        "--origin",
        '"floor" to',
    )
    edit_json(json_path, skip_checks=["floor"])  # within the coarse 0.5 m: loads
    loads_quietly(json_path)


def test_a_landing_below_the_floor_is_refused_naming_the_frame(tmp_path):
    csv_path, json_path = copy_trial(tmp_path, "trial1")  # its feet land lowest: 0.62 m
    edit_json(json_path, origin=[0.0, 0.7])  # no joint 0.3 m below the floor, the feet are
    landing = json.loads(json_path.read_text())["events"]["landing"]
    refuses(
        json_path,
        str(csv_path),
        f"at the landing (frame {landing} (line",
        "the ankle, is at y = -0.077 m",
        "more than 0.05 m below the floor",
        "'origin'",
    )


@pytest.mark.parametrize(
    ("mass", "words"),
    [(140.0, "pounds typed as kilograms? 140 lb is 63.5 kg"), (20.0, "check 'subject_mass_kg'")],
)
def test_a_mass_outside_the_gymnast_range_is_warned(tmp_path, mass, words):
    _, json_path = copy_trial(tmp_path)
    edit_json(json_path, subject_mass_kg=mass)
    with pytest.warns(PlausibilityWarning, match="outside the 25 to 110 kg") as caught:
        trial = film.load_trial(json_path)
    assert trial.meta["subject_mass_kg"] == mass  # a warning: the trial loads
    message = str(caught[0].message)
    assert str(json_path) in message and words in message, message
    assert ("pounds" in message) == (mass == 140.0)
    edit_json(json_path, skip_checks=["mass"])
    loads_quietly(json_path)


def test_the_hard_mass_range_is_unchanged():
    assert plausibility.MASS_RANGE_KG == (15.0, 150.0)


@pytest.mark.parametrize(
    ("value", "words"),
    [(["gravty"], "did you mean 'gravity'?"), ("gravity", "must be a list of check names")],
)
def test_a_bad_skip_checks_key_is_refused(tmp_path, value, words):
    _, json_path = copy_trial(tmp_path)
    edit_json(json_path, skip_checks=value)
    refuses(json_path, str(json_path), "'skip_checks'", words)


def test_save_trial_refuses_the_lie_and_keeps_the_override(tmp_path):
    csv_path, json_path = copy_trial(tmp_path)
    relabel_rate(csv_path, json_path, 120.0)
    edit_json(json_path, skip_checks=["gravity"])
    trial = film.load_trial(json_path)
    film.save_trial(trial, tmp_path / "out")  # the override is written back with the trial
    assert film.load_trial(tmp_path / "out" / "trial2.json").meta["skip_checks"] == ["gravity"]
    trial.meta.pop("skip_checks")
    with pytest.raises(TrialFormatError, match="the CM falls at g = 14.07"):
        film.save_trial(trial, tmp_path / "again")
    assert not (tmp_path / "again" / "trial2.json").exists()


def test_check_prints_the_lie(tmp_path, capsys):
    csv_path, json_path = copy_trial(tmp_path)
    relabel_rate(csv_path, json_path, 120.0)
    assert cli.main(["check", str(tmp_path)]) == 1
    out = capsys.readouterr().out
    assert f"FAIL trial2.json: {csv_path}: the CM falls at g = 14.07" in out
