"""The one way every file is written: checked up front, whole or not at all, never through a link.

Every writer of vaultlib (:func:`vaultlib.film.save_trial`, the command line's ``import``,
``assess -o``, ``export``, ``optimize -o`` and ``--plot``) goes through this module:

* :func:`check_output` checks a target *before any work*: it refuses an input file or a file
  directly inside an input trial directory (always, even with ``force``), an existing file or
  link unless ``force``, a directory, a missing parent folder and a folder this process cannot
  write in, each with a message naming the file. The folder is probed by creating a file in
  it, as the write will (:func:`vaultlib.film.probe.probe_folder`: an unnamed ``O_TMPFILE``
  file, which a kill cannot leave behind, or a named probe the next writer removes if its
  writer was killed).
* :func:`replacing` writes through a fresh hidden temporary directory in the target's folder
  (the file keeps its own name, which some formats write into the file): the caller writes the
  file there, then it is flushed, ``os.fsync``-ed and renamed onto the target with
  ``os.replace`` (with ``force``) or ``os.link`` (without: a file that appeared meanwhile is
  never replaced). A symbolic link at the target is replaced, never followed. On any failure
  (a full disk, an interrupt) the temporary directory is removed and the target is as before.
* :func:`plain_name` refuses a name taken from a file's content (a trial's ``name``) that is not
  a plain file name: no folder, no ``..``, no absolute path.
* :class:`WriterLock` is the lock a writer of one trial holds (``fcntl.flock`` on a hidden
  ``.STEM.lock`` file), so that of two concurrent writers of one name exactly one writes.
"""

from __future__ import annotations

import contextlib
import errno
import os
import shutil
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path

from vaultlib.film.probe import probe_folder

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: an O_EXCL lock file only
    fcntl = None

__all__ = ["check_output", "replacing", "write_text", "plain_name", "fsync_directory",
           "not_written", "WriterLock"]  # fmt: skip


def plain_name(name: str, *, source: str, what: str = "'name'") -> str:
    """``name`` if it is a plain file name (no folder, ``..``, absolute path); else ValueError.

    Parameters
    ----------
    name : str
        The name, e.g. a trial's JSON ``name``, used to build an output file name.
    source : str, keyword-only
        The file the name comes from (named in the message).
    what : str, keyword-only
        What the name is (named in the message).
    """
    bad = (
        not isinstance(name, str)
        or not name.strip()
        or name in (".", "..")
        or Path(name).name != name
        or any(c in name for c in "/\\\0")
        or Path(name).is_absolute()
    )
    if bad:
        raise ValueError(
            f"{source}: {what} = {name!r} is not a plain file name (no folder, no '..', no "
            "absolute path); output files are named after it, inside the output directory only"
        )
    return name


def _same_place(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve()
    except OSError:
        return False


def check_output(
    path, *, force: bool = False, inputs: Iterable = (), create_parent: bool = False
) -> Path:
    """Check that ``path`` may be written, before any work; return it as a Path.

    Parameters
    ----------
    path : path-like
        The file to write.
    force : bool, keyword-only
        Replace an existing file (or symbolic link, which is replaced, not followed).
    inputs : iterable of path-like, keyword-only
        Files and trial directories being read: ``path`` may be none of the files, nor a file
        directly inside one of the directories, even with ``force``.
    create_parent : bool, keyword-only
        Create a missing parent folder (an output directory, ``-o DIR``) instead of refusing.

    Raises
    ------
    FileExistsError
        ``path`` is an input or inside an input trial directory, or exists (without ``force``).
    IsADirectoryError
        ``path`` is a directory.
    FileNotFoundError
        Its parent folder does not exist (and ``create_parent`` is False).
    NotADirectoryError
        Its parent is a file.
    PermissionError
        The parent folder cannot be written in (read-only, permissions).
    """
    path = Path(path)
    parent = path.parent
    for source in map(Path, inputs):
        inside = source.is_dir() and _same_place(parent, source)
        if inside or (source.is_file() and _same_place(path, source) and not path.is_symlink()):
            where = (
                f"inside the input trial directory {source}" if inside else "the file being read"
            )
            raise FileExistsError(
                f"{path} is {where}: writing it could destroy the input (refused even with "
                "--force); choose another output file or directory (-o) or name (--name)"
            )
    if path.is_dir() and not path.is_symlink():
        raise IsADirectoryError(f"{path} is a directory: nothing was written; name a file")
    if os.path.lexists(path) and not force:
        kind = "a symbolic link" if path.is_symlink() else "a file"
        raise FileExistsError(
            f"{path} exists ({kind}): nothing was written; pass overwrite=True to replace it "
            "(command line: --force), or choose another name or directory"
        )
    if parent.exists() and not parent.is_dir():
        raise NotADirectoryError(f"{parent} is a file, not a folder: cannot write {path}")
    if not parent.exists():
        if not create_parent:
            raise FileNotFoundError(
                f"the folder {parent} does not exist: cannot write {path}; create it first"
            )
        parent.mkdir(parents=True, exist_ok=True)
    try:
        probe_folder(parent)
    except OSError as err:
        raise PermissionError(
            err.errno or errno.EACCES,
            f"cannot write in the folder {parent} ({err.strerror or err}): {path} was not "
            "written; choose a writable place",
        ) from None
    return path


def fsync_directory(directory) -> None:
    """Make a rename in ``directory`` durable (``fsync`` of the folder, where supported)."""
    with contextlib.suppress(OSError):
        fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def _fsync_file(path: Path) -> None:
    with open(path, "rb+") as f:
        f.flush()
        os.fsync(f.fileno())


def place(tmp: Path, target: Path, *, force: bool) -> None:
    """Rename ``tmp`` onto ``target``: ``os.replace`` with ``force``, else a no-clobber link."""
    if force:
        os.replace(tmp, target)
        return
    try:
        os.link(tmp, target, follow_symlinks=False)  # atomic: fails if the target appeared
    except FileExistsError:
        raise FileExistsError(
            f"{target} appeared while it was being written (another process?): it was left as "
            "it is; pass --force to replace it"
        ) from None
    except OSError as err:  # a file system without hard links
        if err.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EMLINK):
            raise
        if os.path.lexists(target):
            raise FileExistsError(f"{target} appeared while it was being written") from None
        os.replace(tmp, target)
        return
    os.unlink(tmp)


def not_written(err: OSError, what: str) -> OSError:
    """An OSError of ``err``'s kind (errno) saying why and ``what`` was (not) written.

    ``err``'s own reason (``strerror``: "No space left on device") comes first; an error that
    is already one of these (a writer inside another's temporary folder) keeps its reason, not
    its inner file's name.
    """
    reason = getattr(err, "reason", None) or err.strerror or str(err)
    new = (
        OSError(f"{reason}: {what}")
        if err.errno is None
        else OSError(err.errno, f"{reason}: {what}")
    )
    new.reason = reason
    return new


@contextlib.contextmanager
def replacing(path, *, force: bool = False, inputs: Iterable = ()) -> Iterator[Path]:
    """Write ``path`` whole or not at all: yields the temporary path to write, then commits.

    The target is checked by :func:`check_output` first. The caller writes the yielded path
    (same file name, in a hidden temporary folder ``.NAME.*.tmp`` beside the target); on a
    normal exit it is fsync-ed and renamed onto ``path``; on an exception nothing is changed
    and the temporary folder is removed.

    Raises
    ------
    OSError
        If the write or the rename fails (e.g. ENOSPC): the message names the file and says it
        was left as it was; the errors of :func:`check_output`.
    """
    target = check_output(path, force=force, inputs=inputs)
    tmpdir = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent))
    try:
        tmp = tmpdir / target.name
        try:
            yield tmp
            if not tmp.is_file():
                raise FileNotFoundError(errno.ENOENT, f"nothing was written for {target}")
            _fsync_file(tmp)
            place(tmp, target, force=force)
        except FileExistsError:
            raise
        except OSError as err:
            raise not_written(err, f"{target} was not written (left as it was, no temporary "
                              "file left)") from err  # fmt: skip
        fsync_directory(target.parent)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)


def write_text(path, text: str, *, force: bool = False, inputs: Iterable = ()) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through :func:`replacing`; returns the path."""
    with replacing(path, force=force, inputs=inputs) as tmp:
        with open(tmp, "w", encoding="utf-8", newline="") as out:
            out.write(text)
    return Path(path)


class WriterLock:
    """The lock of one writer of trial ``STEM`` in ``directory`` (a context manager).

    ``fcntl.flock`` (exclusive, non-blocking) on ``.STEM.lock``: the lock dies with its process,
    so a killed writer leaves no stale lock; the file is removed when the lock is released.
    Where ``fcntl`` is missing the file is created with ``O_EXCL`` (a kill leaves it behind).

    Raises
    ------
    BlockingIOError
        (on entering) If another writer holds the lock: the message names the trial.
    """

    def __init__(self, directory, stem: str):
        self.path = Path(directory) / f".{stem}.lock"
        self.stem = stem
        self._fd: int | None = None

    def _busy(self) -> BlockingIOError:
        return BlockingIOError(
            errno.EAGAIN,
            f"another process is writing trial {self.stem!r} in {self.path.parent} (lock "
            f"{self.path.name}): nothing was written; try again when it has finished",
        )

    def __enter__(self) -> WriterLock:
        if fcntl is None:  # pragma: no cover
            try:
                self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
            except FileExistsError:
                raise self._busy() from None
            return self
        while True:
            try:  # O_NOFOLLOW: a link planted at the lock is refused, never followed out
                fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_NOFOLLOW, 0o644)
            except OSError as err:
                if err.errno != errno.ELOOP:
                    raise
                raise OSError(
                    errno.ELOOP,
                    f"{self.path}: the writer's lock file is a symbolic link; nothing was "
                    "written: remove the link and try again",
                ) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise self._busy() from None
            try:  # the file we locked may have been removed by the writer before us
                same = os.path.samestat(os.fstat(fd), os.stat(self.path))
            except FileNotFoundError:
                same = False
            if same:
                self._fd = fd
                return self
            os.close(fd)

    def __exit__(self, *exc) -> None:
        with contextlib.suppress(OSError):
            os.unlink(self.path)  # removed while held: the next writer makes its own
        if self._fd is not None:
            os.close(self._fd)  # releases the flock
            self._fd = None
