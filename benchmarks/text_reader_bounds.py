"""Cost of the text readers (TRC, Kinovea's SpreadsheetML) before they refuse a file too large
or malformed, against the committed code (``--baseline REV``, default HEAD).

Each file is read by the reader itself (``read_trc``, ``read_kinovea_xml``) in a fresh process,
which prints the wall time of the read, its peak resident memory (``resource.getrusage``'s
``ru_maxrss``, the whole process, imports included) and the peak above the memory after the
imports (Linux's VmHWM, reset before the read), and what the read ended in. The files:

* a TRC of 2e6 rows (6 markers: more than ``limits.MAX_FRAMES``) and a SpreadsheetML workbook of
  1.05e6 rows (one track): both larger than 10 MB, refused for their row count;
* tiny workbooks (a few kB) whose ``ss:Index`` or ``ss:MergeAcross`` is 1e9, or whose tracks are
  9999 h apart; a tiny TRC whose frame number is 1e20;
* a TRC and a workbook of just under 10 MB whose last row holds ``abc``: the cost of a whole
  parse before its error, the issue's target for any file under 10 MB (1 s and 200 MB).

The baseline's ``vaultlib.film`` and ``vaultlib.importers`` are extracted from ``git show REV``
(as in ``benchmarks/loading.py``) and run under a 4 GB address-space limit, so an allocation it
cannot make shows as MemoryError rather than exhausting the machine. Run:
``.venv/bin/python benchmarks/text_reader_bounds.py`` (about 20 s; ``--baseline REV`` adds the
committed code's figures, about 2 minutes more).
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S, TARGET_MB = 1.0, 200.0  # the targets for a file under 10 MB
SMALL_BYTES = 10 * 2**20  # under this, the targets apply
BASELINE_LIMIT = 4 * 2**30  # address space (bytes) of a baseline process
MARKERS = 6
SS = "urn:schemas-microsoft-com:office:spreadsheet"


def _trc_lines(n: int, *, bad_last: bool = False, frame=None):
    head = [
        "PathFileType\t4\t(X/Y/Z)\tbench.trc",
        "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame"
        "\tOrigNumFrames",
        f"100\t100\t{n}\t{MARKERS}\tmm\t100\t1\t{n}",
        "Frame#\tTime\t" + "\t".join(f"M{k}\t\t" for k in range(MARKERS)),
        "\t\t" + "\t".join(f"X{k + 1}\tY{k + 1}\tZ{k + 1}" for k in range(MARKERS)),
        "",
    ]
    yield "\n".join(head) + "\n"
    values = "\t".join(f"{1000.0 + k:.5f}" for k in range(3 * MARKERS))
    for i in range(n):
        f = frame if (frame is not None and i == 3) else i + 1
        cells = "abc" + values[3:] if bad_last and i == n - 1 else values
        yield f"{f}\t{i / 100:.5f}\t{cells}\n"


def _timecode(i: int, fps: float) -> str:
    cs = int(i * 100 / fps)
    s, cc = divmod(cs, 100)
    m, s = divmod(s, 60)
    h, m = divmod(m, 60)
    return f"{h}:{m:02d}:{s:02d}:{cc:02d}"


def _cell(text, kind="String", attrs=""):
    return f'<Cell{attrs}><Data ss:Type="{kind}">{text}</Data></Cell>'


def _xml_lines(tracks, *, bad_last=False, header_attrs=""):
    """A Kinovea workbook: ``tracks`` of (name, first frame, rows) at 100 frames/s."""
    yield (
        f'<?xml version="1.0" encoding="utf-8"?>\n<?mso-application progid="Excel.Sheet"?>\n'
        f'<Workbook xmlns="{SS}" xmlns:ss="{SS}">\n<Worksheet ss:Name="Kinovea">\n<Table>\n'
    )
    for name, first, n, timecodes in tracks:
        yield f"<Row>{_cell(name)}</Row>\n<Row>{_cell('Coords (x,y:cm; t:time)')}</Row>\n"
        yield f"<Row>{_cell('T', attrs=header_attrs)}{_cell('X')}{_cell('Y')}</Row>\n"
        for i in range(n):
            t = timecodes[i] if timecodes else _timecode(first + i, 100.0)
            x = "abc" if bad_last and i == n - 1 else f"{i * 0.01:.2f}"
            yield f"<Row>{_cell(t)}{_cell(x, 'Number')}{_cell('100.5', 'Number')}</Row>\n"
        yield "<Row/>\n"
    yield "</Table>\n</Worksheet>\n</Workbook>\n"


def _write(path: Path, chunks) -> Path:
    with path.open("w", encoding="utf-8") as f:
        buf = []
        for chunk in chunks:
            buf.append(chunk)
            if len(buf) >= 10_000:
                f.write("".join(buf))
                buf.clear()
        f.write("".join(buf))
    return path


def write_files(d: Path) -> dict:
    """name -> (path, reader, options) of every measured file."""
    # just under 10 MB: rows of the sizes they have halfway (frame numbers and times grow)
    small_trc = int(0.97 * SMALL_BYTES) // (len(list(_trc_lines(1))[1]) + 8)
    small_xml = int(0.97 * SMALL_BYTES) // (len(list(_xml_lines([("w", 0, 1, None)]))[3]) + 2)
    xy = [("wrist", 0, 10, None)]
    far = [("wrist", 0, 2, None), ("hip", 0, 1, ["9999:00:00:00"])]
    trc_opts, xml_opts = {"plane": "XY"}, {"fps": 100.0}
    return {
        "TRC 2e6 rows": (_write(d / "rows.trc", _trc_lines(2_000_000)), "trc", trc_opts),
        "TRC frame 1e20": (_write(d / "f.trc", _trc_lines(20, frame="1e20")), "trc", trc_opts),
        f"TRC {small_trc} rows, 'abc' last": (
            _write(d / "small.trc", _trc_lines(small_trc, bad_last=True)), "trc", trc_opts,
        ),
        "XML 1.05e6 rows": (
            _write(d / "rows.xml", _xml_lines([("wrist", 0, 1_050_000, None)])), "xml", xml_opts,
        ),
        "XML ss:Index 1e9": (
            _write(d / "i.xml", _xml_lines(xy, header_attrs=' ss:Index="1000000000"')), "xml",
            xml_opts,
        ),
        "XML ss:MergeAcross 1e9": (
            _write(d / "m.xml", _xml_lines(xy, header_attrs=' ss:MergeAcross="1000000000"')),
            "xml", xml_opts,
        ),
        "XML tracks 9999 h apart": (_write(d / "h.xml", _xml_lines(far)), "xml", xml_opts),
        f"XML {small_xml} rows, 'abc' last": (
            _write(d / "small.xml", _xml_lines([("wrist", 0, small_xml, None)], bad_last=True)),
            "xml", xml_opts,
        ),
    }  # fmt: skip


def _status_kb(key: str) -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(key + ":"):
            return int(line.split()[1])
    raise RuntimeError(f"no {key} in /proc/self/status: this benchmark needs Linux")


def worker(code: str, path: str, reader: str, options: str, extra: str) -> dict:
    """One read in this fresh process: seconds, peak memory, outcome."""
    sys.path.insert(0, extra)
    if code == "baseline":
        from _baseline_importers.spreadsheetml import read_kinovea_xml
        from _baseline_importers.trc import read_trc

        resource.setrlimit(resource.RLIMIT_AS, (BASELINE_LIMIT, BASELINE_LIMIT))
    else:
        from vaultlib.importers.spreadsheetml import read_kinovea_xml
        from vaultlib.importers.trc import read_trc
    read = read_trc if reader == "trc" else read_kinovea_xml
    Path("/proc/self/clear_refs").write_text("5")  # VmHWM := VmRSS
    base = _status_kb("VmRSS")
    began = time.perf_counter()
    try:
        tracks = read(path, **json.loads(options))
        outcome = f"read {tracks.xy.shape}"
    except MemoryError as err:
        outcome = f"MemoryError: {str(err)[:70]}"
    except Exception as err:  # the outcome is what is measured
        outcome = f"{type(err).__name__}: {str(err).replace(path, 'FILE')[:70]}"
    seconds = time.perf_counter() - began
    return {
        "seconds": seconds,
        "maxrss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "above_mb": (_status_kb("VmHWM") - base) / 1024,
        "outcome": outcome,
    }


def measure(code, path, reader, options, extra) -> dict:
    cmd = [sys.executable, __file__, "--worker", code, str(path), reader, json.dumps(options),
           extra]  # fmt: skip
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, check=False)
    if done.returncode != 0:
        nan = float("nan")
        tail = done.stderr.strip().splitlines()[-1:] or [f"exit {done.returncode}"]
        return {"seconds": nan, "maxrss_mb": nan, "above_mb": nan, "outcome": tail[0][:80]}
    return json.loads(done.stdout.strip().splitlines()[-1])


def main(baseline: str | None) -> None:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        extra = str(tmp)
        if baseline is not None:
            import loading

            loading.BASELINE = baseline
            loading.extract_baseline(tmp)
        began = time.perf_counter()
        files = write_files(tmp)
        print(f"files written in {time.perf_counter() - began:.1f} s")
        codes = ["today"] + ([] if baseline is None else ["baseline"])
        print(f"{'file':34s} {'MB':>7s} {'code':8s} {'s':>7s} {'maxrss':>7s} {'above':>7s}  "
              "outcome")  # fmt: skip
        for label, (path, reader, options) in files.items():
            size = path.stat().st_size / 2**20
            for code in codes:
                r = measure(code, path, reader, options, extra)
                name = "today" if code == "today" else baseline
                small = size < SMALL_BYTES / 2**20
                met = r["seconds"] <= TARGET_S and r["above_mb"] <= TARGET_MB
                flag = "" if not small or code != "today" else (" ok" if met else " OVER")
                figures = f"{r['seconds']:7.2f} {r['maxrss_mb']:7.0f} {r['above_mb']:7.0f}"
                print(f"{label:34s} {size:7.1f} {name:8s} {figures}{flag:5s} {r['outcome']}")
        print(
            f"targets for a file under {SMALL_BYTES / 2**20:g} MB: <= {TARGET_S:g} s and <= "
            f"{TARGET_MB:g} MB above the imports ('ok'/'OVER'); maxrss includes the imports"
        )


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        print(json.dumps(worker(*sys.argv[2:7])))
    else:
        parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
        parser.add_argument("--baseline", metavar="REV", nargs="?", const="HEAD", default=None,
                            help="also run the code of REV (default HEAD)")  # fmt: skip
        main(parser.parse_args().baseline)
