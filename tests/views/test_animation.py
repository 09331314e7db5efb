"""vaultlib.views.animation: frame count, offline and reproducible HTML, bad input."""

import base64
import io
import re

import matplotlib
import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from PIL import Image

from vaultlib.kinematics import q_to_joints
from vaultlib.postflight import simulation
from vaultlib.segments import thesis_body
from vaultlib.views import animation

matplotlib.use("Agg")

BODY = thesis_body()
N = 5


def _frames(n=N, dx=0.0):
    """A body rotating about its wrist, standing on the floor in front of the horse."""
    q = np.zeros((n, 7))
    q[:, 0], q[:, 1] = 0.5 + dx, 1.35
    q[:, 2] = np.linspace(1.4, 2.0, n)
    q[:, 3:] = [-0.2, 0.6, 0.1, -0.1]
    return q_to_joints(q, BODY)


@pytest.fixture(scope="module")
def anim():
    return animation.vault_animation(_frames(), _frames(dx=0.3), horse_end_x=2.0, dpi=30)


@pytest.fixture(scope="module")
def html(anim):
    return animation.animation_html(anim, uid="test")


def test_frame_count_is_the_input_length(anim, html):
    assert len(list(anim.new_frame_seq())) == N


def test_html_has_one_embedded_frame_per_input_frame(html):
    assert len(re.findall(r"frames\[\d+\] = \"data:image/png;base64,", html)) == N


def test_html_is_offline(html):
    assert not re.search(r"https?://", html)
    assert "font-awesome" not in html.lower()


def test_html_id_is_fixed_and_frames_are_one_line(html):
    assert not re.search(r"[0-9a-f]{32}", html)  # matplotlib's random uuid is gone
    assert 'id="_anim_imgtest"' in html and "animtest.play_animation()" in html
    for line in re.findall(r"frames\[\d+\] = (\"data:.*)", html):
        assert line.endswith('"')  # the whole base64 payload on one line


def test_same_input_same_html():
    make = lambda: animation.animation_html(  # noqa: E731
        animation.vault_animation(_frames(3), _frames(3), horse_end_x=2.0, dpi=30)
    )
    assert make() == make()


def test_resample_keeps_ends_and_order():
    a = np.arange(10.0)
    r = simulation.resample(a, 4)
    assert r[0] == a[0] and r[-1] == a[-1] and np.all(np.diff(r) > 0)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"frames_b": _frames(4)}, "frames_b"),
        ({"frames_a": _frames()[:, :5]}, "frames_a"),
        ({"frames_a": _frames(1), "frames_b": _frames(1)}, "frames_a"),
        ({"frames_a": _frames(61), "frames_b": _frames(61)}, "max_frames"),
        ({"fps": 0.0}, "fps"),
        ({"labels": ("only one",)}, "labels"),
        ({"cm_a": np.zeros((N - 1, 2))}, "cm_a"),
        ({"captions": ["a"]}, "captions"),
    ],
)
def test_bad_input_raises(kwargs, match):
    args = {"frames_a": _frames(), "frames_b": _frames(), "horse_end_x": 2.0} | kwargs
    with pytest.raises(ValueError, match=match):
        animation.vault_animation(**args)


def test_non_finite_frame_is_named():
    bad = _frames()
    bad[2, 3, 0] = np.nan
    with pytest.raises(ValueError, match="frame 2"):
        animation.vault_animation(bad, _frames(), horse_end_x=2.0)


def test_bad_uid_and_bad_resample_raise(anim, html):
    with pytest.raises(ValueError, match="uid"):
        animation.animation_html(anim, uid="1; alert(1)")
    with pytest.raises(ValueError, match="n"):
        simulation.resample(np.arange(3), 0)
    with pytest.raises(ValueError, match="sequence"):
        simulation.resample([], 2)


def test_resample_phases_keeps_each_phase_ends():
    out = simulation.resample_phases([np.arange(5), np.arange(10, 30)], [3, 4])
    assert out.tolist()[:3] == [0, 2, 4] and out[3] == 10 and out[-1] == 29
    with pytest.raises(ValueError, match="counts"):
        simulation.resample_phases([np.arange(5)], [2, 3])


def test_the_frame_image_says_what_it_shows_and_at_what_resolution(anim):
    # data-dpi is the resolution the frames are rendered at (savefig.dpi, or the figure's)
    html = animation.animation_html(anim, uid="alt", alt='two "vaults"')
    img = re.search(r'<img id="_anim_imgalt"[^>]*>', html).group(0)
    assert 'alt="two &quot;vaults&quot;"' in img
    frame = re.search(r"data:image/png;base64,([A-Za-z0-9+/=]+)", html).group(1)
    width = Image.open(io.BytesIO(base64.b64decode(frame))).size[0]
    dpi = float(re.search(r'data-dpi="([0-9.]+)"', img).group(1))
    assert width == pytest.approx(anim._fig.get_figwidth() * dpi, abs=1)
    with matplotlib.rc_context({"savefig.dpi": "figure"}):
        html = animation.animation_html(anim, uid="alt")
    assert 'data-dpi="30"' in html


def test_the_panels_keep_their_place_from_frame_to_frame():
    # the layout is settled once (with the longest caption) and frozen: drawing any frame
    # leaves every axes where the first frame had it, and the longest caption fits
    captions = ["contact"] * (N - 1) + ["postflight, landing in sight"]
    a = animation.vault_animation(
        _frames(), _frames(dx=0.3), horse_end_x=2.0, dpi=30, captions=captions
    )
    fig = a._fig
    canvas = FigureCanvasAgg(fig)  # the figure is closed: draw it on a canvas of its own
    places = []
    for k in range(N):
        a._func(k)
        canvas.draw()
        places.append(np.array([ax.get_position().bounds for ax in fig.axes]))
    for k, p in enumerate(places):
        assert np.array_equal(p, places[0]), f"frame {k} moved the panels"
    renderer = canvas.get_renderer()
    title = fig._suptitle.get_window_extent(renderer)
    top = max(ax.get_tightbbox(renderer).y1 for ax in fig.axes)
    assert title.y0 >= top - 1 and title.y1 <= fig.bbox.y1 + 1, "the caption overlaps a panel"
