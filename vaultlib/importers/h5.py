"""DeepLabCut's ``.h5`` tables (pandas HDFStore): ``analyze_videos``'s predictions and the
labelled frames of a project (``labeled-data/<video>/CollectedData_<scorer>.h5``).

The file holds one pandas DataFrame (key ``df_with_missing``) whose columns are a MultiIndex
``scorer / bodyparts / coords`` (single animal) or ``scorer / individuals / bodyparts /
coords`` (multi-animal). Predictions: ``coords`` ``x``, ``y``, ``likelihood``, one row a frame,
the index the frame number from 0. Labelled frames: ``coords`` ``x``, ``y`` only, one row an
extracted image, the index its path ``labeled-data/<video>/img<frame>.png`` (one level, or three
from DeepLabCut 2.2 on), as in the CSV beside it (:mod:`~vaultlib.importers.deeplabcut`): every
label a certain point, an unlabelled body part a gap, the rows put in frame order. Coordinates
are pixels, y down. Reading needs PyTables (the
``formats`` extra: ``pip install vaultlib[formats]``).

The table's declared shape is read first, from the HDF5 metadata alone (a compressed file of a
few MB can declare millions of rows): its rows, columns and values are checked against
:data:`~vaultlib.film.limits.MAX_FRAMES`, :data:`~vaultlib.film.limits.MAX_COLUMNS` and
:data:`~vaultlib.film.limits.MAX_VALUES`, and its value blocks must be numbers (never pickled
Python objects, which reading would unpickle), before pandas reads any data.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vaultlib.film import limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.deeplabcut import _dlc_frames, _frame_order, _labelled
from vaultlib.importers.formats import DLC_PCUTOFF, Tracks

__all__ = ["read_deeplabcut_h5", "H5_SIGNATURE"]

H5_SIGNATURE = b"\x89HDF\r\n\x1a\n"


def _frame(path: Path, key: str | None):
    import pandas as pd

    try:
        import tables  # pandas.read_hdf needs it; the declared shape is read with it
    except ImportError:
        raise ImportError(
            f"{path}: reading DeepLabCut's .h5 needs PyTables: pip install 'vaultlib[formats]' "
            "(or export CSV with DeepLabCut's save_as_csv=True)"
        ) from None
    try:
        with pd.HDFStore(path, mode="r") as store:
            keys = store.keys()
            if key is None:
                if len(keys) != 1:
                    raise TrialFormatError(
                        f"{path}: the file holds {len(keys)} tables {keys}; DeepLabCut writes one "
                        "(df_with_missing)"
                    )
                key = keys[0]
            elif "/" + key.strip("/") not in keys:
                raise TrialFormatError(
                    f"{path}: no table {key!r} in the file; it holds {keys}: give key= one of them"
                )
            _check_declared(tables, store.get_node(key), path, key)
            return store[key]
    except TrialFormatError:
        raise
    except Exception as err:  # HDF5ExtError, NoSuchNodeError...: any failure is the file's
        first = str(err).strip().splitlines()[-1] if str(err).strip() else type(err).__name__
        raise TrialFormatError(
            f"{path}: not a pandas HDF5 table ({first[: limits.MAX_TEXT_CHARS]}); give the .h5 "
            "DeepLabCut's analyze_videos wrote, or its CSV (save_as_csv=True)"
        ) from None


def _check_declared(tables, node, path: Path, key: str) -> None:
    """Refuse a table whose declared rows, columns or values exceed the limits, or whose values
    are not numbers, from the HDF5 metadata alone (no data read); ``tables`` is PyTables."""
    if node is None:
        raise TrialFormatError(f"{path}: no table {key!r} in the file")
    leaves = [node] if isinstance(node, tables.Leaf) else list(node._f_walknodes("Leaf"))
    total = declared = most = 0
    for leaf in leaves:
        where = f"{path}: table {key!r} ({leaf._v_pathname})"
        if isinstance(leaf, tables.VLArray):
            raise TrialFormatError(
                f"{where} holds Python objects (pickled), not numbers; DeepLabCut writes numbers "
                "only: give its analyze_videos output, or its CSV"
            )
        if isinstance(leaf, tables.Table):
            rows = int(leaf.nrows)
            kinds = {n: (int(np.prod(d.shape)), d.base) for n, d in leaf.coldtypes.items()}
        else:
            rows = int(leaf.shape[0]) if leaf.shape else 1
            kinds = {leaf.name: (int(np.prod(leaf.shape[1:])), leaf.atom.dtype)}
        width = sum(n for n, _ in kinds.values())
        for name, (_, dtype) in kinds.items():
            if "values" in name and dtype.kind not in "fiub":
                raise TrialFormatError(
                    f"{where}: the values {name!r} are {dtype} ({dtype.kind!r}), not numbers; "
                    "DeepLabCut writes x, y and likelihood as floats"
                )
        if rows > limits.MAX_FRAMES:
            raise TrialFormatError(
                f"{where} declares {rows} rows (frames), more than the {limits.MAX_FRAMES} a "
                "reader accepts (vaultlib.film.limits.MAX_FRAMES); analyse the vault's part of "
                "the video only, or is it the right file?"
            )
        if width > limits.MAX_COLUMNS:
            raise TrialFormatError(
                f"{where} declares {width} values a row, more than the {limits.MAX_COLUMNS} "
                "columns a reader accepts (vaultlib.film.limits.MAX_COLUMNS); is it the right "
                "file?"
            )
        total += rows * width
        declared += int(leaf.size_in_memory)
        most = max(most, rows)
    if total > limits.MAX_VALUES:
        raise TrialFormatError(
            f"{path}: table {key!r} declares {total} values, more than the {limits.MAX_VALUES} "
            "a reader accepts (vaultlib.film.limits.MAX_VALUES); analyse the vault's part of the "
            "video only, or is it the right file?"
        )
    size = path.stat().st_size
    if declared > limits.MAX_INFLATION * max(size, 2**20):
        raise TrialFormatError(
            f"{path}: table {key!r} declares {declared} bytes of values ({most} rows), "
            f"{declared / max(size, 1):.0f} times the file's {size} bytes (at most "
            f"{limits.MAX_INFLATION} times, or {limits.MAX_INFLATION} MiB for a file under 1 MiB:"
            " vaultlib.film.limits.MAX_INFLATION); its rows are not in the file: analyse the "
            "video again, or save the table uncompressed"
        )


def read_deeplabcut_h5(path, *, likelihood: float = DLC_PCUTOFF, key: str | None = None) -> Tracks:
    """DeepLabCut ``.h5``, predicted or labelled; predicted points whose likelihood is below
    ``likelihood`` become gaps, labelled points are certain (an unlabelled one is a gap).

    Body parts are named ``bodypart`` (single animal) or ``individual/bodypart``
    (multi-animal with several individuals), as the CSV reader names them.
    """
    if not 0.0 <= likelihood <= 1.0:
        raise ValueError(f"likelihood must be in [0, 1], got {likelihood!r}")
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"export file not found: {path}")
    source = str(path)
    df = _frame(path, key)
    levels = list(df.columns.names)
    if levels not in (["scorer", "bodyparts", "coords"],
                      ["scorer", "individuals", "bodyparts", "coords"]):  # fmt: skip
        raise TrialFormatError(
            f"{source}: column levels {levels}; DeepLabCut writes scorer, (individuals,) "
            "bodyparts, coords"
        )
    if len(df) == 0:
        raise TrialFormatError(f"{source}: the table has no rows")
    multi = "individuals" in levels and df.columns.get_level_values("individuals").nunique() > 1
    names: list[str] = []
    cols: dict[str, dict[str, object]] = {}
    for col in df.columns:
        part = col[levels.index("bodyparts")]
        name = f"{col[levels.index('individuals')]}/{part}" if multi else str(part)
        if name not in cols:
            names.append(name)
            cols[name] = {}
        coord = col[-1]
        if coord in cols[name]:
            raise TrialFormatError(f"{source}: body part {name!r} has two {coord!r} columns")
        cols[name][coord] = col
    labelled = _labelled(cols, names, source=source, what="table")
    frames = _frames(df.index, labelled, source)
    xy = np.empty((len(df), len(names), 2))
    low: dict[str, list[int]] = {}
    for p, name in enumerate(names):
        keys = ("x", "y") if labelled else ("x", "y", "likelihood")
        try:
            values = {k: df[cols[name][k]].to_numpy(dtype=float) for k in keys}
        except (ValueError, TypeError):
            raise TrialFormatError(
                f"{source}: body part {name!r}: its {', '.join(keys)} are not all numbers; give "
                "the table DeepLabCut wrote"
            ) from None
        keep = values["likelihood"] >= likelihood if not labelled else np.ones(len(df), bool)
        xy[:, p, 0] = np.where(keep, values["x"], np.nan)  # an unlabelled part is NaN: a gap
        xy[:, p, 1] = np.where(keep, values["y"], np.nan)
        if (~keep).any():
            low[name] = frames[~keep].tolist()
    if labelled:  # the images in the order they were labelled: put in frame order
        order, twice = _frame_order(frames)
        if twice is not None:
            a, b = twice
            raise TrialFormatError(
                f"{source}: rows {a + 1} and {b + 1} of the table both label frame {frames[a]}; "
                "keep one"
            )
        frames, xy = frames[order], xy[order]
    return Tracks(tuple(names), xy, frames, None, "pixel", True, "deeplabcut-h5", source, low)


def _frames(index, labelled: bool, source: str) -> np.ndarray:
    """Frame numbers of the rows: the index itself (predictions), or the frame of each labelled
    image, ``labeled-data/<video>/img<frame>.png`` in one level or three (DeepLabCut 2.2 on)."""
    values = np.asarray(index)
    if not labelled:
        if not np.issubdtype(values.dtype, np.integer):
            first = limits.quote(str(values[:3]), 60)
            raise TrialFormatError(f"{source}: the index must be frame numbers, got {first}")
        return values.astype(np.int64)
    if np.issubdtype(values.dtype, np.integer):  # labels of frames given by number
        return values.astype(np.int64)
    cells = [[str(c) for c in i[1:]] if isinstance(i, tuple) else [str(i)] for i in index]
    return _dlc_frames(cells, source=source, first_line=1)
