"""The probe of a folder's writability, which leaves nothing behind, even when killed.

:func:`probe_folder` creates a file in a folder and removes it, as a write will, before any
work (``os.access`` says yes to root on places it cannot write, e.g. some read-only mounts):

* where the system and the file system have them (Linux 3.11+: ext4, xfs, btrfs, tmpfs...), an
  unnamed ``O_TMPFILE`` file: it has no name in the folder, so a writer killed at any point
  leaves nothing;
* elsewhere a named probe ``.vaultbook-probe.PID.XXXXXXXX`` (``PID`` the writer's process id),
  removed at once. A writer killed between creating and removing it leaves it; the next probe
  in that folder (any writer of vaultlib) removes every probe whose process is not running,
  or is itself but not probing under that name now (:func:`remove_stale_probes`). A probe of
  another running process is left to it; a probe without a process id (older versions) is
  removed after a minute. Nothing else is ever removed.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
import threading
import time

__all__ = ["PROBE_PREFIX", "probe_folder", "remove_stale_probes"]

PROBE_PREFIX = ".vaultbook-probe."  # a named probe: PROBE_PREFIX + "PID." + random
_TMPFILE_UNSUPPORTED = (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL, errno.ENOTSUP)
_probing: set[str] = set()  # this process's named probes being created and removed now
_probing_lock = threading.Lock()


def probe_folder(folder) -> None:
    """Create a file in ``folder`` and remove it (OSError if that cannot be done).

    An unnamed ``O_TMPFILE`` file where the system and the file system have them: nothing is
    left whatever happens. Elsewhere a named probe, whose name holds this process's id; a kill
    between its creation and its removal leaves it, and the next writer in the folder removes
    it (:func:`remove_stale_probes`, run first by every probe, whichever kind it makes).
    """
    remove_stale_probes(folder)
    flag = getattr(os, "O_TMPFILE", None)
    if flag is not None:
        try:
            os.close(os.open(folder, flag | os.O_WRONLY, 0o600))
            return
        except OSError as err:
            if err.errno not in _TMPFILE_UNSUPPORTED:
                raise
    fd, probe = tempfile.mkstemp(prefix=f"{PROBE_PREFIX}{os.getpid()}.", dir=folder)
    name = os.path.basename(probe)
    with _probing_lock:
        _probing.add(name)
    try:
        os.close(fd)
        with contextlib.suppress(FileNotFoundError):  # removed by another writer: fine
            os.unlink(probe)
    finally:
        with _probing_lock:
            _probing.discard(name)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process (EPERM): alive
        return True
    return True


def remove_stale_probes(folder) -> None:
    """Remove the named probes in ``folder`` that no writer is creating or removing now.

    A probe ``.vaultbook-probe.PID.XXXXXXXX`` is stale when process PID is not running, or is
    this process and not probing under that name now (it was interrupted); a probe of another
    running process is left to it. A probe without a process id (older versions) is stale
    after a minute. Nothing but such empty probe files is ever removed.
    """
    try:
        with os.scandir(folder) as found:
            entries = [e for e in found if e.name.startswith(PROBE_PREFIX)]
    except OSError:
        return
    now = time.time()
    for entry in entries:
        pid, dot, _ = entry.name[len(PROBE_PREFIX) :].partition(".")
        with _probing_lock:
            if entry.name in _probing:
                continue
        with contextlib.suppress(OSError):
            info = entry.stat(follow_symlinks=False)
            if dot and pid.isdigit():
                stale = int(pid) == os.getpid() or not _alive(int(pid))
            else:
                stale = now - info.st_mtime > 60
            if stale and entry.is_file(follow_symlinks=False) and info.st_size == 0:
                os.unlink(entry.path)
