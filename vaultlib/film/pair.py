"""A trial's JSON and CSV read as one unit, even while a writer replaces the trial.

:func:`vaultlib.film.save_trial` records the SHA-256 of the CSV's bytes in the JSON
(``data_sha256``) and, while it replaces a trial, keeps the old CSV reachable under a hidden
content-addressed name beside it (:func:`pin_path`, a hard link): it renames the new CSV into
place, then the new JSON (the commit point), then removes the pinned old CSV. :func:`read_pair`
reads the JSON, then the CSV it names, and checks the hash: a CSV that does not match is
replaced by the pinned copy of the version the JSON names, or the pair is read again (a bounded
number of times). So a reader gets one version's JSON with the same version's CSV, never a mix
and never a spurious "not found"; a writer killed at any point leaves the old trial or the new.

A trial without ``data_sha256`` (written before it existed, or by hand) is read as before. A
CSV edited by hand after it was saved (a hash that stays wrong, with no pinned copy) is read as
it is: the hash guards against a concurrent rewrite, not against the user.
"""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

from vaultlib.film import limits
from vaultlib.film.checks import TrialFileNotFoundError, TrialFormatError
from vaultlib.film.meta import resolve

__all__ = ["HASH_KEY", "sha256", "pin_path", "read_pair"]

HASH_KEY = "data_sha256"  # the JSON key holding the SHA-256 (hex) of the CSV's bytes
ATTEMPTS = 50  # times a pair that changed underneath is read again (about 1 s in all)


def sha256(raw: bytes) -> str:
    """The SHA-256 of ``raw``, 64 hexadecimal digits."""
    return hashlib.sha256(raw).hexdigest()


def pin_path(csv_path, digest: str) -> Path:
    """Where a writer keeps the CSV of hash ``digest`` while it replaces ``csv_path``."""
    csv_path = Path(csv_path)
    return csv_path.with_name(f".{csv_path.name}.{digest[:16]}.pin")


def _pinned(csv_path: Path, digest: str) -> bytes | None:
    # the writer removes its pin once the new JSON is in place, possibly between this
    # reader's look and its read (then an error of the read, not a "not found"): no pin, and
    # read_pair reads the pair again
    try:
        raw = limits.read_bytes(pin_path(csv_path, digest), what="data file")
    except (TrialFileNotFoundError, TrialFormatError):
        return None
    return raw if sha256(raw) == digest else None


def read_pair(path) -> tuple[Path, Path, dict, bytes]:
    """(json path, csv path, metadata, the CSV's bytes) of one version of a trial.

    Parameters
    ----------
    path : path-like
        The trial's ``.json``, or its ``.csv`` with the ``.json`` beside it.

    Raises
    ------
    TrialFileNotFoundError, TrialFormatError
        As :func:`vaultlib.film.meta.resolve` and :func:`vaultlib.film.limits.read_bytes`.
    """
    previous = None
    for attempt in range(ATTEMPTS):
        json_path, csv_path, meta = resolve(path)
        raw = limits.read_bytes(csv_path, what="data file")
        digest = meta.get(HASH_KEY)
        if not isinstance(digest, str):
            return json_path, csv_path, meta, raw  # a trial without the hash: read as before
        actual = sha256(raw)
        if actual == digest:
            return json_path, csv_path, meta, raw
        old = _pinned(csv_path, digest)
        if old is not None:  # a writer is replacing it (or was killed): the version named
            return json_path, csv_path, meta, old
        if previous == (meta, actual):  # unchanged on a second read: edited by hand
            return json_path, csv_path, meta, raw
        previous = (meta, actual)
        time.sleep(min(0.001 * 2**attempt, 0.05))
    raise TrialFormatError(
        f"{csv_path}: its bytes do not match 'data_sha256' of {json_path} and kept changing "
        f"over {ATTEMPTS} reads (a trial rewritten without pause?); read it again later"
    )
