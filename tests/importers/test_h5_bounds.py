"""Malformed or oversized DeepLabCut .h5 files: refused from the HDF5 metadata, before pandas
reads any data, with a TrialFormatError naming the file and the number (issue 29).

The huge tables are real: a table-format file extended with PyTables' ``truncate`` (the new
rows are unwritten chunks, so the file keeps its ~85 kB), and a fixed-format file whose arrays
are replaced by chunked, compressed ones of the declared shape, also never written."""

import re
import warnings

import numpy as np
import pytest
from exports import write_dlc_h5

from vaultlib.film import limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.h5 import read_deeplabcut_h5

tables = pytest.importorskip("tables")
PARTS = ("wrist", "elbow", "shoulder", "hip", "knee", "ankle")


def valid(path):
    return write_dlc_h5(path, np.ones((130, 6, 2)), PARTS)


def extended(path, rows):
    """A valid table-format file whose table declares ``rows`` rows, none of them written."""
    valid(path)
    with tables.open_file(path, "a") as h5:
        h5.root.df_with_missing.table.truncate(rows)
    return path


def fixed(path, rows, cols):
    """A fixed-format frame whose index and values declare ``rows`` x ``cols``, unwritten."""
    import pandas as pd

    pd.read_hdf(valid(path)).to_hdf(path, key="df_with_missing", format="fixed", mode="w")
    with tables.open_file(path, "a") as h5:
        group, zlib = h5.root.df_with_missing, tables.Filters(complevel=9, complib="zlib")
        for name, atom, shape, chunk in (("axis1", tables.Int64Atom(), (rows,), (65536,)),
                                         ("block0_values", tables.Float64Atom(), (rows, cols),
                                          (4096, min(cols, 18)))):  # fmt: skip
            node = getattr(group, name)
            attrs = {k: node._v_attrs[k] for k in node._v_attrs._f_list("user")}
            node._f_remove()
            new = h5.create_carray(group, name, atom, shape, chunkshape=chunk, filters=zlib)
            for k, v in attrs.items():
                new._v_attrs[k] = v
    return path


def refused(path, pattern):
    with pytest.raises(TrialFormatError) as err:
        read_deeplabcut_h5(path)
    text = str(err.value)
    assert text.startswith(f"{path}: "), text
    assert re.search(pattern, text), text
    return text


def test_huge_table_format_is_refused_by_its_declared_rows(tmp_path):
    path = extended(tmp_path / "huge.h5", 5_000_000)
    assert path.stat().st_size < 200_000  # the rows are declared, not written
    refused(path, rf"declares 5000000 rows \(frames\), more than the {limits.MAX_FRAMES}")


def test_huge_fixed_format_is_refused_by_its_declared_rows(tmp_path):
    path = fixed(tmp_path / "fixed.h5", 5_000_000, 18)
    assert path.stat().st_size < 200_000
    refused(path, rf"axis1\) declares 5000000 rows \(frames\), more than the {limits.MAX_FRAMES}")


def test_too_many_columns_and_values(tmp_path):
    refused(fixed(tmp_path / "wide.h5", 130, 5000),
            rf"declares 5000 values a row, more than the {limits.MAX_COLUMNS}")  # fmt: skip
    refused(fixed(tmp_path / "many.h5", 1_000_000, 100),
            rf"declares 10\d{{7}} values, more than the {limits.MAX_VALUES}")  # fmt: skip


def test_a_table_within_the_limits_but_not_in_the_file_is_refused(tmp_path):
    """1e6 rows (the most a reader accepts) declared in an 85 kB file: 152 MB to read."""
    path = extended(tmp_path / "sparse.h5", limits.MAX_FRAMES)
    refused(path, rf"declares 152000000 bytes of values \(1000000 rows\), \d+ times the file's "
                  rf"{path.stat().st_size} bytes")  # fmt: skip


def test_values_that_are_not_numbers(tmp_path):
    import pandas as pd

    df = pd.read_hdf(valid(tmp_path / "ok.h5"))
    df.astype(str).to_hdf(tmp_path / "text.h5", key="df_with_missing", format="table")
    refused(tmp_path / "text.h5", r"the values 'values_block_0' are \|S3 \('S'\), not numbers")
    mixed = df.astype(object)
    mixed.iloc[0, 0] = "x"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pandas: "PyTables will pickle object types"
        mixed.to_hdf(tmp_path / "objects.h5", key="df_with_missing", format="fixed")
    refused(tmp_path / "objects.h5", r"block0_values\) holds Python objects \(pickled\)")


def test_not_hdf5_and_no_table(tmp_path):
    (tmp_path / "csv.h5").write_text("scorer,DLC_resnet50\n" * 20)
    refused(tmp_path / "csv.h5", r"not a pandas HDF5 table \(.*\); give the \.h5")
    with tables.open_file(tmp_path / "plain.h5", "w") as h5:
        h5.create_array("/", "points", np.zeros((10, 3)))
    refused(tmp_path / "plain.h5", r"the file holds 0 tables \[\]")
    with pytest.raises(
        TrialFormatError,
        match=r"ok\.h5: no table 'points' in the file; it holds \['/df_with_missing'\]",
    ):
        read_deeplabcut_h5(valid(tmp_path / "ok.h5"), key="points")


def test_the_valid_file_still_reads(tmp_path):
    tracks = read_deeplabcut_h5(valid(tmp_path / "ok.h5"))
    assert tracks.names == PARTS and tracks.xy.shape == (130, 6, 2)
