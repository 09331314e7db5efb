"""The JSON half of a "vaultbook-trial/1" trial: reading the metadata and checking its keys.

:func:`read_meta` parses ``NAME.json`` strictly: UTF-8, one JSON object, no duplicate key, no
``NaN`` or ``Infinity``, no nesting deep enough to exhaust the parser, no file larger than
:data:`~vaultlib.film.limits.MAX_JSON_BYTES`. :func:`resolve` finds the data file it names,
which must be a plain file name in the same directory (nothing outside the trial's directory
is ever read). :func:`check_meta` checks every key that does not need the CSV: types, units,
scale, origin, direction, mass, lengths, events, horse and the optional ``skip_checks`` (the
plausibility checks a user overrides, :data:`vaultlib.film.plausibility.SKIP_CHECKS`). Each
failure is a :class:`~vaultlib.film.checks.TrialFormatError` naming the file and the key.
"""

from __future__ import annotations

import json
from pathlib import Path

from vaultlib.film import limits
from vaultlib.film.checks import (
    DIRECTIONS,
    EXTRA_KEYS,
    FORMAT,
    FROM_FILM,
    KEY_ORDER,
    OPTIONAL_KEYS,
    UNITS,
    TrialFileNotFoundError,
    TrialFormatError,
    check_positive_number,
    closest,
    is_number,
    short,
)
from vaultlib.film.plausibility import SKIP_CHECKS

__all__ = ["read_meta", "resolve", "check_meta", "data_file_name"]


class _DuplicateKey(Exception):
    def __init__(self, key: str):
        self.key = key


def _no_duplicates(pairs: list) -> dict:
    out = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKey(key)
        out[key] = value
    return out


def _no_constants(name: str):
    raise ValueError(f"{name} is not a JSON number")


def read_meta(json_path) -> dict:
    """The metadata object of a trial, parsed strictly (see the module docstring).

    Raises
    ------
    TrialFileNotFoundError
        If the file does not exist.
    TrialFormatError
        For anything else that is not one well-formed JSON object, naming the file and the
        line, column or key.
    """
    json_path = Path(json_path)
    raw = limits.read_bytes(json_path, limit=limits.MAX_JSON_BYTES, what="metadata file")
    text = limits.decode_text(raw, source=json_path, what="metadata file")
    if not text.strip():
        raise TrialFormatError(f"{json_path}: the metadata file is empty")
    try:
        meta = json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=_no_constants)
    except json.JSONDecodeError as err:
        raise TrialFormatError(
            f"{json_path}: not valid JSON at line {err.lineno}, column {err.colno}: {err.msg} "
            "(JSON allows no comments)"
        ) from None
    except _DuplicateKey as dup:
        raise TrialFormatError(
            f"{json_path}: key {short(dup.key)} appears twice in the same object; JSON readers "
            "differ on which one wins, so keep one"
        ) from None
    except RecursionError:
        raise TrialFormatError(
            f"{json_path}: the JSON is nested too deeply to read; the metadata nests only a few "
            "levels (see the data format page)"
        ) from None
    except ValueError as err:  # NaN/Infinity, or an integer of thousands of digits
        raise TrialFormatError(f"{json_path}: not valid metadata JSON: {err}") from None
    if not isinstance(meta, dict):
        raise TrialFormatError(
            f"{json_path}: the metadata must be a JSON object {{...}}, got a {type(meta).__name__}"
        )
    return meta


def data_file_name(meta: dict, json_path: Path) -> str:
    """The data file named by ``data_file`` (default ``NAME.csv``): a plain file name."""
    data_file = meta.get("data_file")
    if data_file is None:
        return f"{json_path.stem}.csv"
    if not isinstance(data_file, str) or not data_file.strip():
        raise TrialFormatError(
            f"{json_path}: 'data_file' must be the data file's name (a string), got "
            f"{short(data_file)}"
        )
    plain = Path(data_file).name == data_file and data_file not in (".", "..")
    if not plain or "\\" in data_file or "\0" in data_file or ":" in data_file:
        raise TrialFormatError(
            f"{json_path}: 'data_file' = {short(data_file)} must be a plain file name in the "
            "directory of the metadata file (no folder, no '..', no absolute path): keep "
            "NAME.csv beside NAME.json"
        )
    return data_file


def resolve(path) -> tuple[Path, Path, dict]:
    """(json path, csv path, raw metadata) for a .json path or a .csv with a .json beside it."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".csv", ".json"):
        if not path.exists():
            raise TrialFileNotFoundError(f"trial file not found: {path}")
        raise TrialFormatError(f"{path}: expected a .json metadata file or a .csv data file")
    if not path.is_file():
        raise TrialFileNotFoundError(f"trial file not found: {path}")
    json_path = path.with_suffix(".json") if suffix == ".csv" else path
    if not json_path.is_file():
        raise TrialFileNotFoundError(f"metadata file not found: {json_path} (needed for {path})")
    meta = read_meta(json_path)
    data_file = data_file_name(meta, json_path)
    csv_path = json_path.parent / data_file
    if suffix == ".csv" and csv_path.resolve() != path.resolve():
        raise TrialFormatError(
            f"{json_path}: 'data_file' = {data_file!r} does not name the file given, {path}"
        )
    if not csv_path.is_file():
        raise TrialFileNotFoundError(f"data file not found: {csv_path} (named by {json_path})")
    return json_path, csv_path, meta


def _check_types(meta: dict, source: str) -> None:
    for key in ("name", "description"):
        value = meta.get(key)
        if value is not None and not isinstance(value, str):
            raise TrialFormatError(f"{source}: {key!r} must be a string, got {short(value)}")
    name = meta.get("name")
    if name is not None and (not name.strip() or len(name) > 200 or not name.isprintable()):
        raise TrialFormatError(
            f"{source}: 'name' must be a short printable name (at most 200 characters), got "
            f"{short(name)}"
        )
    if name is not None and (name in (".", "..") or any(c in name for c in "/\\\0")):
        raise TrialFormatError(
            f"{source}: 'name' = {short(name)} must be a plain name (no '/' or '\\', not '.' "
            "or '..'): output files (export) are named after it, inside the output directory"
        )
    digest = meta.get("data_sha256")
    if digest is not None and not (
        isinstance(digest, str)
        and len(digest) == 64
        and all(c in "0123456789abcdef" for c in digest)
    ):
        raise TrialFormatError(
            f"{source}: 'data_sha256' must be the data file's SHA-256 (64 lower-case hex "
            f"digits, written by save_trial), got {short(digest)}; remove the key to skip the check"
        )
    for key in ("y_down", "synthetic", "truth"):
        if meta.get(key) is not None and not isinstance(meta[key], bool):
            raise TrialFormatError(
                f"{source}: {key!r} must be true or false, got {short(meta[key])}"
            )
    skip = meta.get("skip_checks")  # optional: the plausibility checks the user overrides
    if skip is not None:
        if not isinstance(skip, list) or not all(isinstance(v, str) for v in skip):
            raise TrialFormatError(
                f"{source}: 'skip_checks' must be a list of check names from {SKIP_CHECKS}, got "
                f"{short(skip)}"
            )
        for name in skip:
            if name not in SKIP_CHECKS:
                raise TrialFormatError(
                    f"{source}: 'skip_checks' names {short(name)}{closest(name, SKIP_CHECKS)}, "
                    f"not one of the checks that can be skipped, {SKIP_CHECKS}"
                )
    direction = meta.get("direction")
    if direction is not None and direction not in DIRECTIONS:
        hint = closest(str(direction), DIRECTIONS) if isinstance(direction, str) else ""
        raise TrialFormatError(
            f"{source}: 'direction' = {short(direction)}{hint}; expected one of {DIRECTIONS}"
        )


def check_meta(meta: dict, *, source: str) -> None:
    """Validate the metadata keys that do not need the CSV (raises TrialFormatError)."""
    fmt = meta.get("format")
    if fmt != FORMAT:
        raise TrialFormatError(
            f"{source}: unknown or missing format version 'format' = {short(fmt)}; this loader "
            f"reads {FORMAT!r}"
        )
    required = ("fps", "units", "subject_mass_kg", "segment_lengths_m", "events", "horse")
    for key in required:
        if meta.get(key) is None:
            hint = closest(key, [k for k in meta if k not in KEY_ORDER])
            raise TrialFormatError(f"{source}: required key {key!r} is missing or null{hint}")
    known = KEY_ORDER + EXTRA_KEYS + OPTIONAL_KEYS
    for key in meta:
        if key in known:
            continue
        # a key of one's own is kept; one close to a format key is a misspelling (optional keys
        # need a closer match: 'reconstruction' is not 'direction')
        hint = closest(key, KEY_ORDER + EXTRA_KEYS) or closest(key, OPTIONAL_KEYS, cutoff=0.8)
        if hint:
            raise TrialFormatError(f"{source}: unknown key {short(key)}{hint}")
    _check_types(meta, source)
    check_positive_number(meta["fps"], source=source, key="fps", unit="frames/s")
    units = meta["units"]
    if not isinstance(units, str) or units not in UNITS:
        raise TrialFormatError(
            f"{source}: 'units' = {short(units)}{closest(str(units), UNITS)}; "
            f"expected one of {tuple(UNITS)}"
        )
    scale = meta.get("scale_m_per_unit")
    if units == "pixel":
        if scale is None:
            raise TrialFormatError(
                f"{source}: 'units' is 'pixel' but 'scale_m_per_unit' (m per pixel) is missing; "
                "pixel coordinates cannot be converted to metres without a scale"
            )
        check_positive_number(scale, source=source, key="scale_m_per_unit", unit="m/pixel")
    elif scale is not None:
        raise TrialFormatError(
            f"{source}: 'scale_m_per_unit' = {short(scale)} is given, but 'units' is "
            f"{units!r}, whose scale is fixed; the scale is for 'pixel' only: set it to null, "
            "or set 'units' to 'pixel'"
        )
    origin = [0.0, 0.0] if meta.get("origin") is None else meta["origin"]
    if not isinstance(origin, list) or len(origin) != 2 or not all(map(is_number, origin)):
        raise TrialFormatError(
            f"{source}: 'origin' must be [x, y], two finite numbers, got {short(origin)}"
        )
    if meta.get("synthetic") and "SYNTHETIC RECONSTRUCTION" not in str(meta.get("description")):
        raise TrialFormatError(
            f"{source}: 'synthetic' is true, so 'description' must say SYNTHETIC RECONSTRUCTION"
        )
    check_positive_number(meta["subject_mass_kg"], source=source, key="subject_mass_kg", unit="kg")
    lengths = meta["segment_lengths_m"]
    if lengths != FROM_FILM:
        if not isinstance(lengths, list) or len(lengths) != 5:
            raise TrialFormatError(
                f"{source}: 'segment_lengths_m' must be five lengths (m) or {FROM_FILM!r}, got "
                f"{short(lengths)}"
            )
        for i, v in enumerate(lengths):
            check_positive_number(v, source=source, key=f"segment_lengths_m[{i}]", unit="m")
    horse = meta["horse"]
    if not isinstance(horse, dict):
        raise TrialFormatError(f"{source}: 'horse' must be {{'height_m': .., 'end_x_m': ..}}")
    for key in ("height_m", "end_x_m"):
        value = horse.get(key)
        if not is_number(value):
            raise TrialFormatError(
                f"{source}: 'horse.{key}' must be a number (m), got {short(value)}"
            )
