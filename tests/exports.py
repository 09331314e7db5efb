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
