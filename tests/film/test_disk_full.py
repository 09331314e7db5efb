"""Writes that fail for real: a full disk and a writer killed at random points (issue 29, item 7).

``tests/test_cli_outputs.py`` stands a full disk in by making ``os.fsync`` raise ENOSPC; here
the disk is full for real: a 256 kB tmpfs mounted by the test (root only, skipped with the
reason otherwise), filled but for a few bytes. :func:`vaultlib.film.save_trial`, the export
writers of :mod:`vaultlib.importers.writers` (bare and through :mod:`vaultlib.film.output`, the
path the command line's ``export`` takes), :func:`vaultlib.film.output.write_text` and the
command line must raise a clean error (an ``OSError`` with ENOSPC naming the file, exit 1 with
``error:``), leave no partial target and no hidden temporary file, keep a previous file's
content, and work again once there is room.

Then a writer is killed (SIGKILL, a forked child: no clean-up runs) at seeded random moments
while it rewrites a trial or an output file in a loop: the trial left loads, whole, as one of
the versions written (never a JSON without its CSV, never a mixed pair), the output file holds
one version whole, and the next writer goes through and leaves no leftover.
"""

from __future__ import annotations

import contextlib
import errno
import io
import json
import os
import shutil
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from trial_files import make_trial

from vaultlib import cli, film
from vaultlib.film import output, probe
from vaultlib.importers import writers

DATA = film.data_dir()
SIZE = "256k"  # the small file system's size
SEED = 29


@pytest.fixture
def small_disk(tmp_path):
    """A 256 kB tmpfs mounted on ``tmp_path / "disk"`` (unmounted at teardown)."""
    if not hasattr(os, "geteuid") or os.geteuid() != 0:
        pytest.skip("mounting a small tmpfs needs root; the full disk is simulated in "
                    "tests/test_cli_outputs.py")  # fmt: skip
    disk = tmp_path / "disk"
    disk.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={SIZE}", "tmpfs", str(disk)],
                          capture_output=True, text=True, check=False)  # fmt: skip
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here (a container without CAP_SYS_ADMIN?): "
                    f"{done.stderr.strip()}")  # fmt: skip
    try:
        yield disk
    finally:
        if subprocess.run(["umount", str(disk)], check=False).returncode != 0:
            subprocess.run(["umount", "-l", str(disk)], check=False)


def fill(disk: Path, *, leave: int = 0) -> Path:
    """Fill ``disk`` but for about ``leave`` bytes (whole pages) with a file ``filler.bin``."""
    filler = disk / "filler.bin"
    with open(filler, "ab") as f:
        st = os.statvfs(disk)
        free = st.f_bavail * st.f_frsize
        with contextlib.suppress(OSError):
            f.write(b"\0" * max(free - leave, 0))
            f.flush()
    if leave == 0:  # the last pages too
        with contextlib.suppress(OSError), open(filler, "ab") as f:
            f.write(b"\0" * 2**16)
    return filler


def room(disk: Path) -> None:
    (disk / "filler.bin").unlink(missing_ok=True)


def listing(directory: Path) -> list[str]:
    """Every name in ``directory``, hidden ones too, the filler left out."""
    return sorted(p.name for p in directory.iterdir() if p.name != "filler.bin")


def snapshot(directory: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(directory.iterdir()) if p.name != "filler.bin"}


def pages_of_csv(trial, disk: Path) -> int:
    """Bytes of the whole pages ``trial``'s CSV takes on ``disk``: that much left free, the CSV
    is written and the JSON after it finds the disk full."""
    with tempfile.TemporaryDirectory() as where:
        size = film.save_trial(trial, where)[0].stat().st_size
    page = os.statvfs(disk).f_frsize
    return -(-size // page) * page


def is_enospc(err: BaseException) -> bool:
    return isinstance(err, OSError) and err.errno == errno.ENOSPC


# --- a full disk --------------------------------------------------------------------------


@pytest.mark.parametrize("leave", ["nothing", "the CSV"])
def test_save_trial_on_a_full_disk_raises_and_leaves_nothing(small_disk, leave):
    trial = make_trial()
    fill(small_disk, leave=0 if leave == "nothing" else pages_of_csv(trial, small_disk))
    out = small_disk / "trials"
    out.mkdir()
    with pytest.raises(OSError) as info:
        film.save_trial(trial, out)
    assert is_enospc(info.value), info.value
    assert listing(out) == [], "a partial trial or a hidden temporary file was left"
    room(small_disk)
    film.save_trial(trial, out)  # a rerun works, without overwrite
    assert listing(out) == ["trialx.csv", "trialx.json"]
    assert film.load_trial(out / "trialx.json").n_frames == trial.n_frames


@pytest.mark.parametrize("leave", ["nothing", "the CSV"])
def test_rewriting_a_trial_on_a_full_disk_keeps_the_old_one(small_disk, leave):
    out = small_disk / "trials"
    film.save_trial(make_trial(description="SYNTHETIC RECONSTRUCTION old"), out)
    before = snapshot(out)
    new = make_trial(description="SYNTHETIC RECONSTRUCTION new")
    fill(small_disk, leave=0 if leave == "nothing" else pages_of_csv(new, small_disk))
    with pytest.raises(OSError) as info:
        film.save_trial(new, out, overwrite=True)
    assert is_enospc(info.value), info.value
    assert snapshot(out) == before, "the old trial changed or a hidden file was left"
    assert film.load_trial(out / "trialx.json").meta["description"].endswith("old")
    room(small_disk)
    film.save_trial(new, out, overwrite=True)
    assert listing(out) == ["trialx.csv", "trialx.json"]
    assert film.load_trial(out / "trialx.json").meta["description"].endswith("new")


@pytest.fixture(scope="module")
def trial1():
    return film.load_trial(DATA / "trial1.json")


@pytest.mark.parametrize("to", writers.EXPORTS)
def test_an_export_through_the_output_path_on_a_full_disk_keeps_the_old_file(
    small_disk, trial1, to
):
    out = small_disk / "out"
    out.mkdir()
    target = out / f"trial1.{to}"
    target.write_text("the previous export\n")
    fill(small_disk, leave=4096)  # a page: any export of trial1 is longer
    with pytest.raises(OSError) as info:
        with output.replacing(target, force=True) as tmp:  # as `vaultbook export --force`
            writers.export_trial(trial1, tmp.parent, to=to)
    assert is_enospc(info.value) and str(target) in str(info.value), info.value
    assert "left as it was" in str(info.value)
    assert listing(out) == [target.name], "a hidden temporary file was left"
    assert target.read_text() == "the previous export\n"
    room(small_disk)
    with output.replacing(target, force=True) as tmp:
        writers.export_trial(trial1, tmp.parent, to=to)
    assert len(target.read_text().splitlines()) > trial1.n_frames


@pytest.mark.parametrize("to", writers.EXPORTS)
def test_a_bare_export_writer_on_a_full_disk_leaves_no_partial_file(small_disk, trial1, to):
    out = small_disk / "out"
    out.mkdir()
    fill(small_disk, leave=4096)
    with pytest.raises(OSError) as info:
        writers.export_trial(trial1, out, to=to)
    assert is_enospc(info.value) and str(out / f"trial1.{to}") in str(info.value), info.value
    assert listing(out) == [], f"left {listing(out)}"
    room(small_disk)
    writers.export_trial(trial1, out, to=to)  # a rerun works


@pytest.mark.parametrize("to", writers.EXPORTS)
def test_a_bare_export_writer_on_a_full_disk_keeps_the_previous_file(small_disk, trial1, to):
    out = small_disk / "out"
    out.mkdir()
    target = out / f"trial1.{to}"
    target.write_text("the previous export\n")
    fill(small_disk, leave=4096)
    with pytest.raises(OSError) as info:
        writers.export_trial(trial1, out, to=to, force=True)
    assert is_enospc(info.value) and "left as it was" in str(info.value), info.value
    assert listing(out) == [target.name] and target.read_text() == "the previous export\n"


def test_write_text_on_a_full_disk_keeps_the_previous_table(small_disk):
    table = small_disk / "squad.csv"
    table.write_text("the previous table\n")
    fill(small_disk, leave=0)
    with pytest.raises(OSError) as info:
        output.write_text(table, "x" * 100_000, force=True)
    assert is_enospc(info.value) and "was not written (left as it was" in str(info.value)
    assert listing(small_disk) == ["squad.csv"] and table.read_text() == "the previous table\n"


def run_cli(*args) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main([str(a) for a in args])
    return code, out.getvalue() + err.getvalue()


def test_the_command_line_export_on_a_full_disk(small_disk, tmp_path):
    trials = tmp_path / "trials"
    trials.mkdir()
    for ext in (".csv", ".json"):
        shutil.copy(DATA / f"trial1{ext}", trials / f"trial1{ext}")
    out = small_disk / "out"
    out.mkdir()
    fill(small_disk, leave=4096)
    code, text = run_cli("export", trials, "--to", "trc", "-o", out)
    assert code == 1 and "error: " in text and "No space left on device" in text, text
    assert "Traceback" not in text and "internal error" not in text, text
    assert listing(out) == [], "a half TRC or a temporary file was left"
    room(small_disk)
    code, text = run_cli("export", trials, "--to", "trc", "-o", out)  # a rerun, no --force
    assert code == 0, text
    assert listing(out) == ["trial1.trc"]


def test_the_command_line_import_on_a_full_disk_keeps_the_old_trial(small_disk, tmp_path):
    trial = film.load_trial(DATA / "trial1.json")
    export = writers.write_trc(trial, tmp_path / "trial1.trc")
    out = small_disk / "trials"
    film.save_trial(trial, out)
    before = snapshot(out)
    fill(small_disk, leave=0)
    events = ",".join(str(trial.meta["events"][k]) for k in ("hand_contact", "takeoff", "landing"))
    args = ["import", export, "--mass", "68.92", "--horse-end-x",
            str(trial.meta["horse"]["end_x_m"]), "--plane", "XY", "--events", events,
            "--name", "trial1", "-o", out, "--force"]  # fmt: skip
    code, text = run_cli(*args)
    assert code == 1 and "error: " in text and "No space left on device" in text, text
    assert "Traceback" not in text and "internal error" not in text, text
    assert f"{out / 'trial1.csv'} and trial1.json" in text, text
    assert "the old trial was kept" in text, text
    assert snapshot(out) == before, "the old trial changed or a hidden file was left"
    room(small_disk)
    code, again = run_cli(*args)  # a rerun works once there is room
    assert code == 0, again
    assert listing(out) == ["trial1.csv", "trial1.json"]


def test_the_import_message_on_a_full_disk_names_the_trial_and_says_it_was_kept(small_disk):
    out = small_disk / "trials"
    film.save_trial(make_trial(), out)
    fill(small_disk, leave=0)
    with pytest.raises(OSError) as info:
        film.save_trial(make_trial(description="SYNTHETIC RECONSTRUCTION new"), out,
                        overwrite=True)  # fmt: skip
    message = str(info.value)
    assert is_enospc(info.value), message
    assert str(out / "trialx.csv") in message and "trialx.json" in message, message
    assert "the old trial was kept" in message, message
    assert message.count("No space left on device") == 1, message


# --- a writer killed at random points -------------------------------------------------------

KILLS = 12  # SIGKILLs of a rewriting child at seeded random moments (and one late)


def versions() -> list[film.Trial]:
    return [make_trial(description=f"SYNTHETIC RECONSTRUCTION version {k}") for k in range(2)]


def _forked(loop) -> int:
    """The pid of a forked child running ``loop()`` until it is killed (never returning)."""
    pid = os.fork()
    if pid == 0:  # the child: no pytest clean-up, no atexit; killed from outside
        try:
            loop()
        finally:
            os._exit(0)
    return pid


def _kill_after(pid: int, delay: float) -> None:
    time.sleep(delay)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork (POSIX)")
def test_a_trial_rewriter_killed_at_random_points_leaves_one_whole_version(tmp_path):
    trials = versions()
    film.save_trial(trials[0], tmp_path)
    rng = np.random.default_rng(SEED)
    written = {json.loads((tmp_path / "trialx.json").read_text())["description"]}

    def rewrite():
        k = 1
        while True:
            film.save_trial(trials[k % 2], tmp_path, overwrite=True)
            k += 1

    # the last kill comes late: at least one rewrite has committed by then, on a slow machine too
    for delay in [*rng.uniform(0.0, 0.08, KILLS), 1.0]:
        _kill_after(_forked(rewrite), float(delay))
        got = film.load_trial(tmp_path / "trialx.json")  # never missing, never mixed
        want = trials[int(got.meta["description"].split()[-1])]
        np.testing.assert_allclose(got.joints, want.joints, atol=5e-7)
        written.add(got.meta["description"])
        visible = [n for n in os.listdir(tmp_path) if not n.startswith(".")]
        assert sorted(visible) == ["trialx.csv", "trialx.json"], visible
    film.save_trial(trials[0], tmp_path, overwrite=True)  # the next writer goes through
    left = os.listdir(tmp_path)  # a probe of the folder's writability included (tests below)
    assert sorted(left) == ["trialx.csv", "trialx.json"], "leftovers stay"
    assert len(written) == 2, "no kill came after a commit: the delays are too short"


PROBE = probe.PROBE_PREFIX  # check_output's named probe of a writable folder


def _interrupt_named_probes(m) -> None:
    """A writer "killed" (KeyboardInterrupt) between its named probe's creation and removal."""
    real = os.unlink

    def killed(path, *args, **kwargs):
        if Path(path).name.startswith(PROBE):
            raise KeyboardInterrupt  # stands for SIGKILL between the probe's create and unlink
        return real(path, *args, **kwargs)

    m.setattr(os, "unlink", killed)


@pytest.mark.skipif(not hasattr(os, "O_TMPFILE"), reason="needs O_TMPFILE (Linux)")
def test_the_writable_folder_probe_has_no_name_a_kill_could_leave(tmp_path, monkeypatch):
    film.save_trial(make_trial(), tmp_path)
    real = os.open

    def killed(path, flags, *args, **kwargs):
        fd = real(path, flags, *args, **kwargs)
        if flags & os.O_TMPFILE == os.O_TMPFILE:  # the probe is open: a kill here
            os.close(fd)
            raise KeyboardInterrupt
        return fd

    with monkeypatch.context() as m:
        m.setattr(os, "open", killed)
        with pytest.raises(KeyboardInterrupt):
            film.save_trial(make_trial(), tmp_path, overwrite=True)
    assert sorted(os.listdir(tmp_path)) == ["trialx.csv", "trialx.json"]


def test_a_writer_killed_in_its_named_probe_leaves_nothing_after_the_next(tmp_path,
                                                                          monkeypatch):  # fmt: skip
    """Where O_TMPFILE is missing (other systems, some file systems) the probe has a name."""
    monkeypatch.delattr(os, "O_TMPFILE", raising=False)
    film.save_trial(make_trial(), tmp_path)
    with monkeypatch.context() as m:
        _interrupt_named_probes(m)
        with pytest.raises(KeyboardInterrupt):
            film.save_trial(make_trial(), tmp_path, overwrite=True)
    assert [n for n in os.listdir(tmp_path) if n.startswith(PROBE)], "no probe was interrupted"
    film.save_trial(make_trial(), tmp_path, overwrite=True)  # the next writer
    assert sorted(os.listdir(tmp_path)) == ["trialx.csv", "trialx.json"]


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork (POSIX)")
def test_only_the_probes_of_writers_no_longer_running_are_removed(tmp_path):
    pid = os.fork()
    if pid == 0:
        os._exit(0)
    os.waitpid(pid, 0)  # a writer that has exited (its pid is free)
    dead, running = f"{PROBE}{pid}.abcd1234", f"{PROBE}{os.getppid()}.abcd1234"
    old, young, other = f"{PROBE}k2j3h4g5", f"{PROBE}z9y8x7w6", ".vaultbook-probe-notes.txt"
    for name in (dead, running, old, young, other):
        (tmp_path / name).touch()
    kept = f"{PROBE}{pid}.data"  # a probe's name, a dead writer, but not empty: not a probe
    (tmp_path / kept).write_text("someone's data\n")
    (tmp_path / "notes").mkdir()
    os.utime(tmp_path / old, (time.time() - 120,) * 2)  # an older version's probe, 2 min old
    output.check_output(tmp_path / "table.csv")
    assert sorted(os.listdir(tmp_path)) == sorted([running, young, other, kept, "notes"])


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork (POSIX)")
def test_an_output_writer_killed_at_random_points_leaves_one_whole_version(tmp_path):
    texts = ["".join(f"{k},{r},{r * r}\n" for r in range(20_000)) for k in range(2)]
    target = tmp_path / "table.csv"
    output.write_text(target, texts[0])
    rng = np.random.default_rng(SEED + 1)

    def rewrite():
        k = 1
        while True:
            output.write_text(target, texts[k % 2], force=True)
            k += 1

    seen = set()
    for delay in [*rng.uniform(0.0, 0.08, KILLS), 1.0]:  # the last one late, as above
        _kill_after(_forked(rewrite), float(delay))
        text = target.read_text()
        assert text in texts, f"a partial file of {len(text)} characters"
        seen.add(texts.index(text))
    assert seen == {0, 1}, "no kill came after a rename: the delays are too short"
    output.write_text(target, texts[0], force=True)
    assert target.read_text() == texts[0]
    left = [n for n in os.listdir(tmp_path) if n != "table.csv"]
    # a kill before the rename leaves its hidden temporary folder (nothing visible)
    assert all(n.startswith(".table.csv.") and n.endswith(".tmp") for n in left), left
