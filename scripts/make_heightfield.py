#!/usr/bin/env python3
"""Writes the benchmark heightfield as a glTF 2.0 binary (.glb): y = 0.15 sin(25u) cos(31v) + 0.05 sin(97u + 53v)
over the unit square (x = u, z = v), UV = (u, v), vertex normals, 2 x n^2 triangles (the workload of
tests/bench_blocks.h heightfield(), for whole-process timings through the aobake command).

    make_heightfield.py OUT.glb [--n 240]
"""
import argparse
import json
import math
import struct


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--n", type=int, default=240, help="quads per side (default 240: 115,200 triangles)")
    a = ap.parse_args()
    n = a.n

    def h(u, v):
        return 0.15 * math.sin(25 * u) * math.cos(31 * v) + 0.05 * math.sin(97 * u + 53 * v)

    pos, nrm, uv = bytearray(), bytearray(), bytearray()
    lo, hi = [1e30] * 3, [-1e30] * 3
    e = 1e-5
    for j in range(n + 1):
        for i in range(n + 1):
            u, v = i / n, j / n
            p = (u, h(u, v), v)
            du = (2 * e, h(u + e, v) - h(u - e, v), 0.0)
            dv = (0.0, h(u, v + e) - h(u, v - e), 2 * e)
            c = (dv[1] * du[2] - dv[2] * du[1], dv[2] * du[0] - dv[0] * du[2], dv[0] * du[1] - dv[1] * du[0])
            l = math.sqrt(sum(x * x for x in c))
            pos += struct.pack("<3f", *p)
            nrm += struct.pack("<3f", *(x / l for x in c))
            uv += struct.pack("<2f", u, v)
            for k in range(3):
                f = struct.unpack("<f", struct.pack("<f", p[k]))[0]
                lo[k], hi[k] = min(lo[k], f), max(hi[k], f)
    idx = bytearray()
    for j in range(n):
        for i in range(n):
            a0 = j * (n + 1) + i
            b0, c0 = a0 + 1, a0 + n + 1
            d0 = c0 + 1
            idx += struct.pack("<6I", a0, c0, d0, a0, d0, b0)  # counter-clockwise seen from +y
    nv = (n + 1) ** 2
    blob = bytes(pos + nrm + uv + idx)
    views, off = [], 0
    for part, target in ((pos, 34962), (nrm, 34962), (uv, 34962), (idx, 34963)):
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(part), "target": target})
        off += len(part)
    doc = {
        "asset": {"version": "2.0", "generator": "aobake scripts/make_heightfield.py"},
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0, "name": "heightfield"}],
        "meshes": [{"name": "heightfield", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                                           "indices": 3, "mode": 4}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": nv, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5125, "count": 6 * n * n, "type": "SCALAR"},
        ],
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    blob += b"\0" * (-len(blob) % 4)
    out = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(js) + 8 + len(blob))
    out += struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(blob), 0x004E4942) + blob
    with open(a.out, "wb") as f:
        f.write(out)
    print(f"{a.out}: {2 * n * n} triangles, {nv} vertices")


if __name__ == "__main__":
    main()
