#!/usr/bin/env python3
# The first particle rows at the floor and the ceiling of a 2-D run in a unit-height box, against
# t: mean (min) distance of the first row from the wall, the second row's, the gap between them,
# and the mean disorder (number-density deviation) of the first two rows. Reads the run's .vtu
# files (raw appended, zlib) with the standard library only.
# Usage: bench/rt_wall_rows.py OUT_DIR [EVERY] [SPACING]
#   e.g. bench/rt_wall_rows.py /tmp/rt 10 0.0125
import glob
import re
import statistics as st
import struct
import sys
import zlib

TYPES = {"Float64": "d", "Float32": "f", "Int32": "i", "Int64": "q", "UInt8": "B", "UInt64": "Q"}


def read_vtu(path):
    data = open(path, "rb").read()
    i = data.index(b'<AppendedData encoding="raw">')
    head = data[:i].decode()
    start = data.index(b"_", i) + 1
    arrays = {}
    for m in re.finditer(r"<DataArray ([^>]*)/?>", head):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        if "offset" not in attrs:
            continue
        off = start + int(attrs["offset"])
        nb = struct.unpack_from("<Q", data, off)[0]
        sizes = struct.unpack_from("<%dQ" % nb, data, off + 24)
        p, raw = off + 24 + 8 * nb, b""
        for s in sizes:
            raw += zlib.decompress(data[p:p + s])
            p += s
        t = TYPES[attrs["type"]]
        vals = struct.unpack("<%d%s" % (len(raw) // struct.calcsize(t), t), raw)
        nc = int(attrs.get("NumberOfComponents", "1"))
        if nc > 1:
            vals = [vals[k:k + nc] for k in range(0, len(vals), nc)]
        arrays[attrs["Name"]] = vals
    m = re.search(r'Name="TIME"[^>]*RangeMin="([^"]*)"', head)
    arrays["TIME"] = float(m.group(1)) if m else float("nan")
    return arrays


def rows(points, disorder, dist, dx):
    b = [[], []]
    for p, d in zip(points, disorder):
        k = int(dist(p) // dx)
        if k < 2:
            b[k].append((dist(p), d))
    return b


def main():
    out = sys.argv[1]
    every = int(sys.argv[2]) if len(sys.argv) > 2 else 10
    dx = float(sys.argv[3]) if len(sys.argv) > 3 else 0.0125
    files = sorted(glob.glob(out + "/particles_*.vtu"))
    picked = files[::every] + ([files[-1]] if (len(files) - 1) % every else [])
    mean = lambda r: st.mean(x[0] for x in r) if r else float("nan")
    least = lambda r: min(x[0] for x in r) if r else float("nan")
    dis = lambda r: st.mean(x[1] for x in r) if r else float("nan")
    print("| t | floor row 1: y mean (min) | row 2 - row 1 | disorder row 1 / 2 "
          "| ceiling row 1: 1 - y mean (min) | row 2 - row 1 |")
    print("|---|---|---|---|---|---|")
    for f in picked:
        a = read_vtu(f)
        fl = rows(a["Points"], a["disorder"], lambda p: p[1], dx)
        ce = rows(a["Points"], a["disorder"], lambda p: 1.0 - p[1], dx)
        print("| %.1f | %.5f (%.5f) | %.5f | %+.4f / %+.4f | %.5f (%.5f) | %.5f |" % (
            a["TIME"], mean(fl[0]), least(fl[0]), mean(fl[1]) - mean(fl[0]), dis(fl[0]),
            dis(fl[1]), mean(ce[0]), least(ce[0]), mean(ce[1]) - mean(ce[0])))


if __name__ == "__main__":
    main()
