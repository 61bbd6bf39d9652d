#!/usr/bin/env python3
"""Writes tests/data/good/trc/walk_opensim.trc and the one-defect files of tests/data/bad/trc.

Our own work. The good file imitates an OpenSim gait-lab export (tab-separated, CRLF line ends,
millimetres, Y up, X forward): 6 pelvis/leg markers over 5 frames at 60 Hz, LHEE unseen in frame 3
(empty cells), a blank line after the coordinate row and a trailing tab on every data row, as
OpenSim's own writer produces. Values are exact in binary so tests can compare them exactly.
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
GOOD = os.path.join(HERE, "..", "..", "good", "trc")

MARKERS = ["RASI", "LASI", "RPSI", "LPSI", "RHEE", "LHEE"]
# Rest positions (mm, OpenSim axes: X forward, Y up, Z to the subject's right).
BASE = {
    "RASI": (120.0, 940.0, 125.0), "LASI": (120.0, 940.0, -125.0),
    "RPSI": (-40.0, 960.0, 45.0), "LPSI": (-40.0, 960.0, -45.0),
    "RHEE": (-30.0, 62.5, 100.0), "LHEE": (-30.0, 62.5, -100.0),
}


def fmt(v):
    return ("%.5f" % v).rstrip("0").rstrip(".") if v != int(v) else "%d" % v


def rows(frames=5, missing=(3, "LHEE")):
    out = []
    for f in range(frames):
        cells = [str(f + 1), "%.6f" % (f / 60.0)]
        for m in MARKERS:
            if (f, m) == missing:
                cells += ["", "", ""]
                continue
            x, y, z = BASE[m]
            cells += [fmt(x + 12.5 * f), fmt(y + (2.0 if f % 2 else 0.0)), fmt(z)]
        out.append("\t".join(cells) + "\t")
    return out


def trc(*, name="walk_opensim.trc", keys=None, values=None, name_row=None, axis_row=None, data=None,
        first="PathFileType\t4\t(X/Y/Z)\t"):
    keys = keys or ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate",
                    "OrigDataStartFrame", "OrigNumFrames"]
    values = values or ["60.00", "60.00", "5", str(len(MARKERS)), "mm", "60.00", "1", "5"]
    if name_row is None:
        name_row = "Frame#\tTime\t" + "".join(m + "\t\t\t" for m in MARKERS)
    if axis_row is None:
        axis_row = "\t\t" + "\t".join("X%d\tY%d\tZ%d" % (i + 1, i + 1, i + 1) for i in range(len(MARKERS)))
    lines = [first + name, "\t".join(keys), "\t".join(values), name_row, axis_row, ""]
    lines += rows() if data is None else data
    return "\r\n".join(lines) + "\r\n"


def write(folder, name, text):
    with open(os.path.join(folder, name), "w", newline="") as f:
        f.write(text)


def main():
    os.makedirs(GOOD, exist_ok=True)
    write(GOOD, "walk_opensim.trc", trc())
    good = rows()
    write(HERE, "not_trc.trc", trc(first="PathType\t4\t(X/Y/Z)\t"))
    write(HERE, "header_cut.trc", "\r\n".join(trc().split("\r\n")[:3]) + "\r\n")
    write(HERE, "missing_datarate.trc", trc(keys=["Rate", "CameraRate", "NumFrames", "NumMarkers", "Units"],
                                            values=["60", "60", "5", "6", "mm"]))
    write(HERE, "bad_units.trc", trc(values=["60.00", "60.00", "5", "6", "inches", "60.00", "1", "5"]))
    write(HERE, "num_markers_mismatch.trc", trc(values=["60.00", "60.00", "5", "7", "mm", "60.00", "1", "5"]))
    write(HERE, "duplicate_marker.trc",
          trc(name_row="Frame#\tTime\t" + "".join(m + "\t\t\t" for m in MARKERS[:-1] + ["RASI"])))
    write(HERE, "bad_axis_row.trc",
          trc(axis_row="\t\tX1\tY1\tY1\t" + "\t".join("X%d\tY%d\tZ%d" % (i + 1, i + 1, i + 1) for i in range(1, 6))))
    write(HERE, "wrong_cell_count.trc", trc(data=good[:2] + [good[2].rsplit("\t", 2)[0]] + good[3:]))
    partial = good[1].split("\t")
    partial[3] = ""  # RASI Y of frame 2 empty, X and Z given
    write(HERE, "partial_marker.trc", trc(data=good[:1] + ["\t".join(partial)] + good[2:]))
    bad = good[4].split("\t")
    bad[5] = "abc"  # LASI X of frame 5
    write(HERE, "non_number.trc", trc(data=good[:4] + ["\t".join(bad)]))
    nan = good[0].split("\t")
    nan[2] = "nan"
    write(HERE, "nan_coordinate.trc", trc(data=["\t".join(nan)] + good[1:]))
    back = good[2].split("\t")
    back[1] = "0.010000"  # frame 3 at 10 ms, after frame 2 at 16.7 ms
    write(HERE, "time_not_increasing.trc", trc(data=good[:2] + ["\t".join(back)] + good[3:]))
    write(HERE, "num_frames_mismatch.trc", trc(data=good[:4]))


if __name__ == "__main__":
    main()
