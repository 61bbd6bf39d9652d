#!/usr/bin/env python3
"""Tiles a C-order .npy array N times along its first axis (no numpy needed):
    bench/tile_npy.py IN.npy N OUT.npy
Used by bench/run.sh to make the 216,000-frame clip from the 900-frame video2bvh one."""
import ast
import struct
import sys


def main():
    src, times, dst = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    data = open(src, "rb").read()
    if data[:6] != b"\x93NUMPY":
        sys.exit(f"{src}: not a .npy file")
    major = data[6]
    hlen = struct.unpack("<H", data[8:10])[0] if major == 1 else struct.unpack("<I", data[8:12])[0]
    start = (10 if major == 1 else 12) + hlen
    header = ast.literal_eval(data[(10 if major == 1 else 12):start].decode("latin1"))
    if header["fortran_order"]:
        sys.exit(f"{src}: Fortran order is not supported")
    shape = (header["shape"][0] * times,) + tuple(header["shape"][1:])
    text = "{'descr': %r, 'fortran_order': False, 'shape': %r, }" % (header["descr"], shape)
    pad = 64 - (10 + len(text) + 1) % 64
    text = text + " " * pad + "\n"
    with open(dst, "wb") as out:
        out.write(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(text)) + text.encode("latin1"))
        body = data[start:]
        for _ in range(times):
            out.write(body)


if __name__ == "__main__":
    main()
