"""Tool exports written in each tool's layout, shared by the importer and command-line tests."""

import numpy as np

FRENCH = ("Poignet", "Coude", "Épaule", "Hanche", "Genou", "Cheville")
ENGLISH = ("Wrist", "Elbow", "Shoulder", "Hip", "Knee", "Ankle")


def cell(v, decimal):
    return "" if np.isnan(v) else f"{v:.6f}".replace(".", decimal)


def write_kinovea(path, t, xy, names, *, sep=",", decimal=",", obj="Gymnaste"):
    """Kinovea's CSV export: every field quoted, empty (unquoted) cells for missing points."""
    head = ['"Time"'] + [f'"{obj}/{n}/{a}"' for n in names for a in "XY"]
    lines = [sep.join(head)]
    for ti, row in zip(t, xy.reshape(len(t), -1), strict=True):
        cells = [f'"{cell(ti, decimal)}"'] + [
            "" if np.isnan(v) else f'"{cell(v, decimal)}"' for v in row
        ]
        lines.append(sep.join(cells))
    path.write_text("\r\n".join(lines) + "\r\n", encoding="utf-8")
    return path


def trc_header(name, names, *, rate: str, frames, markers=None, units="mm", first_frame=1):
    """The five header lines of an OpenSim TRC file and the blank line after them.

    ``rate`` is written as given (a string); ``frames`` and ``markers`` (default the names)
    are the counts the header declares, whatever the rows hold."""
    markers = len(names) if markers is None else markers
    return [
        f"PathFileType\t4\t(X/Y/Z)\t{name}",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
        "\tOrigNumFrames",
        f"{rate}\t{rate}\t{frames}\t{markers}\t{units}\t{rate}\t{first_frame}\t{frames}",
        "Frame#\tTime\t" + "\t".join(f"{m}\t\t" for m in names),
        "\t\t" + "\t".join(f"X{k + 1}\tY{k + 1}\tZ{k + 1}" for k in range(len(names))),
        "",
    ]


def write_trc(path, t, xyz, names, *, units="mm", first_frame=1, missing=()):
    """An OpenSim TRC file (tabs, 5 header lines); ``missing``: (row, marker) left empty."""
    n, p = len(t), len(names)
    rate = 1.0 / float(np.median(np.diff(t)))
    lines = trc_header(path.name, names, rate=f"{rate:.2f}", frames=n, units=units,
                       first_frame=first_frame)  # fmt: skip
    for r in range(n):
        cells = [str(first_frame + r), f"{t[r]:.5f}"]
        for k in range(p):
            if (r, k) in missing:
                cells += ["", "", ""]
            else:
                cells += [f"{v:.5f}" for v in xyz[r, k]]
        lines.append("\t".join(cells))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def kinovea_xml(tracks, *, unit="cm", key_images=(("Contact", "0:00:00:20"),)):
    """Kinovea 0.8's "Export to spreadsheet" workbook (SpreadsheetML 2003) as text.

    ``tracks``: (name, rows) with rows of (timecode text, x, y) — the layout of Kinovea's
    kva2msxml style sheet as far as known here: a title, the key images, then one block a track
    (its name, the units, a ``T X Y`` header, one row a frame), an empty row between blocks.
    """

    def row(*cells):
        out = []
        for c in cells:
            kind = "Number" if isinstance(c, float) else "String"
            out.append(f'<Cell><Data ss:Type="{kind}">{c}</Data></Cell>')
        return "<Row>" + "".join(out) + "</Row>"

    body = [row("Kinovea Spreadsheet Export"), "<Row/>", row("Key Images")]
    body += [row(title, tc) for title, tc in key_images]
    body.append("<Row/>")
    for name, rows in tracks:
        body += [row(name), row(f"Coords (x,y:{unit}; t:time)"), row("T", "X", "Y")]
        body += [row(tc, float(x), float(y)) for tc, x, y in rows]
        body.append("<Row/>")
    return (
        '<?xml version="1.0" encoding="utf-8"?>\n'
        '<?mso-application progid="Excel.Sheet"?>\n'
        '<Workbook xmlns="urn:schemas-microsoft-com:office:spreadsheet"\n'
        ' xmlns:o="urn:schemas-microsoft-com:office:office"\n'
        ' xmlns:x="urn:schemas-microsoft-com:office:excel"\n'
        ' xmlns:ss="urn:schemas-microsoft-com:office:spreadsheet">\n'
        '<Worksheet ss:Name="Kinovea">\n<Table>\n' + "\n".join(body) + "\n</Table>\n</Worksheet>\n"
        "</Workbook>\n"
    )


def timecode(seconds):
    """Kinovea's timecode h:mm:ss:cc (hundredths, truncated as Kinovea shows them)."""
    cs = int(np.floor(seconds * 100 + 1e-9))
    s, cc = divmod(cs, 100)
    m, s = divmod(s, 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}:{cc:02d}"


def write_dlc_h5(path, xy, parts, *, likelihood=None, individuals=None, scorer="DLC_resnet50"):
    """DeepLabCut's .h5 (key df_with_missing, MultiIndex columns), as analyze_videos writes it."""
    import pandas as pd

    n = xy.shape[0]
    lk = np.ones(xy.shape[:2]) if likelihood is None else likelihood
    cols, data = [], []
    for k, part in enumerate(parts):
        for c, values in (("x", xy[:, k, 0]), ("y", xy[:, k, 1]), ("likelihood", lk[:, k])):
            ind = () if individuals is None else (individuals[k],)
            cols.append((scorer, *ind, part, c))
            data.append(values)
    names = ["scorer", "bodyparts", "coords"]
    if individuals is not None:
        names.insert(1, "individuals")
    columns = pd.MultiIndex.from_tuples(cols, names=names)
    df = pd.DataFrame(np.column_stack(data), columns=columns, index=np.arange(n))
    df.to_hdf(path, key="df_with_missing", format="table", mode="w")
    return path


def write_c3d(path, xyz, labels, *, rate=100.0, units="mm", hidden=()):
    """A C3D file (c3d package's Writer); ``hidden``: (frame row, point) with residual -1."""
    import warnings

    import c3d

    writer = c3d.Writer(point_rate=rate, point_units=f"{units:<4}")
    frames = []
    for r in range(xyz.shape[0]):
        pts = np.zeros((len(labels), 5), dtype=np.float32)
        pts[:, :3] = xyz[r]
        for rr, k in hidden:
            if rr == r:
                pts[k, 3] = -1.0
        frames.append((pts, np.zeros((0, 0), dtype=np.float32)))
    writer.add_frames(frames)
    writer.set_point_labels(labels)
    with open(path, "wb") as f, warnings.catch_warnings():
        warnings.filterwarnings("ignore", "No analog data", UserWarning)  # none is written
        writer.write(f)
    return path


def write_kinovea_text(path, t, xy, names):
    """Kinovea 0.8's text export: one block a track, timecodes h:mm:ss:cc, decimal commas."""
    lines = ["#Kinovea Trajectory data export", "#T X Y", ""]
    for k, name in enumerate(names):
        lines.append(f"# {name}")
        for ti, (x, y) in zip(t, xy[:, k], strict=True):
            cs = int(round(ti * 100))
            lines.append(f"0:00:{cs // 100:02d}:{cs % 100:02d} {x:.4f} {y:.4f}".replace(".", ","))
        lines.append("")
    path.write_text("\n".join(lines), encoding="latin-1")
    return path


def write_tracker(path, t, xy, names):
    """Tracker's data export: ``#multi:``, the track names row, ``t x y ...``, tab-separated."""
    rows = ["#multi:", "\t" + "\t\t".join(names) + "\t", "t" + "\tx\ty" * len(names)]
    for ti, row in zip(t, xy.reshape(len(t), -1), strict=True):
        rows.append("\t".join(f"{v:.9g}" for v in [ti, *row]))
    path.write_text("\n".join(rows) + "\n", encoding="utf-8")
    return path


def write_dltdv(path, px):
    """DLTdv's ``xypts.csv`` (camera 1), one row a frame, NaN missing."""
    head = ",".join(f"pt{k + 1}_cam1_{a}" for k in range(px.shape[1]) for a in "XY")
    body = [",".join("NaN" if np.isnan(v) else f"{v:.4f}" for v in r)
            for r in px.reshape(len(px), -1)]  # fmt: skip
    path.write_text("\n".join([head] + body) + "\n", encoding="utf-8")
    return path


def write_deeplabcut(path, px, parts, likelihood=None):
    """DeepLabCut's analysis CSV: scorer, bodyparts, coords rows, then frame index and x, y, p."""
    like = np.full(px.shape[:2], 0.99) if likelihood is None else likelihood
    lines = [
        "scorer" + ",DLC_resnet50" * (3 * len(parts)),
        "bodyparts" + "".join(f",{p},{p},{p}" for p in parts),
        "coords" + ",x,y,likelihood" * len(parts),
    ]
    for i in range(len(px)):
        vals = [f"{px[i, k, 0]:.3f},{px[i, k, 1]:.3f},{like[i, k]:.3f}" for k in range(len(parts))]
        lines.append(f"{i}," + ",".join(vals))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path
