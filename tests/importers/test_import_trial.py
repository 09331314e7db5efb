"""Tests of the importers on files written here in each tool's documented layout."""

import re
import warnings

import numpy as np
import pytest
from exports import ENGLISH, FRENCH, write_kinovea
from signals import FPS, vault_motion

from vaultlib import film, importers
from vaultlib.film.checks import TrialFormatError
from vaultlib.film.plausibility import PlausibilityWarning

HORSE = {"height_m": 1.35, "end_x_m": 3.6}
SCALE = 0.004  # m per pixel
ORIGIN_PX = (100.0, 900.0)  # floor point in the image (pixels, y down)


@pytest.fixture(scope="module")
def motion():
    return vault_motion()


def to_pixels(joints):
    px = joints / SCALE
    return np.stack([ORIGIN_PX[0] + px[..., 0], ORIGIN_PX[1] - px[..., 1]], axis=-1)


def test_kinovea_round_trip_with_decimal_commas(tmp_path, motion):
    t, joints, ev = motion
    path = write_kinovea(tmp_path / "vault.csv", t, joints * 100.0, FRENCH)  # cm, y up
    trial = importers.import_trial(path, units="cm", mass=68.92, horse=HORSE)
    assert isinstance(trial, film.Trial)
    assert trial.fps == FPS
    # 6 decimals of cm: rounding 5e-9 m.
    np.testing.assert_allclose(trial.joints, joints, atol=1e-8)
    # Suggested from the 6 Hz filtered kinematics: within a few frames of the truth.
    assert all(abs(trial.events[k] - ev[k]) <= 4 for k in ev)
    exact = importers.import_trial(path, units="cm", event_options={"cutoff": None})
    assert exact.events == ev
    assert trial.meta["import"]["joints"]["shoulder"] == "Gymnaste/Épaule"
    csv_path, json_path = film.save_trial(trial, tmp_path / "out")
    back = film.load_trial(json_path)
    np.testing.assert_allclose(back.joints, joints, atol=1e-6)
    assert back.events == trial.events


def test_kinovea_semicolon_separator_ms_time_and_given_events(tmp_path, motion):
    t, joints, ev = motion
    path = write_kinovea(tmp_path / "v.csv", t * 1000.0, joints * 1000.0, ENGLISH, sep=";")
    frames = [ev["hand_contact"], ev["takeoff"], ev["landing"]]
    trial = importers.import_trial(path, units="mm", events=frames, mass=60.0)
    assert trial.events == ev and trial.meta["import"]["events"] == "given"
    np.testing.assert_allclose(trial.joints, joints, atol=1e-8)


def test_kinovea_pixels_about_the_image_centre_with_scale_and_origin(tmp_path, motion):
    t, joints, _ = motion
    px = joints / SCALE - np.array([320.0, 240.0])  # pixels about the centre, y up
    path = write_kinovea(tmp_path / "p.csv", t, px, ENGLISH, decimal=".")
    trial = importers.import_trial(path, units="pixel", scale=SCALE, origin=(-320.0, -240.0))
    np.testing.assert_allclose(trial.joints, joints, atol=1e-8)
    assert trial.meta["converted_from"]["units"] == "pixel"


def test_unknown_units_are_an_error_never_a_guess(tmp_path, motion):
    t, joints, _ = motion
    path = write_kinovea(tmp_path / "u.csv", t, joints, ENGLISH)
    with pytest.raises(TrialFormatError, match="does not say in which unit.*units="):
        importers.import_trial(path)


def test_pixels_without_scale_are_refused(tmp_path, motion):
    t, joints, _ = motion
    path = write_kinovea(tmp_path / "s.csv", t, joints / SCALE, ENGLISH)
    with pytest.raises(TrialFormatError, match="need scale="):
        importers.import_trial(path, units="pixel")


def test_empty_cells_are_reported_per_joint_and_frame_unless_filled(tmp_path, motion):
    t, joints, _ = motion
    holes = joints.copy()
    holes[50:52, 2] = np.nan  # shoulder missing in frames 50-51
    holes[70, 4, 0] = np.nan  # knee x missing in frame 70
    path = write_kinovea(tmp_path / "g.csv", t, holes, ENGLISH)
    with pytest.raises(TrialFormatError) as err:
        importers.import_trial(path, units="m")
    msg = str(err.value)
    assert "shoulder ('Gymnaste/Shoulder'): frames 50-51" in msg
    assert "knee ('Gymnaste/Knee'): frames 70" in msg and "fill_gaps" in msg
    trial = importers.import_trial(path, units="m", fill_gaps=2)
    assert trial.meta["gaps_filled"] == [
        {"joint": "shoulder", "frames": [50, 51]},
        {"joint": "knee", "frames": [70]},
    ]
    np.testing.assert_allclose(trial.joints[50:52, 2], joints[50:52, 2], atol=5e-3)


def test_unmapped_joint_lists_the_available_names(tmp_path, motion):
    t, joints, _ = motion
    names = ("Wrist", "Elbow", "Shoulder", "Hip", "P5", "Ankle")
    path = write_kinovea(tmp_path / "m.csv", t, joints, names)
    with pytest.raises(TrialFormatError, match=r"cannot map joint\(s\) knee.*'Gymnaste/P5'"):
        importers.import_trial(path, units="m")
    trial = importers.import_trial(path, units="m", mapping={"Gymnaste/P5": "knee"})
    np.testing.assert_allclose(trial.joints, joints, atol=5e-7)  # 6 decimals of m
    with pytest.raises(TrialFormatError, match="mapping: no point named 'P6'.*point names are"):
        importers.import_trial(path, units="m", mapping={"knee": "P6"})
    with pytest.raises(ValueError, match="mapping: unknown joint 'kne'.*did you mean 'knee'"):
        importers.import_trial(path, units="m", mapping={"kne": "Gymnaste/P5"})


def test_joints_is_a_deprecated_alias_of_mapping(tmp_path, motion):
    t, joints, _ = motion
    names = ("Wrist", "Elbow", "Shoulder", "Hip", "P5", "Ankle")
    path = write_kinovea(tmp_path / "a.csv", t, joints, names)
    mapping = {"Gymnaste/P5": "knee"}
    new = importers.import_trial(path, units="m", mapping=mapping)
    with pytest.warns(DeprecationWarning, match="mapping="):
        old = importers.import_trial(path, units="m", joints=mapping)
    np.testing.assert_array_equal(old.joints, new.joints)
    assert old.meta["import"] == new.meta["import"]
    with pytest.raises(TypeError, match="mapping= only"):
        importers.import_trial(path, units="m", mapping=mapping, joints=mapping)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)  # the new keyword warns of nothing
        importers.import_trial(path, units="m", mapping=mapping)


def test_french_and_english_names_are_suggested_left_side_first():
    assert importers.suggest_mapping(FRENCH) == dict(
        zip(("wrist", "elbow", "shoulder", "hip", "knee", "ankle"), FRENCH, strict=True)
    )
    names = ["right_knee", "left_knee", "Genou droit"]
    assert importers.suggest_mapping(names)["knee"] == "left_knee"
    assert "knee" not in importers.suggest_mapping(["knee 1", "knee 2"])  # ambiguous


def test_hand_is_suggested_as_wrist_with_a_warning():
    with pytest.warns(UserWarning, match="no wrist point.*'Main'"):
        mapping = importers.suggest_mapping(["Main", "Coude", "epaule"])
    assert mapping == {"wrist": "Main", "elbow": "Coude", "shoulder": "epaule"}
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert importers.suggest_mapping(["Main", "Poignet"]) == {"wrist": "Poignet"}


def test_kinovea_old_text_export_with_repeating_timecodes(tmp_path):
    fps = 120.0
    t, joints, ev = vault_motion(n=156, hc=24, to=48, ld=132, fps=fps)
    lines = ["#Kinovea Trajectory data export", "#T X Y", ""]
    for k, name in enumerate(ENGLISH):
        lines.append(f"# {name}")
        for ti, (x, y) in zip(t, joints[:, k] * 100.0, strict=True):
            cs = int(round(ti * 100))  # hundredths: repeat at 120 frames/s
            code = f"0:00:{cs // 100:02d}:{cs % 100:02d}"
            lines.append(f"{code} {x:.2f} {y:.2f}".replace(".", ","))
        lines.append("")
    path = tmp_path / "old.txt"
    path.write_text("\n".join(lines), encoding="latin-1")
    codes = [ln.split()[0] for ln in lines[4:40]]
    assert len(set(codes)) < len(codes)  # the file really has duplicate timecodes
    with pytest.raises(TrialFormatError, match="pass fps="):
        importers.import_trial(path, units="cm")
    trial = importers.import_trial(path, units="cm", fps=fps, events=list(ev.values()))
    np.testing.assert_allclose(trial.joints, joints, atol=5e-5)  # 2 decimals of cm
    assert trial.frames[0] == 0 and trial.n_frames == len(t)


def test_tracker_multi_export_with_tabs_comma_decimals_and_scientific_notation(tmp_path, motion):
    t, joints, ev = motion
    keep = np.ones(len(t), bool)
    keep[60] = False  # Tracker skipped frame 60: a missing frame
    rows = ["#multi:", "\t" + "\t\t".join(FRENCH) + "\t", "t" + "\tx\ty" * 6]
    for i in np.flatnonzero(keep):
        vals = [t[i]] + list(joints[i].ravel())
        rows.append("\t".join(f"{v:.9E}".replace(".", ",") for v in vals))
    path = tmp_path / "tracker.txt"
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    with pytest.raises(TrialFormatError, match=r"wrist \('Poignet'\): frames 60"):
        importers.import_trial(path, units="m")
    trial = importers.import_trial(path, units="m", fill_gaps=1, mass=68.92)
    assert trial.fps == FPS and trial.n_frames == len(t)
    np.testing.assert_allclose(trial.joints[keep], joints[keep], atol=1e-8)
    assert trial.meta["import"]["tool"] == "tracker"


def test_tracker_single_track_csv_layout_is_read(tmp_path):
    path = tmp_path / "one.csv"
    path.write_text("mass A\nt,x,y\n0.0,1.0,2.0\n0.01,1.5,\n", encoding="utf-8")
    tracks = importers.read_tracks(path)
    assert tracks.names == ("mass A",) and tracks.tool == "tracker"
    assert np.isnan(tracks.xy[1, 0, 1]) and tracks.xy[1, 0, 0] == 1.5


def test_dltdv_pixels_y_down_with_nan(tmp_path, motion):
    t, joints, ev = motion
    px = to_pixels(joints)
    px[30, 1] = np.nan
    head = ",".join(f"pt{k + 1}_cam1_{a}" for k in range(6) for a in "XY")
    body = [
        ",".join("NaN" if np.isnan(v) else f"{v:.4f}" for v in r) for r in px.reshape(len(t), -1)
    ]
    path = tmp_path / "trialxypts.csv"
    path.write_text("\n".join([head] + body) + "\n", encoding="utf-8")
    mapping = dict(zip(("wrist", "elbow", "shoulder", "hip", "knee", "ankle"),
                       [f"pt{k}" for k in range(1, 7)], strict=True))  # fmt: skip
    opts = dict(fps=FPS, mapping=mapping, scale=SCALE, origin=ORIGIN_PX)
    with pytest.raises(TrialFormatError, match="y_down=True"):
        importers.import_trial(path, **opts)
    with pytest.raises(TrialFormatError, match=r"elbow \('pt2'\): frames 31"):
        importers.import_trial(path, y_down=True, **opts)  # DLTdv frames count from 1
    trial = importers.import_trial(path, y_down=True, fill_gaps=1, **opts)
    assert trial.frames[0] == 1
    np.testing.assert_allclose(np.delete(trial.joints, 30, 0), np.delete(joints, 30, 0), atol=1e-6)


def test_deeplabcut_likelihood_threshold_makes_reported_gaps(tmp_path, motion):
    t, joints, ev = motion
    px = to_pixels(joints)
    parts = ["leftwrist", "leftelbow", "leftshoulder", "lefthip", "leftknee", "leftankle"]
    like = np.full((len(t), 6), 0.99)
    like[80, 4] = 0.2  # a doubtful knee
    lines = [
        "scorer" + ",DLC_resnet50" * 18,
        "bodyparts" + "".join(f",{p},{p},{p}" for p in parts),
        "coords" + ",x,y,likelihood" * 6,
    ]
    for i in range(len(t)):
        vals = [f"{px[i, k, 0]:.3f},{px[i, k, 1]:.3f},{like[i, k]:.3f}" for k in range(6)]
        lines.append(f"{i}," + ",".join(vals))
    path = tmp_path / "videoDLC_resnet50.csv"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    opts = dict(fps=FPS, scale=SCALE, origin=ORIGIN_PX)
    with pytest.raises(TrialFormatError, match=r"knee \('leftknee'\): frames 80 \(some for a low"):
        importers.import_trial(path, **opts)
    trial = importers.import_trial(path, fill_gaps=2, **opts)  # y down from the format
    np.testing.assert_allclose(np.delete(trial.joints, 80, 0), np.delete(joints, 80, 0), atol=1e-5)
    relaxed = importers.import_trial(path, likelihood=0.1, **opts)
    assert "gaps_filled" not in relaxed.meta


def test_duplicate_frames_are_refused(tmp_path, motion):
    t, joints, _ = motion
    t2 = t.copy()
    t2[41] = t2[40]
    path = write_kinovea(tmp_path / "d.csv", t2, joints, ENGLISH)
    with pytest.raises(TrialFormatError, match="frame 40 repeats"):
        importers.import_trial(path, units="m", fps=FPS)


def test_implausible_frame_rate_is_refused(tmp_path, motion):
    t, joints, _ = motion
    path = write_kinovea(tmp_path / "f.csv", t * 20.0, joints, ENGLISH)  # 5 frames/s
    with pytest.raises(TrialFormatError, match=r"fps = 5 frames/s is implausible.*10 to 10000"):
        importers.import_trial(path, units="m", time_unit="s")


@pytest.mark.parametrize("fps", [10.0, 24.0, 25.0, 29.97])
def test_film_and_video_frame_rates_are_plausible(fps):
    from vaultlib.importers.events import check_frame_rate

    assert check_frame_rate(fps) == fps  # 24 fps film, 25 fps PAL, 29.97 fps NTSC


def test_scale_from_length_and_bad_input():
    assert importers.scale_from_length((0, 0), (300, 400), 2.0) == pytest.approx(0.004)
    with pytest.raises(ValueError, match="must differ"):
        importers.scale_from_length((1, 1), (1, 1), 1.0)
    with pytest.raises(ValueError, match="format must be"):
        importers.read_tracks("x.csv", format="vicon")


def test_missing_and_unrecognised_files(tmp_path):
    with pytest.raises(FileNotFoundError, match="export file not found"):
        importers.import_trial(tmp_path / "none.csv")
    path = tmp_path / "other.csv"
    path.write_text("a,b,c\n1,2,3\n", encoding="utf-8")
    with pytest.raises(TrialFormatError, match="cannot tell which tool") as err:
        importers.import_trial(path)
    for name in importers.FORMATS:  # every format read is named, not the text ones only
        assert repr(name) in str(err.value)
    assert len(importers.FORMATS) == 9 and "--format" in str(err.value)


def test_a_kinovea_annotation_file_is_detected_and_a_truncated_one_named(tmp_path):
    kva = tmp_path / "jump.kva"
    kva.write_text('<?xml version="1.0" encoding="utf-8"?>\n<KinoveaVideoAnalysis>\n'
                   "<FormatVersion>2.0</FormatVersion>\n</KinoveaVideoAnalysis>\n")  # fmt: skip
    with pytest.raises(TrialFormatError, match=r"jump\.kva: a Kinovea annotation file \(\.kva\) "
                       r"without <AverageTimeStampsPerFrame>"):  # fmt: skip
        importers.read_tracks(kva)
    other = tmp_path / "notes.kva"
    other.write_text('<?xml version="1.0"?>\n<Workbook/>\n')
    words = r"notes\.kva: expected a Kinovea annotation file \(\.kva\), whose root element is "
    with pytest.raises(TrialFormatError, match=words + "<KinoveaVideoAnalysis>; found <Workbook>"):
        importers.read_tracks(other)


def _relabelled_export(tmp_path):
    """The shipped trial1 (a 100 frames/s film) as a TRC labelled 120 frames/s, and its events."""
    from vaultlib.importers.writers import write_trc

    real = film.load_trial(film.data_dir() / "trial1.json")
    fast = film.Trial("fast", real.frames / 120.0, real.joints, real.frames, real.events, 120.0,
                      dict(real.meta))  # fmt: skip
    events = [real.meta["events"][k] for k in ("hand_contact", "takeoff", "landing")]
    return write_trc(fast, tmp_path / "fast.trc"), events, real.meta["horse"]


def test_skip_checks_passes_the_override_to_the_checks_and_the_trial(tmp_path):
    path, events, horse = _relabelled_export(tmp_path)
    options = dict(plane="XY", events=events, mass=68.92, horse=horse)
    with pytest.raises(TrialFormatError, match="the CM falls at g = 14.0"):
        importers.import_trial(path, **options)
    trial = importers.import_trial(path, **options, skip_checks=["gravity"])
    assert trial.meta["skip_checks"] == ["gravity"]
    json_path = film.save_trial(trial, tmp_path / "out")[1]  # save and load skip it too
    assert film.load_trial(json_path).meta["skip_checks"] == ["gravity"]


def test_skip_checks_mass_silences_the_mass_warning(tmp_path, motion):
    t, joints, _ = motion
    path = write_kinovea(tmp_path / "vault.csv", t, joints * 100.0, ENGLISH)
    options = dict(units="cm", mass=140.0, events=[20, 40, 111], horse=HORSE)
    with pytest.warns(PlausibilityWarning, match="pounds typed as kilograms") as caught:
        importers.import_trial(path, **options)
    assert caught[0].message.source == str(path) and caught[0].message.check == "mass"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        trial = importers.import_trial(path, **options, skip_checks=("mass",))
    assert trial.meta["skip_checks"] == ["mass"]


@pytest.mark.parametrize(
    ("names", "words"),
    [(["gravty"], "did you mean 'gravity'?"), ("mass", "must be a list of check names")],
)
def test_skip_checks_names_only_checks_that_can_be_skipped(tmp_path, motion, names, words):
    t, joints, _ = motion
    path = write_kinovea(tmp_path / "vault.csv", t, joints * 100.0, ENGLISH)
    with pytest.raises(ValueError, match=re.escape(words)):
        importers.import_trial(path, units="cm", events=[20, 40, 111], skip_checks=names)
