"""Tests of vaultlib.views.explore and vaultlib.smoothing.explorer_data: the curves, live widget,
static HTML.

The trials are built here: a smooth motion of the seven generalized coordinates, turned into
joints by ``q_to_joints`` (the truth) and given seeded Gaussian noise on every joint (the raw
trial), so every curve can be checked against vaultlib.smoothing and vaultlib.smoothing.cutoff
directly.
"""

from __future__ import annotations

import base64
import io
import json
import re
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from vaultlib import film
from vaultlib.kinematics import joints_to_q, q_to_joints
from vaultlib.segments import THESIS_LENGTHS, thesis_body
from vaultlib.smoothing import butterworth, derivative
from vaultlib.smoothing import explorer_data as explore_data
from vaultlib.smoothing.cutoff import sign_change_count
from vaultlib.views import explore

FS = 100.0  # Hz, the thesis's film rate
N = 124  # frames, as trial 2's x1 in the thesis
EVENTS = {"hand_contact": 30, "takeoff": 50, "landing": 120}  # row indices
META = {
    "synthetic": True,
    "description": "SYNTHETIC motion for the explorer's tests",
    "subject_mass_kg": 68.92,
    "segment_lengths_m": THESIS_LENGTHS.tolist(),
    "horse": {"height_m": 1.35, "end_x_m": 3.1},
}
SIGMA = 0.005  # m, noise per joint coordinate (the thesis's digitizing error is about 9 mm)


def smooth_q(x3_start: float = 1.8) -> np.ndarray:
    """A smooth vault-like motion, shape (N, 7): wrist in flight, the body turning and flexing."""
    t = np.arange(N) / FS
    return np.column_stack(
        [
            1.0 + 4.0 * t,
            1.4 + 0.8 * t - 4.9 * t**2,
            x3_start - 6.0 * t,
            0.2 + 0.1 * np.sin(5 * t),
            0.3 + 0.2 * t,
            0.4 + 0.5 * np.sin(3 * t),
            -0.5 + 0.3 * t,
        ]
    )


def make_pair(name: str = "synth", *, seed: int = 0, q=None) -> tuple[film.Trial, film.Trial]:
    """(raw trial, truth trial) with the same frames; the raw joints carry seeded noise."""
    q = smooth_q() if q is None else q
    truth = q_to_joints(q, thesis_body())
    raw = truth + np.random.default_rng(seed).normal(0.0, SIGMA, truth.shape)
    t, frames = np.arange(N) / FS, np.arange(N)
    return (
        film.Trial(name, t, raw, frames, EVENTS, FS, META),
        film.Trial(name, t, truth, frames, EVENTS, FS, META | {"truth": True}),
    )


@pytest.fixture(scope="module")
def pair():
    return make_pair()


@pytest.fixture(scope="module")
def data(pair):
    return explore.ExplorerData([pair[0]], [pair[1]])


# --- the core ---------------------------------------------------------------------------------


@pytest.mark.parametrize("coordinate", ["x1", "x2", "x6"])
@pytest.mark.parametrize("order, name", [(0, "position"), (1, "velocity"), (2, "acceleration")])
def test_curves_are_the_smoothing_modules_results(pair, data, coordinate, order, name):
    raw_trial, truth_trial = pair
    k = explore.COORDINATES.index(coordinate)
    raw, true = joints_to_q(raw_trial.joints)[:, k], joints_to_q(truth_trial.joints)[:, k]

    def diff(x):
        return x if order == 0 else derivative(x, FS, n=order)

    for fc in (4.0, 6.0, 8.0):
        c = data.curves("synth", coordinate, name, fc)
        np.testing.assert_array_equal(c.time, raw_trial.time)
        np.testing.assert_allclose(c.raw, diff(raw), rtol=0, atol=1e-12)
        np.testing.assert_allclose(c.smoothed, diff(butterworth(raw, FS, fc)), rtol=0, atol=1e-9)
        np.testing.assert_allclose(c.truth, diff(true), rtol=0, atol=1e-9)
        assert c.sign_changes == sign_change_count(raw, butterworth(raw, FS, fc))


def test_truth_is_the_motion_it_was_built_from(data):
    np.testing.assert_allclose(data.true_q("synth"), smooth_q(), atol=1e-12)
    # the raw coordinates are the truth plus noise of about the size put in
    err = data.raw_q("synth")[:, :2] - smooth_q()[:, :2]
    assert 0.5 * SIGMA < err.std() < 2 * SIGMA


def test_sign_changes_grow_with_the_cutoff_towards_the_white_noise_count(data):
    counts = [data.curves("synth", "x2", "position", f).sign_changes for f in (2.0, 6.0, 15.0)]
    mean, sd = data.expected_sign_changes("synth")
    assert (mean, sd) == ((N - 1) / 2, np.sqrt(N - 1) / 2)
    assert counts[0] < counts[1] < counts[2]
    assert counts[0] < mean - 3 * sd  # 2 Hz leaves signal in the residual: long runs


def test_truth_angles_are_moved_to_the_branch_of_the_raw_ones():
    q = smooth_q(x3_start=np.pi - 0.002)  # the forearm angle starts at the +-pi seam
    raw_trial, truth_trial = make_pair(q=q)
    q_raw = q.copy()
    q_raw[0, 2] += 0.004  # over the seam: joints_to_q starts the raw x3 near -pi
    raw_trial = film.Trial(
        "synth", raw_trial.time, q_to_joints(q_raw, thesis_body()), raw_trial.frames, EVENTS, FS
    )
    d = explore.ExplorerData([raw_trial], [truth_trial])
    assert abs(d.raw_q("synth")[0, 2] - joints_to_q(truth_trial.joints)[0, 2]) > 6  # the seam
    assert np.max(np.abs(d.true_q("synth")[:, 2] - d.raw_q("synth")[:, 2])) < 0.01


def test_data_without_truth_and_inputs_left_alone(pair):
    raw_trial, _ = pair
    joints = raw_trial.joints.copy()
    d = explore.ExplorerData([raw_trial])
    assert d.true_q("synth") is None
    assert d.curves("synth", "x3", "velocity", 6.0).truth is None
    np.testing.assert_array_equal(raw_trial.joints, joints)
    with pytest.raises(ValueError):
        d.raw_q("synth")[0, 0] = 1.0  # read-only


@pytest.mark.parametrize(
    "args, word",
    [
        (("synth", "x8", "velocity", 6.0), "coordinate"),
        (("synth", "x2", "jerk", 6.0), "derivative"),
        (("synth", "x2", "velocity", 0.0), "cutoff"),
        (("synth", "x2", "velocity", 50.0), "cutoff"),
        (("synth", "x2", "velocity", -3.0), "cutoff"),
        (("synth", "x2", "velocity", float("nan")), "cutoff"),
        (("nope", "x2", "velocity", 6.0), "trial"),
    ],
)
def test_curves_refuse_bad_input_naming_the_parameter(data, args, word):
    with pytest.raises(ValueError, match=word):
        data.curves(*args)


def test_bad_trial_lists_are_refused(pair):
    raw_trial, truth_trial = pair
    with pytest.raises(ValueError, match="trials"):
        explore.ExplorerData([])
    with pytest.raises(ValueError, match="trials"):
        explore.ExplorerData([raw_trial, raw_trial])
    short = film.Trial("synth", truth_trial.time[:-1], truth_trial.joints[:-1],
                       truth_trial.frames[:-1], EVENTS, FS)  # fmt: skip
    with pytest.raises(ValueError, match="truths"):
        explore.ExplorerData([raw_trial], [short])


@pytest.mark.parametrize("module", ["vaultlib.smoothing.explorer_data", "vaultlib.views.explore"])
def test_core_imports_no_plotting_or_widgets(module):
    code = f"import sys, {module}; print(*(m in sys.modules for m in ('matplotlib', 'ipywidgets')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_explore_re_exports_the_core():
    """Notebooks use explore.ExplorerData, explore.COORDINATES, ...: explore_data's objects."""
    for name in ["ExplorerData", "Curves", "COORDINATES", "DERIVATIVES", "NAMES", "UNITS",
                 "axis_label"]:  # fmt: skip
        assert getattr(explore, name) is getattr(explore_data, name), name


# --- the live widget --------------------------------------------------------------------------


def png_size(data: bytes) -> tuple[int, int]:
    return Image.open(io.BytesIO(data)).size


def test_live_widget_redraws_on_slider_and_menu_changes(pair, data):
    box = explore.explorer(list(pair[:1]), list(pair[1:]), coordinate="x2", cutoff=6.0)
    (trial, coordinate, deriv), slider, image, label = box.children[0].children, *box.children[1:]
    assert (trial.value, coordinate.value, deriv.value) == ("synth", "x2", "velocity")
    assert (slider.min, slider.max, slider.step, slider.value) == (2.0, 15.0, 0.5, 6.0)
    first, first_label = bytes(image.value), label.value
    assert png_size(first) == (2 * explore.FRAME_PX[0], 2 * explore.FRAME_PX[1])
    assert (
        f" {data.curves('synth', 'x2', 'velocity', 6.0).sign_changes} sign changes" in first_label
    )
    slider.value = 12.0
    assert bytes(image.value) != first
    count = data.curves("synth", "x2", "velocity", 12.0).sign_changes
    assert label.value.startswith(f"cut-off 12.0 Hz: {count} sign changes")
    at_12 = bytes(image.value)
    coordinate.value = "x6"
    assert bytes(image.value) != at_12
    assert f"{data.curves('synth', 'x6', 'velocity', 12.0).sign_changes} sign" in label.value


def test_live_slider_stops_below_the_nyquist_frequency_of_a_slow_film(pair):
    raw, truth = pair
    slow = film.Trial("slow", raw.time * 4, raw.joints, raw.frames, EVENTS, 25.0, META)
    box = explore.explorer([raw, slow], [truth], cutoff=15.0)
    (trial, *_), slider, image, label = box.children[0].children, *box.children[1:]
    before = bytes(image.value)
    trial.value = "slow"  # fs/2 = 12.5 Hz: the slider's top becomes 12 Hz
    assert (slider.max, slider.value) == (12.0, 12.0)
    assert bytes(image.value) != before and label.value.startswith("cut-off 12.0 Hz")
    trial.value = "synth"
    assert slider.max == 15.0


def test_live_widget_refuses_bad_choices(pair):
    with pytest.raises(ValueError, match="coordinate"):
        explore.explorer([pair[0]], coordinate="hip")
    with pytest.raises(ValueError, match="derivative"):
        explore.explorer([pair[0]], derivative="speed")
    with pytest.raises(ValueError, match="trial"):
        explore.explorer([pair[0]], trial="trial9")
    with pytest.raises(ValueError, match="cutoff"):
        explore.explorer([pair[0]], cutoff=20.0)
    with pytest.raises(ValueError, match="truths"):
        explore.explorer(explore.ExplorerData([pair[0]]), [pair[1]])


# --- the static page --------------------------------------------------------------------------

CUTOFFS = np.arange(2.0, 15.5, 0.5)


def payload(page: str, key: str = "cutoff") -> dict:
    root = explore.ID_PREFIX + key
    m = re.search(rf'<script type="application/json" id="{root}-data">(.*?)</script>', page, re.S)
    return json.loads(m.group(1))


@pytest.fixture(scope="module")
def page(data):
    return explore.static_explorer(data, coordinate="x2", derivative="velocity", cutoffs=CUTOFFS)


def test_static_page_has_one_frame_per_cutoff_with_its_count(data, page):
    p = payload(page)
    assert p["cutoffs"] == [f"{f:.1f}" for f in CUTOFFS]
    (view,) = p["views"]
    assert len(view["frames"]) == len(view["counts"]) == len(CUTOFFS)
    pngs = [base64.b64decode(f) for f in view["frames"]]
    assert all(png_size(b) == (2 * explore.FRAME_PX[0], 2 * explore.FRAME_PX[1]) for b in pngs)
    assert len(set(pngs)) == len(CUTOFFS)  # the smoothed curve moves with every cut-off
    for f, text in zip(CUTOFFS, view["counts"], strict=True):
        assert text.startswith(f"{data.curves('synth', 'x2', 'velocity', f).sign_changes} sign")
    start = int(np.argmin(np.abs(CUTOFFS - 6.0)))  # the thesis's cut-off is shown first
    assert f'value="{start}"' in page and f'max="{len(CUTOFFS) - 1}"' in page
    assert view["frames"][start] in page.split("<script")[0]
    # frames at the book's 2x (issue #28): about 21 kB each (at 1x they were 15 kB)
    assert len(page) < 27 * 24_000  # small frames: the page stays light


def test_static_page_is_offline_and_deterministic(data, page):
    assert not re.search(r"https?://|//cdn|\bsrc=\"(?!data:)", page)
    assert explore.static_explorer(data, cutoffs=CUTOFFS) == page
    ids = re.findall(r'id="([^"]+)"', page)
    assert ids and all(i.startswith("vaultbook-explorer-cutoff") for i in ids)
    other = explore.static_explorer(data, cutoffs=CUTOFFS[:3], key="second")
    assert set(re.findall(r'id="([^"]+)"', other)).isdisjoint(ids)


def test_static_page_menus_cover_every_view(data):
    pages = explore.static_explorer(
        data, coordinate=("x2", "x6"), derivative=("position", "velocity"), cutoffs=[4, 6, 8]
    )
    p = payload(pages)
    assert p["sizes"] == [1, 2, 2] and len(p["views"]) == 4
    assert 'id="vaultbook-explorer-cutoff-coordinate"' in pages
    assert 'id="vaultbook-explorer-cutoff-derivative"' in pages
    assert 'id="vaultbook-explorer-cutoff-trial"' not in pages  # one trial: no menu
    # view index = coordinate * 2 + derivative, the order the script computes
    x6_velocity = p["views"][3]["counts"]
    assert x6_velocity[1].startswith(f"{data.curves('synth', 'x6', 'velocity', 6).sign_changes} ")


@pytest.mark.parametrize(
    "options, word",
    [
        ({"coordinate": "x9"}, "coordinate"),
        ({"derivative": ("velocity", "jerk")}, "derivative"),
        ({"trial": "other"}, "trial"),
        ({"cutoffs": [2.0, 60.0]}, "cutoffs"),
        ({"cutoffs": [6.0]}, "cutoffs"),
        ({"cutoffs": [8.0, 6.0]}, "cutoffs"),
        ({"key": "bad key"}, "key"),
        ({"key": '"><script>'}, "key"),
        ({"coordinate": explore.COORDINATES, "derivative": explore.DERIVATIVES}, "max_frames"),
    ],
)
def test_static_page_refuses_bad_input_naming_the_parameter(data, options, word):
    with pytest.raises(ValueError, match=word):
        explore.static_explorer(data, **options)
