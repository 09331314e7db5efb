"""DeepLabCut's CSV files: predictions (``x, y, likelihood``) and labelled frames (``x, y``).

Header rows ``scorer``, (``individuals``,) ``bodyparts``, ``coords``, then one row a frame
(predictions, indexed by the frame number) or an extracted image (``CollectedData_*.csv``,
indexed by ``labeled-data/<video>/img<frame>.png``, in one cell, or in three from DeepLabCut
2.2 on, whose header rows then start with two empty cells). Pixels, y down.
"""

from __future__ import annotations

import csv
import io
import re
from pathlib import Path

import numpy as np

from vaultlib.film import limits
from vaultlib.film.checks import TrialFormatError
from vaultlib.importers.formats import DLC_PCUTOFF, Tracks, number, read_text

__all__ = ["read_deeplabcut"]


def _dlc_frames(index: list[list[str]], *, source: str, first_line: int) -> np.ndarray:
    """Frame numbers of DeepLabCut rows from their index cells.

    A predicted file's index is the frame number itself; a labelled file's (``CollectedData``)
    names the extracted image, ``labeled-data/<video>/img<frame>.png`` in one cell or in three
    (DeepLabCut 2.2 on): DeepLabCut writes each extracted frame as ``"img" + str(frame)`` padded
    with zeros, so the digits of the image's name are its frame number in the video.
    """
    last = [cells[-1].strip() if cells else "" for cells in index]
    if all(re.fullmatch(r"[0-9]+", i) for i in last):
        cap = limits.MAX_FRAME_NUMBER + 1
        return np.array([min(int(i), cap) if len(i) < 20 else cap for i in last], dtype=np.int64)
    videos = {"/".join(c.strip() for c in cells[:-1]) or str(Path(cells[-1]).parent)
              for cells in index}  # fmt: skip
    if len(videos) > 1:
        raise TrialFormatError(
            f"{source}: labelled frames of {len(videos)} videos ({', '.join(sorted(videos))}); "
            "keep the rows of the one video of the vault"
        )
    frames = []
    for r, name in enumerate(last):
        m = re.fullmatch(r"img0*([0-9]{1,18})\.(?:png|jpg|jpeg)", Path(name).name, re.I)
        if m is None:
            raise TrialFormatError(
                f"{source}: row {first_line + r}: {limits.quote(name, 60)} is neither a frame "
                "number nor an image DeepLabCut extracted (img<frame>.png)"
            )
        frames.append(min(int(m[1]), limits.MAX_FRAME_NUMBER + 1))
    return np.array(frames, dtype=np.int64)


_PREDICTED, _LABELLED = frozenset({"x", "y", "likelihood"}), frozenset({"x", "y"})


def _labelled(cols: dict, names: list[str], *, source: str, what: str) -> bool:
    """Whether the body parts' coordinates are labels (x, y) rather than predictions (x, y,
    likelihood); refuse anything else, or the two mixed in one ``what`` (file, table)."""
    kinds = {frozenset(cols[n]) for n in names}
    if not names or not kinds <= {_PREDICTED, _LABELLED}:
        bad = next((n for n in names if frozenset(cols[n]) not in (_PREDICTED, _LABELLED)), None)
        raise TrialFormatError(
            f"{source}: body part {bad!r} has coords {sorted(cols[bad]) if bad else []}: "
            "DeepLabCut writes x, y and likelihood (predictions) or x and y (labelled frames, "
            "CollectedData_*)"
        )
    if len(kinds) > 1:
        raise TrialFormatError(
            f"{source}: some body parts have a likelihood and others not: predictions and "
            f"labels mixed in one {what}"
        )
    return kinds == {_LABELLED}


def _frame_order(frames: np.ndarray) -> tuple[np.ndarray, tuple[int, int] | None]:
    """The rows of labelled images in frame order, and the first two rows of one frame (or
    None): DeepLabCut lists the extracted images in the order they were labelled."""
    order = np.argsort(frames, kind="stable")
    twice = np.flatnonzero(np.diff(frames[order]) == 0)
    if not twice.size:
        return order, None
    a, b = sorted(int(k) for k in order[twice[0] : twice[0] + 2])
    return order, (a, b)


def read_deeplabcut(path, *, likelihood: float = DLC_PCUTOFF) -> Tracks:
    """DeepLabCut CSV, predicted or labelled.

    Predicted (``x, y, likelihood`` per body part): points whose likelihood is below
    ``likelihood`` become gaps. Labelled (``CollectedData_*.csv``, ``x, y`` per body part, one
    row an extracted frame): every label is a certain point, and a frame without a label (or a
    body part left unlabelled) is a gap; the rows are put in the order of their frames (the
    images are labelled in any order), and two rows of one frame are refused.
    """
    if not 0.0 <= likelihood <= 1.0:
        raise ValueError(f"likelihood must be in [0, 1], got {likelihood!r}")
    text, source = read_text(path)
    rows = list(csv.reader(io.StringIO(text)))
    rows = [r for r in rows if any(c.strip() for c in r)]
    labels = [r[0].strip().lower() for r in rows[:4]]
    if labels[:1] != ["scorer"] or "coords" not in labels or "bodyparts" not in labels:
        raise TrialFormatError(f"{source}: expected header rows scorer, bodyparts, coords")
    n_head = labels.index("coords") + 1
    if labels.index("bodyparts") > n_head - 1:
        raise TrialFormatError(f"{source}: the 'bodyparts' row must come before 'coords'")
    width = len(rows[0])
    for r in range(n_head):
        if len(rows[r]) != width:
            raise TrialFormatError(
                f"{source}: header row {r + 1} ({labels[r]!r}) has {len(rows[r])} cells, the "
                f"'scorer' row {width}: the header rows must be as wide as each other"
            )
    parts = rows[labels.index("bodyparts")]
    individuals = rows[labels.index("individuals")] if "individuals" in labels else None
    coords = [c.strip() for c in rows[n_head - 1]]
    # the index columns: the label, then (DeepLabCut 2.2 on) the empty cells above the image's
    # folder and name
    n_index = next((k for k in range(1, len(coords)) if coords[k]), len(coords))
    cols: dict[str, dict[str, int]] = {}
    names: list[str] = []
    multi = individuals is not None and len({c for c in individuals[n_index:]}) > 1
    for k in range(n_index, len(coords)):
        name = parts[k].strip()
        if multi:
            name = f"{individuals[k].strip()}/{name}"
        if name not in cols:
            names.append(name)
            cols[name] = {}
        cols[name][coords[k]] = k
    labelled = _labelled(cols, names, source=source, what="file")
    data = rows[n_head:]
    if not data:
        raise TrialFormatError(f"{source}: header rows and no data rows")
    limits.check_row_count(len(data), source=source)
    short = next((r for r, row in enumerate(data) if len(row) != len(coords)), None)
    if short is not None:  # before the index cells are read: a cut row has none of them
        raise TrialFormatError(
            f"{source}: data row {short + n_head + 1} has {len(data[short])} cells, not "
            f"{len(coords)}"
        )
    frames = _dlc_frames([r[:n_index][1:] if n_index > 1 else r[:1] for r in data],
                         source=source, first_line=n_head + 1)  # fmt: skip
    xy = np.empty((len(data), len(names), 2))
    low: dict[str, list[int]] = {}
    keys = ("x", "y") if labelled else ("x", "y", "likelihood")
    for r, row in enumerate(data):
        line = r + n_head + 1
        for p, name in enumerate(names):
            c = cols[name]
            values = [number(row[c[k]], source=source, where=f"row {line}, {name} {k}")
                      for k in keys]  # fmt: skip
            x, y = values[:2]
            if not labelled and not values[2] >= likelihood:
                x = y = np.nan
                low.setdefault(name, []).append(int(frames[r]))
            xy[r, p] = x, y
    if labelled:  # a set of extracted images, in the order they were labelled: by frame
        order, twice = _frame_order(frames)
        if twice is not None:
            a, b = twice
            raise TrialFormatError(
                f"{source}: rows {a + n_head + 1} and {b + n_head + 1} both label frame "
                f"{frames[a]}; keep one"
            )
        frames, xy = frames[order], xy[order]
    return Tracks(tuple(names), xy, frames, None, "pixel", True, "deeplabcut", source, low)
