"""Tests of the suggested events and sanity checks, on a synthetic vault with known events.

``vault_motion`` is also used by tests/test_importers.py and tests/test_cli.py.
"""

import numpy as np
import pytest
from signals import FPS, vault_motion
from signals import VAULT_BODY as BODY

from vaultlib.constants import G
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers import events
from vaultlib.views import plotting


def test_events_recovered_exactly_without_filtering():
    t, joints, truth = vault_motion()
    found = events.suggest_events(t, joints, fps=FPS, body=BODY, cutoff=None)
    assert {k: found[k] for k in truth} == truth


def test_events_recovered_within_a_few_frames_from_noisy_film():
    t, joints, truth = vault_motion()
    rng = np.random.default_rng(1)
    noisy = joints + rng.normal(0, 0.003, joints.shape)  # 3 mm digitizing noise
    found = events.suggest_events(t, noisy, fps=FPS, body=BODY)
    # The 6 Hz dual-pass filter spreads a velocity jump over ~+-4 frames (0.04 s).
    for k, row in truth.items():
        assert abs(found[k] - row) <= 4, (k, found[k], row)
    ev = found["evidence"]
    assert ev["wrist_speed"].shape == (len(t),) and ev["cm_acceleration"].shape == (len(t), 2)


def test_events_do_not_depend_on_the_frame_rate_when_time_is_the_same():
    t, joints, truth = vault_motion(n=260, hc=40, to=80, ld=220, fps=200.0, omega=-6.0)
    found = events.suggest_events(t, joints, fps=200.0, body=BODY, cutoff=None)
    assert {k: found[k] for k in truth} == truth


def test_no_contact_is_reported():
    t, joints, _ = vault_motion()
    flying = joints[45:105]  # postflight only
    with pytest.raises(ValueError, match="no horse contact"):
        events.suggest_events(t[45:105], flying, fps=FPS, body=BODY, cutoff=None)


def test_no_flight_phase_is_reported():
    t, joints, ev = vault_motion()
    still = joints.copy()
    still[ev["takeoff"] :] = joints[ev["takeoff"]]  # the body never leaves the horse
    still[: ev["hand_contact"]] = joints[: ev["hand_contact"]]
    with pytest.raises(ValueError, match="no flight phase"):
        events.suggest_events(t, still, fps=FPS, body=BODY, cutoff=None)


def test_film_ending_in_flight_is_reported():
    t, joints, _ = vault_motion()
    with pytest.raises(ValueError, match="ends in flight"):
        events.suggest_events(t[:100], joints[:100], fps=FPS, body=BODY, cutoff=None)


@pytest.mark.parametrize("fps", [5.0, 9.9, 20000.0])
def test_implausible_frame_rates_are_refused(fps):
    with pytest.raises(TrialFormatError, match="implausible"):
        events.check_frame_rate(fps)


def landing_by_refitting(cm, start, fps, tolerance):
    """The landing rule by its definition: refit the parabola to rows start..row-1 each row."""
    g = np.array([0.0, -G])
    for row in range(start + 4, len(cm) - 1):
        t = np.arange(start, row) / fps
        design = np.column_stack([np.ones_like(t), t])
        coef, *_ = np.linalg.lstsq(design, cm[start:row] - 0.5 * g * t[:, None] ** 2, rcond=None)
        ahead = np.arange(row, row + 2) / fps
        pred = np.column_stack([np.ones(2), ahead]) @ coef + 0.5 * g * ahead[:, None] ** 2
        if (np.linalg.norm(cm[row : row + 2] - pred, axis=1) > tolerance).all():
            return row
    return None


@pytest.mark.parametrize("seed", range(6))
def test_landing_from_running_sums_equals_refitting_every_window(seed):
    t, joints, _ = vault_motion()
    rng = np.random.default_rng(seed)
    noisy = joints + rng.normal(0, 0.002 * seed, joints.shape)  # 0 to 10 mm of noise
    found = events.suggest_events(t, noisy, fps=FPS, body=BODY)
    cm = found["evidence"]["cm"]
    start = found["takeoff"] + 2
    tolerance = events.POSITION_TOLERANCE
    assert found["landing"] == landing_by_refitting(cm, start, FPS, tolerance)
    # from later starts too (shorter windows), and on the still body after the landing
    for later in range(start, len(cm) - 6, 9):
        got = events._end_of_flight(cm, later, FPS, tolerance)
        assert got == landing_by_refitting(cm, later, FPS, tolerance)


def test_plot_events_returns_a_figure():
    import matplotlib

    matplotlib.use("Agg")
    t, joints, _ = vault_motion()
    found = events.suggest_events(t, joints, fps=FPS, body=BODY, cutoff=None)
    fig = plotting.plot_events(t, found, evidence=found["evidence"], joints=joints)
    assert len(fig.axes) == 2
    lines = [ln for ln in fig.axes[0].lines if ln.get_xdata()[0] == t[found["takeoff"]]]
    assert lines  # a vertical line at take-off
