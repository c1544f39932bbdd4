#!/usr/bin/env python3
"""Generate aobake's corpus of malformed inputs and the fuzzers' seed corpora.

Usage:
  scripts/gen_malformed.py            write tests/malformed/ (inputs + expected.json) and tests/fuzz/corpus/
  scripts/gen_malformed.py --check    regenerate into a temporary folder and compare bytes (exit 1 on a
                                      difference)

Python 3 standard library only; deterministic. Every malformed file is a valid file (a unit quad block,
a layout placing it, a 2 x 2 x 2 AO grid) with one thing broken, so that it fails for the documented
reason and no other. The grid EXRs are written here too (scanline, uncompressed or ZIP, exactly as the
OpenEXR format document lays them out), so no build is needed to regenerate them.

tests/malformed/expected.json lists, per case: the file, the aobake command that reads it (placeholders:
{FILE} the file, {OUT} a fresh output folder, {GRID_LAYOUT} a layout whose one baked block has the file
as its grid), the exit code (3: bad input, README "Exit codes"), a substring of the one error line,
the file name that line must name, and whether the reader's from-memory entry point itself refuses the
file (`reader`; false where the failure comes later, e.g. a layout naming a block that was never baked).
tests/test_malformed.cpp runs them all. Layouts name the block the test bakes first as
../baked/quad.bake.json (tests/malformed/valid/quad.gltf, baked into a copy of this folder).
"""

import argparse
import base64
import filecmp
import json
import os
import shutil
import struct
import sys
import tempfile
import zlib

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MALFORMED = os.path.join("tests", "malformed")
CORPUS = os.path.join("tests", "fuzz", "corpus")


# ---------------------------------------------------------------------------------------------------
# The valid quad block (as tests/gltf_fixtures.h): 4 positions, 4 normals, 4 UVs (float), 6 uint16
# indices; buffer views at 0, 48, 96, 128.

def f32(*v):
    return struct.pack("<%df" % len(v), *v)


QUAD_POS = [0, 0, 0, 1, 0, 0, 1, 0, -1, 0, 0, -1]
QUAD_NRM = [0, 1, 0] * 4
QUAD_UV = [0.1, 0.1, 0.9, 0.1, 0.9, 0.9, 0.1, 0.9]
QUAD_IDX = [0, 1, 2, 0, 2, 3]


def quad_bin(pos=None, nrm=None, uv=None, idx=None):
    b = f32(*(pos or QUAD_POS)) + f32(*(nrm or QUAD_NRM)) + f32(*(uv or QUAD_UV))
    b += struct.pack("<6H", *(idx or QUAD_IDX))
    return b


def data_uri(b):
    return "data:application/octet-stream;base64," + base64.b64encode(b).decode()


def quad_gltf(binary=None, uri=None):
    """The quad's glTF as a dict; buffer 0 is a data URI of `binary` unless `uri` is given (None: GLB)."""
    b = binary if binary is not None else quad_bin()
    buf = {"byteLength": len(b)}
    if uri != "":
        buf["uri"] = uri if uri is not None else data_uri(b)
    return {
        "asset": {"version": "2.0", "generator": "aobake gen_malformed.py"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"name": "Quad", "primitives": [
            {"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [0, 0, -1], "max": [1, 0, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32},
            {"buffer": 0, "byteOffset": 128, "byteLength": 12},
        ],
        "buffers": [buf],
    }


def dumps(j):
    return (json.dumps(j, indent=1) + "\n").encode()


def glb(json_bytes, bin_bytes, version=2, length=None, json_type=b"JSON", bin_type=b"BIN\0",
        json_length=None, bin_length=None):
    """A GLB container; every header field can be given a lying value."""
    js = json_bytes + b" " * (-len(json_bytes) % 4)
    out = struct.pack("<I", len(js) if json_length is None else json_length) + json_type + js
    if bin_bytes is not None:
        bb = bin_bytes + b"\0" * (-len(bin_bytes) % 4)
        out += struct.pack("<I", len(bb) if bin_length is None else bin_length) + bin_type + bb
    total = 12 + len(out)
    return b"glTF" + struct.pack("<II", version, total if length is None else length) + out


# ---------------------------------------------------------------------------------------------------
# OpenEXR (scanline, single part), after "The OpenEXR File Layout": magic, version 2, header attributes
# (name, type, size, value), the offset table (one uint64 per chunk), then chunks (int32 y, int32 size,
# data). Pixel data per line: each channel (sorted by name) for the whole line, float32 little-endian.

NO_COMPRESSION, ZIP_COMPRESSION = 0, 3


def exr_attr(name, type_name, value):
    return name.encode() + b"\0" + type_name.encode() + b"\0" + struct.pack("<i", len(value)) + value


def chlist(names):
    out = b""
    for n in sorted(names):
        out += n.encode() + b"\0" + struct.pack("<iBBBBii", 2, 0, 0, 0, 0, 1, 1)  # FLOAT, pLinear 0
    return out + b"\0"


def box2i(x0, y0, x1, y1):
    return struct.pack("<4i", x0, y0, x1, y1)


def zip_compress(raw):
    """OpenEXR's ZIP: bytes split into even/odd halves, a delta predictor, then zlib."""
    t = bytearray(len(raw))
    half = (len(raw) + 1) // 2
    t[:half] = raw[0::2]
    t[half:] = raw[1::2]
    p = t[0] if t else 0
    for i in range(1, len(t)):
        d = (t[i] - p + 128 + 256) & 0xFF
        p = t[i]
        t[i] = d
    return zlib.compress(bytes(t), 9)


def exr_required_attrs(names, compression, data_window, width, height):
    """The attributes every EXR header must have (OpenEXR file layout), in name order."""
    return [
        exr_attr("channels", "chlist", chlist(names)),
        exr_attr("compression", "compression", bytes([compression])),
        exr_attr("dataWindow", "box2i", box2i(*data_window)),
        exr_attr("displayWindow", "box2i", box2i(0, 0, width - 1, height - 1)),
        exr_attr("lineOrder", "lineOrder", b"\0"),
        exr_attr("pixelAspectRatio", "float", f32(1.0)),
        exr_attr("screenWindowCenter", "v2f", f32(0, 0)),
        exr_attr("screenWindowWidth", "float", f32(1.0)),
    ]


def exr_with_offsets(header, chunks):
    """The file: header, the table of chunk offsets (uint64, absolute), then the chunks."""
    offset = len(header) + 8 * len(chunks)
    table = b""
    for c in chunks:
        table += struct.pack("<Q", offset)
        offset += len(c)
    return header + table + b"".join(chunks)


def exr(width, height, planes, attributes, compression=NO_COMPRESSION, version=2, data_window=None):
    """planes: {channel: [width*height floats]}; attributes: list of (name, type, bytes) after the
    required ones. Returns the file's bytes."""
    names = sorted(planes)
    dw = data_window or (0, 0, width - 1, height - 1)
    head = exr_required_attrs(names, compression, dw, width, height)
    head += [exr_attr(n, t, v) for n, t, v in attributes]
    header = struct.pack("<ii", 20000630, version) + b"".join(head) + b"\0"
    lines = 16 if compression == ZIP_COMPRESSION else 1
    chunks = []
    for y0 in range(0, height, lines):
        raw = b""
        for y in range(y0, min(height, y0 + lines)):
            for n in names:
                raw += f32(*planes[n][y * width:(y + 1) * width])
        data = raw
        if compression == ZIP_COMPRESSION:
            z = zip_compress(raw)
            data = z if len(z) < len(raw) else raw  # OpenEXR stores raw data when compression does not pay
        chunks.append(struct.pack("<ii", y0, len(data)) + data)
    return exr_with_offsets(header, chunks)


def exr_tiled(width, height, planes, attributes, tile=(2, 2), level_mode=0, tile_size_field=None):
    """A tiled, uncompressed, one-level EXR: tiles in row-major order, each chunk int32 dx, dy, lx, ly,
    size, then per line of the tile each channel's values. `tile_size_field` lies about the tile size."""
    names = sorted(planes)
    tx, ty = tile
    desc = struct.pack("<II", *(tile_size_field or tile)) + bytes([level_mode])
    head = exr_required_attrs(names, NO_COMPRESSION, (0, 0, width - 1, height - 1), width, height) + [
        exr_attr("tiles", "tiledesc", desc)] + [exr_attr(n, t, v) for n, t, v in attributes]
    header = struct.pack("<ii", 20000630, 2 | 0x200) + b"".join(head) + b"\0"
    chunks = []
    for dy in range((height + ty - 1) // ty):
        for dx in range((width + tx - 1) // tx):
            data = b""
            for y in range(dy * ty, min(height, dy * ty + ty)):
                for n in names:
                    data += f32(*planes[n][y * width + dx * tx:y * width + min(width, dx * tx + tx)])
            chunks.append(struct.pack("<5i", dx, dy, 0, 0, len(data)) + data)
    return exr_with_offsets(header, chunks)


def v3i(*v):
    return struct.pack("<3i", *v)


def m44f_identity_scaled():
    # modelToGrid of bounds (-1,0,-1)..(1,1,1) as Imath stores it (rows; translation in row 3).
    m = [0.5, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0.5, 0, 0.5, 0, 0.5, 1]
    return f32(*m)


GRID_RES = (2, 2, 2)


def grid_planes(direction=True):
    n = GRID_RES[0] * GRID_RES[1] * GRID_RES[2]
    planes = {"A": [0.25 + 0.05 * i for i in range(n)]}
    if direction:
        planes["X"] = [0.0] * n
        planes["Y"] = [1.0] * n
        planes["Z"] = [0.0] * n
    return planes


def grid_attributes(res=GRID_RES, drop=(), replace=None):
    attrs = [
        ("aobake:Am", "float", f32(0.0)),
        ("aobake:bounds", "box3f", f32(-1, 0, -1, 1, 1, 1)),
        ("aobake:boundsMax", "v3f", f32(1, 1, 1)),
        ("aobake:boundsMin", "v3f", f32(-1, 0, -1)),
        ("aobake:distance", "float", f32(1.0)),
        ("aobake:modelToGrid", "m44f", m44f_identity_scaled()),
        ("aobake:raysPerPoint", "int", struct.pack("<i", 64)),
        ("aobake:resolution", "v3i", v3i(*res)),
        ("aobake:version", "string", b"gen_malformed"),
    ]
    replace = replace or {}
    return [replace.get(a[0], a) for a in attrs if a[0] not in drop]


def grid_exr(planes=None, attrs=None, compression=NO_COMPRESSION, **kw):
    res = GRID_RES
    return exr(res[0] * res[2], res[1], planes or grid_planes(), attrs if attrs is not None else grid_attributes(),
               compression, **kw)


# ---------------------------------------------------------------------------------------------------
# Cases.

class Corpus:
    def __init__(self, out):
        self.out = out
        self.cases = []

    def write(self, rel, data):
        path = os.path.join(self.out, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(data if isinstance(data, bytes) else data.encode())

    def add(self, rel, data, command, message, reader=True, names=None, code=3):
        if data is not None:
            self.write(os.path.join(MALFORMED, rel), data)
        self.cases.append({"file": rel, "command": command, "exit": code, "message": message,
                           "names": names or os.path.basename(rel), "reader": reader})


BAKE = "bake {FILE} -o {OUT}"
ASSEMBLE = "assemble {FILE} -o {OUT}"
INSPECT = "inspect {FILE}"
GRID_ASSEMBLE = "assemble {GRID_LAYOUT} -o {OUT}"


def gltf_cases(c):
    def add(name, j, message, **kw):
        c.add("gltf/" + name, j if isinstance(j, bytes) else dumps(j), BAKE, message, **kw)

    def mutate(fn):
        j = quad_gltf()
        fn(j)
        return j

    def with_bin(binary):
        return quad_gltf(binary)

    add("empty.gltf", b"", "the file is empty")
    add("not-json.gltf", b"hello, I am not a glTF\n", "neither a GLB file")
    add("json-array.gltf", b"[1, 2, 3]\n", "nor glTF JSON")
    add("truncated-json.gltf", dumps(quad_gltf())[:200], "invalid JSON")
    deep = b'{"asset": {"version": "2.0"}, "extras": ' + b"[" * 5000 + b"]" * 5000 + b"}"
    add("deep-nesting.gltf", deep, "JSON nested deeper than 64 levels")
    add("asset-missing.gltf", mutate(lambda j: j.pop("asset")), "asset")
    add("asset-version-1.gltf", mutate(lambda j: j["asset"].update(version="1.0")),
        "asset.version is \"1.0\"; only glTF 2.x is supported")
    add("meshes-not-array.gltf", mutate(lambda j: j.update(meshes={"Quad": j["meshes"][0]})), "meshes")
    add("accessor-count-string.gltf", mutate(lambda j: j["accessors"][0].update(count="4")), "count")
    add("accessor-type-unknown.gltf", mutate(lambda j: j["accessors"][0].update(type="VEC7")), "type")
    add("position-missing.gltf", mutate(lambda j: j["meshes"][0]["primitives"][0]["attributes"].pop("POSITION")),
        "mesh 0 \"Quad\" primitive 0: POSITION missing")
    add("position-accessor-missing.gltf",
        mutate(lambda j: j["meshes"][0]["primitives"][0]["attributes"].update(POSITION=9)),
        "accessor 9 does not exist")
    add("position-vec2.gltf", mutate(lambda j: j["accessors"][0].update(type="VEC2")),
        "POSITION (accessor 0): has 2 components per element, expected 3")
    add("componenttype-unknown.gltf", mutate(lambda j: j["accessors"][0].update(componentType=5127)),
        "componentType")
    add("index-out-of-range.gltf", with_bin(quad_bin(idx=[0, 1, 2, 0, 7, 3])),
        "mesh 0 \"Quad\" primitive 0: index 7 at position 4 is out of range (4 vertices)")
    add("indices-float.gltf", mutate(lambda j: j["accessors"][3].update(componentType=5126)),
        "expected an unsigned integer type")
    add("indices-accessor-missing.gltf", mutate(lambda j: j["meshes"][0]["primitives"][0].update(indices=12)),
        "primitive indices accessor out of bounds")
    # The count is refused before anything is allocated for it (the bug class the fuzzers look for).
    add("accessor-count-2e31.gltf", mutate(lambda j: j["accessors"][0].update(count=2 ** 31 + 1)),
        "count 2147483649 is too large")
    add("accessor-count-huge.gltf", mutate(lambda j: j["accessors"][0].update(count=2 ** 30)),
        "data (1073741824 elements) runs past the end of bufferView 0 (48 bytes)")
    def bufferless(j):
        del j["accessors"][0]["bufferView"]
        j["accessors"][0]["count"] = 2 ** 30
    add("accessor-bufferless-huge.gltf", mutate(bufferless), "count 1073741824 without a bufferView exceeds the limit")
    add("accessor-offset-past-view.gltf", mutate(lambda j: j["accessors"][0].update(byteOffset=40)),
        "runs past the end of bufferView 0")
    add("bufferview-missing.gltf", mutate(lambda j: j["accessors"][0].update(bufferView=9)),
        "bufferView")
    add("bufferview-past-buffer.gltf", mutate(lambda j: j["bufferViews"][3].update(byteLength=1000)),
        "bufferView")
    add("bufferview-buffer-missing.gltf", mutate(lambda j: j["bufferViews"][0].update(buffer=5)), "buffer")
    add("bytestride-too-small.gltf", mutate(lambda j: j["bufferViews"][0].update(byteStride=4)), "byteStride")
    add("buffer-bytelength-lie.gltf", mutate(lambda j: j["buffers"][0].update(byteLength=100000)), "buffer")
    add("data-uri-broken.gltf", mutate(lambda j: j["buffers"][0].update(uri="data:application/octet-stream;base64,@@@")),
        "Failed to decode 'uri'")
    add("uri-missing-file.gltf", mutate(lambda j: j["buffers"][0].update(uri="missing.bin")), "missing.bin")
    # URIs leaving the asset's folder are refused (unless --allow-external), even when the file exists
    # (tests/malformed/outside.bin is the quad's buffer).
    add("uri-parent-directory.gltf", mutate(lambda j: j["buffers"][0].update(uri="../outside.bin")),
        "../outside.bin is outside the asset's folder; use --allow-external to read it")
    add("uri-parent-percent-encoded.gltf", mutate(lambda j: j["buffers"][0].update(uri="%2E%2E/outside.bin")),
        "outside the asset's folder")
    add("uri-absolute.gltf", mutate(lambda j: j["buffers"][0].update(uri="/tmp/aobake-malformed-absolute.bin")),
        "/tmp/aobake-malformed-absolute.bin is outside the asset's folder")
    add("node-cycle.gltf", mutate(lambda j: j["nodes"][0].update(children=[0])), "node 0")
    add("node-cycle-two.gltf", mutate(lambda j: j.update(nodes=[{"children": [1]}, {"mesh": 0, "children": [0]}])),
        "node")

    def dag(j):
        # 40 levels, each node the child of the level above twice: 2^40 paths to the bottom.
        j["nodes"] = [{"children": [i + 1, i + 1]} for i in range(40)] + [{"mesh": 0}]
    add("node-dag-explosion.gltf", mutate(dag), "node visits")
    # Extension members are generic JSON values to tinygltf; an index of 1e300 must not be converted to int.
    def instancing(j):
        j["extensionsUsed"] = ["EXT_mesh_gpu_instancing"]
        j["nodes"][0]["extensions"] = {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 1e300}}}
    add("instancing-accessor-1e300.gltf", mutate(instancing),
        "node 0 EXT_mesh_gpu_instancing TRANSLATION: not an accessor index")
    add("node-child-missing.gltf", mutate(lambda j: j["nodes"][0].update(children=[5])), "node")
    add("node-mesh-missing.gltf", mutate(lambda j: j["nodes"][0].update(mesh=3)), "mesh")
    add("scene-missing.gltf", mutate(lambda j: j.update(scene=4)), "scene")

    def huge_scale(j):
        j["nodes"] = [{"scale": [1e200, 1e200, 1e200], "children": [1]},
                      {"scale": [1e200, 1e200, 1e200], "mesh": 0}]
    add("node-transform-overflow.gltf", mutate(huge_scale), "node 1: transform is not finite")
    nan = float("nan")
    add("position-nan.gltf", with_bin(quad_bin(pos=[0, 0, 0, 1, 0, 0, nan, 0, -1, 0, 0, -1])),
        "mesh 0 \"Quad\" primitive 0: POSITION of vertex 2 is not finite")
    add("position-inf.gltf", with_bin(quad_bin(pos=[0, 0, 0, float("inf"), 0, 0, 1, 0, -1, 0, 0, -1])),
        "POSITION of vertex 1 is not finite")
    add("uv-missing.gltf", mutate(lambda j: j["meshes"][0]["primitives"][0]["attributes"].pop("TEXCOORD_0")),
        "mesh 0 \"Quad\" primitive 0: TEXCOORD_0 missing")
    add("uv-nan.gltf", with_bin(quad_bin(uv=[0.1, 0.1, nan, 0.1, 0.9, 0.9, 0.1, 0.9])),
        "TEXCOORD_0 of vertex 1 is not finite")
    add("normal-count-mismatch.gltf", mutate(lambda j: j["accessors"][1].update(count=3)),
        "NORMAL has 3 elements, POSITION has 4")
    add("uv-count-mismatch.gltf", mutate(lambda j: j["accessors"][2].update(count=2)),
        "TEXCOORD_0 has 2 elements, POSITION has 4")
    add("draco-required.gltf", mutate(lambda j: j.update(extensionsUsed=["KHR_draco_mesh_compression"],
                                                         extensionsRequired=["KHR_draco_mesh_compression"])),
        "requires KHR_draco_mesh_compression, which aobake does not decode")
    add("meshopt-required.gltf", mutate(lambda j: j.update(extensionsUsed=["EXT_meshopt_compression"],
                                                           extensionsRequired=["EXT_meshopt_compression"])),
        "requires EXT_meshopt_compression, which aobake does not decode")
    add("draco-primitive.gltf", mutate(lambda j: j["meshes"][0]["primitives"][0].update(
        extensions={"KHR_draco_mesh_compression": {"bufferView": 0, "attributes": {"POSITION": 0}}})),
        "primitive 0: uses KHR_draco_mesh_compression")

    def sparse(j, count):
        # Sparse substitution of POSITION: indices (uint16) and values (VEC3) read from views 3 and 0.
        j["accessors"][0]["sparse"] = {"count": count, "indices": {"bufferView": 3, "componentType": 5123},
                                       "values": {"bufferView": 0}}
    add("sparse-count-exceeds.gltf", mutate(lambda j: sparse(j, 10)), "sparse count 10 exceeds")
    j = with_bin(quad_bin(idx=[0, 1, 2, 9, 2, 3]))  # the sparse indices are read from the index view
    sparse(j, 4)
    add("sparse-index-out-of-range.gltf", j, "sparse index 9 is out of range")
    add("mode-unknown.gltf", mutate(lambda j: j["meshes"][0]["primitives"][0].update(mode=9)), "mode")
    add("mode-points-only.gltf", mutate(lambda j: j["meshes"][0]["primitives"][0].update(mode=0)),
        "the default scene has no triangles")
    add("all-degenerate.gltf", with_bin(quad_bin(pos=[0.5, 0, 0] * 4)), "the default scene has no triangles")
    add("material-missing.gltf", mutate(lambda j: j["meshes"][0]["primitives"][0].update(material=3)), "material")


def glb_cases(c):
    quad_json = dumps(quad_gltf(uri=""))
    good = glb(quad_json, quad_bin())

    def add(name, data, message, **kw):
        c.add("glb/" + name, data, BAKE, message, **kw)

    jl = len(quad_json) + (-len(quad_json) % 4)
    bin_at = 20 + jl
    # Truncated at many offsets: inside the header, the JSON chunk, the BIN chunk's header and data.
    for cut in (0, 3, 8, 12, 19, 20, 60, bin_at - 1, bin_at, bin_at + 4, bin_at + 8, bin_at + 70, len(good) - 1):
        if cut == 0:
            message = "the file is empty"
        elif cut < 4:
            message = "neither a GLB file"
        elif cut < 12:
            message = "GLB truncated: %d bytes, the header needs 12" % cut
        else:
            message = "GLB truncated: the header says %d bytes, the file has %d" % (len(good), cut)
        add("truncated-at-%04d.glb" % cut, good[:cut], message)
    add("bad-magic.glb", b"glTX" + good[4:], "neither a GLB file (it does not begin with \"glTF\")")
    add("version-1.glb", glb(quad_json, quad_bin(), version=1), "GLB version 1 is not supported (expected 2)")
    add("length-too-large.glb", glb(quad_json, quad_bin(), length=len(good) + 100),
        "GLB truncated: the header says %d bytes" % (len(good) + 100))
    add("length-too-small.glb", glb(quad_json, quad_bin(), length=bin_at - 4),
        "runs past the end of the container (%d bytes)" % (bin_at - 4))
    add("json-chunk-type.glb", glb(quad_json, quad_bin(), json_type=b"BIN\0"), "chunk 0 is not the JSON chunk")
    add("json-chunk-length-lie.glb", glb(quad_json, quad_bin(), json_length=0x7FFFFFF0),
        "the JSON chunk (2147483632 bytes) runs past the end of the container")
    add("json-chunk-empty.glb", glb(quad_json, quad_bin(), json_length=0), "the JSON chunk is empty")
    # tinygltf 2.7 accepts a BIN chunk up to 8 bytes too long and reads past the file's end.
    add("bin-chunk-length-8-past.glb", glb(quad_json, quad_bin(), bin_length=len(quad_bin()) + 8),
        "chunk 1 (%d bytes at byte %d) runs past the end of the container" % (len(quad_bin()) + 8, bin_at + 8))
    add("bin-chunk-length-huge.glb", glb(quad_json, quad_bin(), bin_length=0xFFFFFFF0), "runs past the end")
    add("bin-chunk-type.glb", glb(quad_json, quad_bin(), bin_type=b"XXXX"), "chunk1")
    add("bin-chunk-missing.glb", glb(quad_json, None), "Invalid binary data in `Buffer'")
    add("bin-chunk-too-short.glb", glb(quad_json, quad_bin()[:100]),
        "Invalid `byteLength'. Must be equal or less than binary size: `byteLength' = 140, binary size = 100")
    add("json-invalid.glb", glb(b"{\"asset\": [", quad_bin()), "invalid JSON")
    add("json-not-object.glb", glb(b"[1, 2]", quad_bin()), "the JSON is not an object")
    j = quad_gltf(uri="")
    j["accessors"][0]["count"] = 2 ** 31 - 1
    add("accessor-count-overflow.glb", glb(dumps(j), quad_bin()),
        "data (2147483647 elements) runs past the end of bufferView 0")
    j = quad_gltf(uri="")
    j["extensionsUsed"] = j["extensionsRequired"] = ["KHR_draco_mesh_compression"]
    add("draco-required.glb", glb(dumps(j), quad_bin()), "requires KHR_draco_mesh_compression")


def layout(instances, blocks=None, version=1):
    j = {}
    if version is not None:
        j["version"] = version
    j["blocks"] = blocks if blocks is not None else {"quad": "../baked/quad.bake.json"}
    j["instances"] = instances
    return j


def layout_cases(c):
    def add(name, j, message, **kw):
        c.add("layout/" + name, j if isinstance(j, bytes) else dumps(j), ASSEMBLE, message, **kw)

    q = {"name": "q0", "block": "quad"}
    add("empty.json", b"", "invalid JSON")
    add("invalid-json.json", dumps(layout([q]))[:40], "invalid JSON")
    add("deep-nesting.json", b'{"version": 1, "x": ' + b"[" * 10000 + b"]" * 10000 + b"}",
        "invalid JSON: nested deeper than 64 levels")
    add("not-object.json", b"[]\n", "a layout must be a JSON object")
    add("version-2.json", layout([q], version=2), "unsupported layout version 2 (expected 1)")
    add("version-string.json", layout([q], version="1"), "unsupported layout version \"1\"")
    add("version-2e32-plus-1.json", layout([q], version=2 ** 32 + 1), "unsupported layout version 4294967297")
    add("blocks-missing.json", {"version": 1, "instances": [q]}, "\"blocks\" (an object) missing")
    add("blocks-array.json", layout([q], blocks=["../baked/quad.bake.json"]), "\"blocks\" (an object) missing")
    add("instances-missing.json", {"version": 1, "blocks": {"quad": "../baked/quad.bake.json"}},
        "\"instances\" (an array) missing")
    add("instances-object.json", layout({"q0": q}), "\"instances\" (an array) missing")
    add("block-path-number.json", layout([q], blocks={"quad": 5}),
        "block \"quad\" must name its NAME.bake.json as a string")
    add("block-path-empty.json", layout([q], blocks={"quad": ""}), "block \"quad\" must name its NAME.bake.json")
    add("instance-not-object.json", layout([5]), "instance 0: must be an object")
    add("instance-block-missing.json", layout([{"name": "q0"}]), "instance 0 \"q0\": \"block\" (a string) missing")
    add("instance-block-number.json", layout([{"name": "q0", "block": 0}]), "\"block\" (a string) missing")
    add("unknown-block.json", layout([q, {"name": "w0", "block": "wal"}]),
        "instance 1 \"w0\": unknown block \"wal\" (not in \"blocks\")")
    add("name-empty.json", layout([{"name": "", "block": "quad"}]), "\"name\" must be a non-empty string")
    add("name-number.json", layout([{"name": 7, "block": "quad"}]), "\"name\" must be a non-empty string")
    add("duplicate-names.json", layout([q, {"name": "q0", "block": "quad", "translation": [2, 0, 0]}]),
        "instance 1 \"q0\": the name is used by an earlier instance")
    add("duplicate-default-name.json", layout([{"block": "quad"}, {"name": "quad-0", "block": "quad"}]),
        "instance 1 \"quad-0\": the name is used by an earlier instance")
    ident = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
    add("matrix-and-trs.json", layout([dict(q, matrix=ident, translation=[1, 0, 0])]),
        "\"matrix\" excludes \"translation\", \"rotation\" and \"scale\"")
    add("matrix-15-numbers.json", layout([dict(q, matrix=ident[:15])]), "\"matrix\" must be an array of 16 numbers")
    add("matrix-not-affine.json", layout([dict(q, matrix=ident[:3] + [1] + ident[4:])]), "\"matrix\" must be affine")
    add("matrix-singular.json", layout([dict(q, matrix=[0] * 15 + [1])]), "the transform is singular")
    add("matrix-not-numbers.json", layout([dict(q, matrix=["1"] + ident[1:])]), "\"matrix\" must hold numbers only")
    add("scale-zero.json", layout([dict(q, scale=[0, 1, 1])]), "instance 0 \"q0\": the transform is singular")
    add("scale-tiny.json", layout([dict(q, scale=[1e-20, 1, 1])]), "the transform is singular")
    add("translation-string.json", layout([dict(q, translation=["a", 0, 0])]),
        "\"translation\" must hold numbers only")
    add("translation-too-large.json", layout([dict(q, translation=[1e31, 0, 0])]),
        "the transform is not finite (or beyond 1e30)")
    # JSON has no infinity; a number beyond double's range is refused by the parser.
    add("translation-overflow.json",
        b'{"version": 1, "blocks": {"quad": "../baked/quad.bake.json"},\n'
        b' "instances": [{"name": "q0", "block": "quad", "translation": [1e999, 0, 0]}]}\n',
        "invalid JSON: [json.exception.out_of_range.406] number overflow parsing '1e999'")
    add("scale-beyond-1e30.json", layout([dict(q, scale=[1e300, 1, 1])]), "the transform is not finite (or beyond 1e30)")
    add("rotation-not-unit.json", layout([dict(q, rotation=[0, 0, 0, 2])]),
        "\"rotation\" is not a unit quaternion (length 2")
    add("rotation-zero.json", layout([dict(q, rotation=[0, 0, 0, 0])]), "is not a unit quaternion (length 0")
    add("rotation-3-numbers.json", layout([dict(q, rotation=[0, 0, 1])]), "\"rotation\" must be an array of 4 numbers")
    add("scale-nested.json", layout([dict(q, scale=[[1], 1, 1])]), "\"scale\" must hold numbers only")
    # Valid layouts whose blocks cannot be used: the layout reader accepts them, the assembly refuses.
    add("block-not-baked.json", layout([q], blocks={"quad": "../baked/missing.bake.json"}),
        "instance 0 \"q0\", block \"quad\": ", reader=False)
    add("block-is-not-a-report.json", layout([q], blocks={"quad": "../baked/quad.ao.exr"}),
        "invalid JSON", reader=False, names="quad.ao.exr")


def grid_cases(c):
    good = grid_exr()

    def add(name, data, message, command=INSPECT, **kw):
        c.add("grid/" + name, data, command, message, **kw)

    def attrs(**kw):
        return grid_attributes(**kw)

    add("empty.grid.exr", b"", "not a readable EXR file: the file has 0 bytes")
    add("not-an-exr.grid.exr", b"P6\n2 2\n255\n" + bytes(12), "not a readable EXR file: no OpenEXR magic number")
    add("version-3.grid.exr", grid_exr(version=3), "format version 3 (expected 2)")
    add("multi-part.grid.exr", grid_exr(version=2 | 0x1000), "multi-part files are not supported")
    add("deep.grid.exr", grid_exr(version=2 | 0x800), "deep files are not supported")
    header_end = good.index(b"aobake:version") + len(b"aobake:version\0string\0") + 4 + len(b"gen_malformed") + 1
    add("truncated-in-header.grid.exr", good[:300], "truncated in the header")
    add("truncated-offset-table.grid.exr", good[:header_end + 4],
        "truncated EXR: the offset table of 2 chunks needs 16 bytes after the header, the file has 4")
    add("truncated-pixels.grid.exr", good[:-10], "cannot read EXR")
    zipped = grid_exr(compression=ZIP_COMPRESSION)
    add("truncated-zip.grid.exr", zipped[:-6], "cannot read EXR")
    broken = bytearray(zipped)
    for i in range(len(broken) - 20, len(broken) - 4):
        broken[i] ^= 0x5A
    add("zip-corrupt.grid.exr", bytes(broken), "cannot read EXR")
    big = [("aobake:zz", "string", b"x" * 16)]
    lie = grid_exr(attrs=attrs() + big)
    at = lie.index(b"aobake:zz\0string\0") + len(b"aobake:zz\0string\0")
    lie = lie[:at] + struct.pack("<i", 0x7FFFFFF0) + lie[at + 4:]
    add("attribute-size-lie.grid.exr", lie, "header attribute aobake:zz (string): its size 2147483632 runs past the end")
    short = grid_exr(attrs=attrs(replace={"aobake:resolution": ("aobake:resolution", "v3i", struct.pack("<2i", 2, 2))}))
    add("attribute-size-wrong.grid.exr", short, "header attribute aobake:resolution (v3i): size 8, expected 12")
    preview = struct.pack("<II", 1000, 1000) + bytes(16)
    # A channel list whose size says more than its channels take: OpenEXR reads the list to its NUL and
    # then parses the rest of the declared value as another attribute, here one claiming 2 GiB.
    key = b"channels\0chlist\0"
    at = good.index(key) + len(key)
    n = struct.unpack("<i", good[at:at + 4])[0]
    fake = b"x\0zz\0" + struct.pack("<i", 0x7FFFFFF0)
    add("chlist-size-lie.grid.exr", good[:at] + struct.pack("<i", n + len(fake)) + good[at + 4:at + 4 + n] + fake +
        good[at + 4 + n:], "header attribute channels (chlist): the channel list ends 9 bytes before the attribute's size")
    add("preview-size-lie.grid.exr", grid_exr(attrs=attrs() + [("preview", "preview", preview)]),
        "header attribute preview (preview): 1000 x 1000 does not match its size")
    tiled = lambda **kw: exr_tiled(GRID_RES[0] * GRID_RES[2], GRID_RES[1], grid_planes(), grid_attributes(), **kw)
    add("tiled-tile-size-2e30.grid.exr", tiled(tile_size_field=(2 ** 30, 2 ** 30)), "Integer multiplication overflow")
    add("tiled-tile-size-4096.grid.exr", tiled(tile_size_field=(4096, 4096)), "implausible tile size 4096x4096")
    add("tiled-truncated.grid.exr", tiled()[:-40], "cannot read EXR")
    add("data-window-16384.grid.exr", grid_exr(data_window=(0, 0, 16383, 16383)),
        "implausible data window 16384x16384 with 4 channels for a file of")
    add("data-window-65536.grid.exr", grid_exr(data_window=(0, 0, 65535, 65535)),
        "implausible data window 65536x65536")
    add("data-window-inverted.grid.exr", grid_exr(data_window=(0, 0, -5, 1)), "cannot read EXR")
    add("data-window-int-overflow.grid.exr", grid_exr(data_window=(-2 ** 31, 0, 2 ** 31 - 1, 1)), "data window")
    # An EXR that is not a grid: `inspect` reads it as a plain image; as a baked block's grid it is refused.
    plain = exr(4, 2, {"A": [0.5] * 8}, [("aobake:version", "string", b"gen_malformed")])
    add("no-grid-attributes.grid.exr", plain,
        "not an aobake grid: header attribute aobake:resolution missing", command=GRID_ASSEMBLE)
    add("bounds-missing.grid.exr", grid_exr(attrs=attrs(drop=("aobake:bounds",))),
        "not an aobake grid: header attribute aobake:bounds missing")
    add("raysperpoint-missing.grid.exr", grid_exr(attrs=attrs(drop=("aobake:raysPerPoint",))),
        "header attribute aobake:raysPerPoint missing")
    add("resolution-v3f.grid.exr",
        grid_exr(attrs=attrs(replace={"aobake:resolution": ("aobake:resolution", "v3f", f32(2, 2, 2))})),
        "header attribute aobake:resolution has the wrong type (expected v3i)")
    add("distance-int.grid.exr",
        grid_exr(attrs=attrs(replace={"aobake:distance": ("aobake:distance", "int", struct.pack("<i", 1))})),
        "header attribute aobake:distance has the wrong type (expected float)")
    add("am-string.grid.exr",
        grid_exr(attrs=attrs(replace={"aobake:Am": ("aobake:Am", "string", b"0.5")})),
        "header attribute aobake:Am has the wrong type (expected float)")
    add("resolution-mismatch.grid.exr", grid_exr(attrs=attrs(res=(3, 2, 2))),
        "image is 4 x 2 but aobake:resolution needs 6 x 2")
    add("resolution-zero.grid.exr", grid_exr(attrs=attrs(res=(0, 2, 2))), "aobake:resolution (0, 2, 2) is out of range")
    add("resolution-huge.grid.exr", grid_exr(attrs=attrs(res=(5000, 2, 2))),
        "aobake:resolution (5000, 2, 2) is out of range")
    add("resolution-negative.grid.exr", grid_exr(attrs=attrs(res=(-2, 2, -2))), "is out of range")
    planes = grid_planes()
    planes["A"][1] = float("nan")
    add("a-nan.grid.exr", grid_exr(planes=planes), "A at grid point (1, 0, 0) is nan, outside [0, 1]")
    planes = grid_planes()
    planes["A"][2] = 1.5
    add("a-above-one.grid.exr", grid_exr(planes=planes), "A at grid point (0, 0, 1) is 1.500000, outside [0, 1]")
    planes = grid_planes()
    planes["A"][5] = -0.25
    add("a-negative.grid.exr", grid_exr(planes=planes), "is -0.250000, outside [0, 1]")
    planes = grid_planes()
    planes["Y"][3] = float("inf")
    add("direction-inf.grid.exr", grid_exr(planes=planes), "direction at grid point (1, 0, 1) is not finite")
    add("am-one.grid.exr", grid_exr(attrs=attrs(replace={"aobake:Am": ("aobake:Am", "float", f32(1.0))})),
        "aobake:Am must be in [0, 1)")
    add("am-nan.grid.exr", grid_exr(attrs=attrs(replace={"aobake:Am": ("aobake:Am", "float", f32(float("nan")))})),
        "aobake:Am must be in [0, 1)")
    add("distance-zero.grid.exr",
        grid_exr(attrs=attrs(replace={"aobake:distance": ("aobake:distance", "float", f32(0.0))})),
        "aobake:distance must be > 0")
    add("bounds-inverted.grid.exr",
        grid_exr(attrs=attrs(replace={"aobake:bounds": ("aobake:bounds", "box3f", f32(1, 1, 1, -1, 0, -1))})),
        "aobake:bounds is empty or not finite")
    add("bounds-nan.grid.exr",
        grid_exr(attrs=attrs(replace={"aobake:bounds": ("aobake:bounds", "box3f", f32(-1, 0, -1, float("nan"), 1, 1))})),
        "aobake:bounds is empty or not finite")
    add("raysperpoint-negative.grid.exr",
        grid_exr(attrs=attrs(replace={"aobake:raysPerPoint": ("aobake:raysPerPoint", "int", struct.pack("<i", -5))})),
        "aobake:raysPerPoint must be >= 0")
    planes = grid_planes()
    del planes["Y"], planes["Z"]
    add("x-without-y-z.grid.exr", grid_exr(planes=planes), "channels X, Y, Z must come together")
    planes = grid_planes()
    del planes["A"]
    add("channel-a-missing.grid.exr", grid_exr(planes=planes), "channel A missing")
    # The same readers behind the assembly: a baked block whose grid is broken.
    c.add("grid/a-nan.grid.exr", None, GRID_ASSEMBLE, "A at grid point (1, 0, 0) is nan")
    c.add("grid/resolution-mismatch.grid.exr", None, GRID_ASSEMBLE, "image is 4 x 2 but aobake:resolution needs 6 x 2")
    c.add("grid/truncated-zip.grid.exr", None, GRID_ASSEMBLE, "cannot read EXR")


def valid_files(c):
    """The valid files the mutations start from (tests check they read), and outside.bin for the URI cases."""
    c.write(os.path.join(MALFORMED, "valid", "quad.gltf"), dumps(quad_gltf()))
    c.write(os.path.join(MALFORMED, "valid", "quad.glb"), glb(dumps(quad_gltf(uri="")), quad_bin()))
    c.write(os.path.join(MALFORMED, "valid", "quad.grid.exr"), grid_exr())
    c.write(os.path.join(MALFORMED, "valid", "quad-zip.grid.exr"), grid_exr(compression=ZIP_COMPRESSION))
    c.write(os.path.join(MALFORMED, "valid", "level.json"),
            dumps(layout([{"name": "q0", "block": "quad"},
                          {"name": "q1", "block": "quad", "translation": [0, 1, 0], "rotation": [1, 0, 0, 0]}])))
    c.write(os.path.join(MALFORMED, "outside.bin"), quad_bin())


def seed_corpora(c):
    """Small valid inputs for the fuzzers (tests/fuzz/corpus/KIND/), each exercising other reader paths;
    scripts/fuzz.sh adds tests/malformed/ as further seeds."""
    s = lambda kind, name, data: c.write(os.path.join(CORPUS, kind, name), data)
    s("gltf", "quad.gltf", dumps(quad_gltf()))
    s("gltf", "quad.glb", glb(dumps(quad_gltf(uri="")), quad_bin()))
    j = quad_gltf()
    j["meshes"][0]["primitives"][0]["attributes"].pop("NORMAL")
    s("gltf", "quad-no-normals.gltf", dumps(j))
    j = quad_gltf()
    j["meshes"][0]["primitives"][0]["mode"] = 5
    j["accessors"][3]["count"] = 4
    s("gltf", "quad-strip.gltf", dumps(j))
    j = quad_gltf()
    j["meshes"][0]["primitives"][0].pop("indices")
    j["meshes"][0]["primitives"][0]["mode"] = 6
    s("gltf", "quad-fan.gltf", dumps(j))
    j = quad_gltf()
    j["accessors"][0]["sparse"] = {"count": 2, "indices": {"bufferView": 3, "componentType": 5123},
                                   "values": {"bufferView": 0}}
    s("gltf", "quad-sparse.gltf", dumps(j))
    j = quad_gltf()
    j["nodes"] = [{"translation": [1, 2, 3], "rotation": [0, 0.7071068, 0, 0.7071068], "children": [1]},
                  {"matrix": [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1], "mesh": 0}]
    s("gltf", "quad-nodes.gltf", dumps(j))
    j = quad_gltf()
    inst = f32(0, 0, 0, 2, 0, 0)
    b = quad_bin() + inst
    j["buffers"][0] = {"byteLength": len(b), "uri": data_uri(b)}
    j["bufferViews"].append({"buffer": 0, "byteOffset": 140, "byteLength": 24})
    j["accessors"].append({"bufferView": 4, "componentType": 5126, "count": 2, "type": "VEC3"})
    j["extensionsUsed"] = ["EXT_mesh_gpu_instancing"]
    j["nodes"][0]["extensions"] = {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 4}}}
    s("gltf", "quad-instanced.gltf", dumps(j))
    # KHR_mesh_quantization: normalized unsigned-byte UVs, interleaved with the positions' stride.
    j = quad_gltf()
    uv8 = bytes([25, 25, 230, 25, 230, 230, 25, 230])
    b = quad_bin() + uv8
    j["buffers"][0] = {"byteLength": len(b), "uri": data_uri(b)}
    j["bufferViews"].append({"buffer": 0, "byteOffset": 140, "byteLength": 8})
    j["accessors"][2] = {"bufferView": 4, "componentType": 5121, "normalized": True, "count": 4, "type": "VEC2"}
    j["extensionsUsed"] = j["extensionsRequired"] = ["KHR_mesh_quantization"]
    j["materials"] = [{"occlusionTexture": {"index": 0, "extensions": {
        "KHR_texture_transform": {"offset": [0.1, 0], "scale": [0.5, 0.5], "rotation": 0.1}}}}]
    j["meshes"][0]["primitives"][0]["material"] = 0
    j["textures"] = [{}]
    s("gltf", "quad-quantized.gltf", dumps(j))
    # A texCoord of 1e300 in KHR_texture_transform: not an index, so the transform applies to no UV set
    # (it once went through Value::GetNumberAsInt, undefined behaviour that UBSan reports).
    j["materials"][0]["occlusionTexture"]["extensions"]["KHR_texture_transform"]["texCoord"] = 1e300
    s("gltf", "texcoord-1e300.gltf", dumps(j))

    # Morph targets at the node's default weights, and a skinned quad in its rest pose (two joints, inverse
    # bind matrices, unsigned-byte JOINTS_0, weights that sum to 0.5), each after the quad's 140 bytes.
    j = quad_gltf()
    extra = f32(*([0, 2, 0] * 4)) + f32(1, 0, 0, *([0] * 9))
    b = quad_bin() + extra
    j["buffers"][0] = {"byteLength": len(b), "uri": data_uri(b)}
    j["bufferViews"] += [{"buffer": 0, "byteOffset": 140, "byteLength": 48},
                         {"buffer": 0, "byteOffset": 188, "byteLength": 48}]
    j["accessors"] += [{"bufferView": 4, "componentType": 5126, "count": 4, "type": "VEC3",
                        "min": [0, 2, 0], "max": [0, 2, 0]},
                       {"bufferView": 5, "componentType": 5126, "count": 4, "type": "VEC3",
                        "min": [0, 0, 0], "max": [1, 0, 0]}]
    j["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": 4}, {"POSITION": 5, "NORMAL": 5}]
    j["meshes"][0]["weights"] = [0.5, 0]
    j["nodes"][0]["weights"] = [0.25, 1]
    s("gltf", "quad-morph.gltf", dumps(j))
    j = quad_gltf()
    ibm = f32(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -4, 0, 1)
    weights = f32(1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0.25, 0.25, 0, 0)
    joints = bytes([0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0])
    b = quad_bin() + ibm + weights + joints
    j["buffers"][0] = {"byteLength": len(b), "uri": data_uri(b)}
    j["bufferViews"] += [{"buffer": 0, "byteOffset": 140, "byteLength": 128},
                         {"buffer": 0, "byteOffset": 268, "byteLength": 64},
                         {"buffer": 0, "byteOffset": 332, "byteLength": 16}]
    j["accessors"] += [{"bufferView": 4, "componentType": 5126, "count": 2, "type": "MAT4"},
                       {"bufferView": 5, "componentType": 5126, "count": 4, "type": "VEC4"},
                       {"bufferView": 6, "componentType": 5121, "count": 4, "type": "VEC4"}]
    j["meshes"][0]["primitives"][0]["attributes"].update({"WEIGHTS_0": 5, "JOINTS_0": 6})
    j["nodes"] = [{"mesh": 0, "skin": 0, "translation": [100, 0, 0]},
                  {"name": "root", "translation": [0, 3, 0], "scale": [-1, 1, 1], "children": [2]},
                  {"name": "tip", "translation": [0, 1, 0]}]
    j["scenes"] = [{"nodes": [0, 1]}]
    j["skins"] = [{"joints": [1, 2], "inverseBindMatrices": 4}]
    s("gltf", "quad-skinned.gltf", dumps(j))

    s("layout", "level.json", dumps(layout([{"name": "q0", "block": "quad"},
                                            {"name": "q1", "block": "quad", "translation": [2, 0, 0],
                                             "rotation": [0, 0.7071068, 0, 0.7071068], "scale": [1, 2, 1]}])))
    s("layout", "matrix.json", dumps(layout([{"block": "quad", "matrix": [
        -1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 0, 1e6, 1]}])))
    s("layout", "empty.json", dumps(layout([], blocks={})))
    s("layout", "two-blocks.json", dumps(layout(
        [{"block": "a"}, {"block": "b", "translation": [0, 3, 0]}, {"block": "a", "name": "third"}],
        blocks={"a": "a.bake.json", "b": "sub/b.bake.json"})))

    s("grid", "quad.grid.exr", grid_exr())
    s("grid", "quad-zip.grid.exr", grid_exr(compression=ZIP_COMPRESSION))
    s("grid", "quad-no-direction.grid.exr", grid_exr(planes=grid_planes(direction=False)))
    s("grid", "quad-tiled.grid.exr", exr_tiled(GRID_RES[0] * GRID_RES[2], GRID_RES[1], grid_planes(), grid_attributes()))


# Inputs the fuzzers found (tests/malformed/crashes/, committed as found, not generated): what each
# must give. tests/test_malformed.cpp also has a regression test per file, named after what it pins.
CRASHES = [
    ("crashes/gltf-json-number-overflow.gltf", BAKE, "invalid JSON: [json.exception.out_of_range.406] number overflow"),
]


def crash_cases(c):
    for rel, command, message in CRASHES:
        c.add(rel, None, command, message)


GENERATED = ("gltf", "glb", "layout", "grid", "valid", "expected.json", "outside.bin")


def generate(out):
    c = Corpus(out)
    valid_files(c)
    gltf_cases(c)
    glb_cases(c)
    layout_cases(c)
    grid_cases(c)
    crash_cases(c)
    seed_corpora(c)
    doc = ("Generated by scripts/gen_malformed.py; do not edit by hand. Per case: the command that reads "
           "the file ({FILE}: the file, {OUT}: a fresh output folder, {GRID_LAYOUT}: a layout whose one baked "
           "block has the file as its grid), the exit code, a substring of the one error line, the file name "
           "that line names, and whether the reader's from-memory entry point itself refuses the file.")
    c.write(os.path.join(MALFORMED, "expected.json"), dumps({"_doc": doc, "cases": c.cases}))
    return c


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--check", action="store_true", help="compare a fresh generation with the committed files")
    args = ap.parse_args()
    if not args.check:
        shutil.rmtree(os.path.join(REPO, CORPUS), ignore_errors=True)
        for g in GENERATED:  # not crashes/: those are the fuzzers' findings
            p = os.path.join(REPO, MALFORMED, g)
            if os.path.isdir(p):
                shutil.rmtree(p)
            elif os.path.exists(p):
                os.remove(p)
        c = generate(REPO)
        kinds = {}
        for case in c.cases:
            kinds[case["file"].split("/")[0]] = kinds.get(case["file"].split("/")[0], set()) | {case["file"]}
        print("gen_malformed: %d cases (%s)" % (len(c.cases), ", ".join(
            "%s %d files" % (k, len(v)) for k, v in sorted(kinds.items()))))
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        generate(tmp)
        bad = []
        for d in (MALFORMED, CORPUS):
            for root, _, files in os.walk(os.path.join(tmp, d)):
                for f in files:
                    rel = os.path.relpath(os.path.join(root, f), tmp)
                    mine = os.path.join(REPO, rel)
                    if not os.path.exists(mine) or not filecmp.cmp(os.path.join(tmp, rel), mine, shallow=False):
                        bad.append(rel)
            for root, _, files in os.walk(os.path.join(REPO, d)):
                for f in files:
                    rel = os.path.relpath(os.path.join(root, f), REPO)
                    if rel.startswith(os.path.join(MALFORMED, "crashes")):
                        continue
                    if not os.path.exists(os.path.join(tmp, rel)):
                        bad.append(rel + " (not generated)")
        for b in bad:
            print("gen_malformed --check: differs: " + b, file=sys.stderr)
        if bad:
            return 1
        print("gen_malformed --check: identical")
        return 0


if __name__ == "__main__":
    sys.exit(main())
