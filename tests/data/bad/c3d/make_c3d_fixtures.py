#!/usr/bin/env python3
"""Writes the small C3D fixtures of tests/data/good/c3d and tests/data/bad/c3d (our own work).

Run from anywhere: python3 tests/data/bad/c3d/make_c3d_fixtures.py. Each bad file has exactly one
defect; tests/io/c3d_io_test.cpp lists the ErrorCode and `where` expected for each. The layout
follows the C3D user guide: a 512-byte header, the parameter section (groups and parameters), then
per frame `points x (x, y, z, residual)` followed by the analog samples.
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
GOOD = os.path.join(HERE, "..", "..", "good", "c3d")


def record_group(gid, name):
    body = struct.pack("<B", 0)  # no description
    return struct.pack("<bb", len(name), -gid) + name.encode() + struct.pack("<h", 2 + len(body)) + body


def record_param(gid, name, ptype, dims, data):
    body = struct.pack("<bB", ptype, len(dims)) + bytes(dims) + data + struct.pack("<B", 0)
    return struct.pack("<bb", len(name), gid) + name.encode() + struct.pack("<h", 2 + len(body)) + body


def chars(strings, width):
    return b"".join(s.encode().ljust(width, b" ") for s in strings)


def make(labels, frames, *, scale=-0.1, rate=100.0, units="mm", analog_words=0, processor=84,
         used=None, frames_param=None, extra=b"", cut=None, labels2=None, key=0x50, param_block=2):
    """frames: list of per-frame lists of (x, y, z, residual) per point."""
    npts = len(labels) + (len(labels2) if labels2 else 0)
    nframes = len(frames)
    is_float = scale < 0
    recs = record_group(1, "POINT")
    recs += record_param(1, "USED", 2, [], struct.pack("<H", npts if used is None else used))
    recs += record_param(1, "FRAMES", 2, [], struct.pack("<H", nframes if frames_param is None else frames_param))
    recs += record_param(1, "SCALE", 4, [], struct.pack("<f", scale))
    recs += record_param(1, "RATE", 4, [], struct.pack("<f", rate))
    w = max(1, max(len(s) for s in labels))
    recs += record_param(1, "LABELS", -1, [w, len(labels)], chars(labels, w))
    if labels2:
        w2 = max(1, max(len(s) for s in labels2))
        recs += record_param(1, "LABELS2", -1, [w2, len(labels2)], chars(labels2, w2))
    if units is not None:
        recs += record_param(1, "UNITS", -1, [len(units)], units.encode())
    recs += extra
    # Last record: offset 0.
    last = record_group(2, "TRIAL")
    last = last[:2 + 5] + struct.pack("<h", 0) + last[2 + 5 + 2:]
    recs += last
    section = struct.pack("<BBBB", 1, 0x50, 0, processor) + recs
    nblocks = (len(section) + 511) // 512
    section = bytearray(section.ljust(nblocks * 512, b"\0"))
    section[2] = nblocks
    data_block = 1 + (param_block - 1) + nblocks
    # POINT:DATA_START
    header = bytearray(512)
    struct.pack_into("<BB", header, 0, param_block, key)
    struct.pack_into("<HHHHH", header, 2, npts, analog_words, 1, nframes, 0)
    struct.pack_into("<f", header, 12, scale)
    struct.pack_into("<HH", header, 16, data_block, analog_words)
    struct.pack_into("<f", header, 20, rate)
    data = bytearray()
    for f, pts in enumerate(frames):
        for (x, y, z, r) in pts:
            if is_float:
                data += struct.pack("<ffff", x, y, z, r)
            else:
                data += struct.pack("<hhhh", int(round(x / abs(scale))), int(round(y / abs(scale))),
                                    int(round(z / abs(scale))), int(r))
        for a in range(analog_words):  # distinctive analog samples that must be skipped
            data += struct.pack("<f", 9999.0 + a) if is_float else struct.pack("<h", 7777 + a)
    blob = bytes(header) + b"\0" * (512 * (param_block - 2)) + bytes(section) + bytes(data)
    return blob if cut is None else blob[:cut]


def write(folder, name, blob):
    with open(os.path.join(folder, name), "wb") as f:
        f.write(blob)


def main():
    os.makedirs(GOOD, exist_ok=True)
    # Good: integer data (scale 0.5 cm), centimetres, 4 analog samples per frame, labels split over
    # LABELS and LABELS2 with an empty and a repeated label; point B unseen in frame 1.
    labels = ["A", "B", ""]
    labels2 = ["A"]
    frames = [
        [(10.0, 20.5, 30.0, 3), (-4.0, 0.5, 100.0, 0), (1.0, 2.0, 3.0, 1), (0.0, 0.0, 50.0, 2)],
        [(11.0, 21.5, 31.0, 3), (0.0, 0.0, 0.0, -1), (1.5, 2.5, 3.5, 1), (0.5, 0.0, 50.5, 2)],
    ]
    write(GOOD, "int_cm_analog.c3d", make(labels, frames, scale=0.5, rate=50.0, units="cm", analog_words=4,
                                          labels2=labels2))
    # Good: float data, metres, y up (read with up "+y"), no analog.
    write(GOOD, "float_m.c3d", make(["hip", "knee"], [[(0.25, 1.0, 0.125, 0.0), (0.25, 0.5, 0.0625, 0.0)]] * 3,
                                    scale=-1.0, rate=120.0, units="m"))

    base_labels = ["A", "B"]
    base = [[(1.0, 2.0, 3.0, 0.0), (4.0, 5.0, 6.0, 0.0)], [(1.5, 2.5, 3.5, 0.0), (4.5, 5.5, 6.5, 0.0)]]
    good = make(base_labels, base)
    write(HERE, "not_c3d.c3d", make(base_labels, base, key=0x51))
    write(HERE, "short_header.c3d", good[:300])
    write(HERE, "dec_processor.c3d", make(base_labels, base, processor=85))
    write(HERE, "mips_processor.c3d", make(base_labels, base, processor=86))
    write(HERE, "unknown_processor.c3d", make(base_labels, base, processor=90))
    write(HERE, "truncated_data.c3d", good[:len(good) - 20])
    write(HERE, "used_mismatch.c3d", make(base_labels, base, used=3))
    write(HERE, "zero_rate.c3d", make(base_labels, base, rate=0.0))
    nan = [base[0], [(1.5, float("nan"), 3.5, 0.0), base[1][1]]]
    write(HERE, "nan_point.c3d", make(base_labels, nan))
    write(HERE, "bad_units.c3d", make(base_labels, base, units="in"))
    write(HERE, "zero_frames.c3d", make(base_labels, base, frames_param=0))
    write(HERE, "bad_param_type.c3d", make(base_labels, base, extra=record_param(1, "ODD", 3, [], b"\0\0\0")))
    # A parameter whose dimensions claim more data than the section holds (the last record).
    big = struct.pack("<bb", 3, 1) + b"BIG" + struct.pack("<h", 0) + struct.pack("<bB", 4, 2) + bytes([255, 255])
    blob = bytearray(make(base_labels, base))
    # Put the oversized record at the end of the section, replacing the TRIAL end marker.
    sec = 512
    end_marker = struct.pack("<bb", 5, -2) + b"TRIAL"
    at = blob.index(end_marker, sec)
    blob[at:at + len(big)] = big
    write(HERE, "param_cut.c3d", bytes(blob))
    # Header and POINT:USED agree on 5000 points (limit 4096); the data is never reached.
    blob = make(["A"], [[(1.0, 2.0, 3.0, 0.0)]], used=5000)
    write(HERE, "too_many_points.c3d", blob[:2] + struct.pack("<H", 5000) + blob[4:])

if __name__ == "__main__":
    main()
