#!/usr/bin/env python3
"""Generate aobake's sample modular kit: one glTF 2.0 binary (.glb) per building block.

Usage:
  scripts/gen_kit.py [--out samples/kit]   write the kit (and its README.md), verifying every mesh
  scripts/gen_kit.py --check               regenerate into a temporary folder, compare bytes with
                                           samples/kit (exit 1 on any difference)

Python 3 standard library only. The output is byte-identical on every run: no timestamps, float32
values packed with struct, JSON with sorted keys, deterministic packing.

Conventions (the layouts in samples/layouts and the C++ side rely on them)
--------------------------------------------------------------------------
- Metres, +Y up, right-handed, glTF front faces counter-clockwise. Every block's origin is its pivot;
  no node transforms (one node, one mesh, one primitive, one material per file).
- Grid: TILE = 4 m. A floor tile's walking surface is y = 0, its slab is y in [-0.2, 0], x and z in
  [-2, 2]: a tile at grid cell (i, j) is placed at translation (4i, 0, 4j).
- Ceiling tile: same footprint, slab y in [0, 0.2] (underside at y = 0 of its own space); place it at
  y = WALL_HEIGHT (3 m) so its underside rests on the wall tops.
- Walls: 3 m high, 0.2 m thick, standing on y = 0, lying along x, centred on the tile edge (z in
  [-0.1, 0.1]). A wall *module* is 4 m long, made of a 3.8 m panel (x in [-1.9, 1.9]) plus one
  0.2 x 0.2 m corner post (`wall_corner`) at every grid vertex that a wall touches. Posts make straight
  runs, L corners, T and X junctions all close without any interpenetration (a 4 m panel centred on the
  edge would overlap its perpendicular neighbour by 0.1 x 0.1 m at every corner).
  An edge along x at z = 4j + 2 takes a wall at translation (4i, 0, 4j + 2), identity rotation; an edge
  along z at x = 4i + 2 takes translation (4i + 2, 0, 4j) and rotation 90 deg about +Y, quaternion
  [0, 0.70710678, 0, 0.70710678]. A post at the grid vertex (x, z) = (4i - 2, 4j - 2) is translated there.
- wall_door: a wall panel with a 1.2 m x 2.2 m doorway (x in [-0.6, 0.6], y in [0, 2.2]).
- arch: a wall panel with a round-topped opening 1.6 m wide: straight jambs up to y = 1.6, then a
  semicircle of radius 0.8 (16 segments) up to y = 2.4. Its inner surface (jambs and curve) is one
  smooth-shaded strip.
- pillar: free-standing column for a grid vertex or a room: 0.4 x 0.4 m shaft with a 0.6 x 0.6 x 0.2 m
  base and capital, y in [0, 3].
- stairs: 16 steps (riser 0.1875 m, tread 0.25 m) filling a tile 3.8 m wide (x in [-1.9, 1.9], so it
  fits between the side walls) and 4 m deep (z in [-2, 2]), rising from y = 0 to the wall height 3 m.
  The bottom step is at z = +2 (front, facing +z); it ascends toward -z. Solid underneath.
- Props stand on y = 0, centred on x = z = 0: crate 1 m cube; barrel radius 0.4, height 1, 24 segments;
  table 1.6 x 0.9 m top (y in [0.70, 0.75]) on four 0.08 m legs.

Meshes: closed 2-manifold solids (every undirected edge used by exactly two triangles, each directed edge
once, outward-facing), flat normals with vertices split at hard edges, smooth normals across the barrel's
side and the arch's inner strip. One material each (pbrMetallicRoughness, distinct baseColorFactor,
metallic 0, roughness 0.8, single-sided).

TEXCOORD_0 is a lightmap-style layout built by construction: every planar face (a connected coplanar
region) or smooth patch is one chart, unfolded at its true size so the texel density is the same for all
charts of a block (UV area / world area is constant), packed into [0,1]^2 by a deterministic skyline
packer with UV_PADDING (18/1024) between charts and UV_BORDER (9/1024) from the square's border: 18 and 9
texels at 1024x1024, 9 and 4.5 at 512x512, enough for an 8-texel gutter at 1024 (4 at 512). All charts
keep the same handedness (no mirroring): viewed from the front, a chart's "up" is -v (glTF's v points down).
"""

import argparse
import filecmp
import json
import math
import os
import shutil
import struct
import sys
import tempfile
from collections import defaultdict

GENERATOR = "aobake gen_kit.py"
TILE = 4.0             # grid pitch (m)
WALL_HEIGHT = 3.0      # walls, posts, pillars, stairs rise (m)
WALL_THICKNESS = 0.2   # walls and posts (m)
PANEL_HALF = 1.9       # wall panels: x in [-1.9, 1.9] (3.8 m + one 0.2 m post = 4 m module)
SLAB = 0.2             # floor / ceiling thickness (m)
UV_PADDING = 18.0 / 1024.0   # between charts, in UV units (requirement: >= 16/1024)
UV_BORDER = 9.0 / 1024.0     # from the [0,1] border (requirement: >= 8/1024)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_OUT = os.path.join(REPO, "samples", "kit")


def f32(x):
    """Round a Python float to the nearest float32 (what the file stores)."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def clean(x):
    """Snap trig round-off (cos(pi/2) = 6e-17) to exact zero so symmetric points stay symmetric."""
    return 0.0 if abs(x) < 1e-12 else x


def sub(a, b):
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def normalize(a):
    n = math.sqrt(dot(a, a))
    return (a[0] / n, a[1] / n, a[2] / n)


# Chart bases for axis-aligned faces: normal -> (e_s, e_t) with e_s x e_t = normal, e_t "up" where possible.
AXIS_BASIS = {
    (0, 1, 0): ((1, 0, 0), (0, 0, -1)),
    (0, -1, 0): ((1, 0, 0), (0, 0, 1)),
    (0, 0, 1): ((1, 0, 0), (0, 1, 0)),
    (0, 0, -1): ((-1, 0, 0), (0, 1, 0)),
    (1, 0, 0): ((0, 0, -1), (0, 1, 0)),
    (-1, 0, 0): ((0, 0, 1), (0, 1, 0)),
}
for _n, (_s, _t) in AXIS_BASIS.items():
    assert cross(_s, _t) == _n


class Chart:
    """One UV chart: triangles whose vertices carry position, normal and chart coordinates (s, t) in
    metres (true size, right-handed in the surface: e_s x e_t = outward normal)."""

    def __init__(self, label):
        self.label = label
        self.tris = []  # [((p, n, st), (p, n, st), (p, n, st))]

    def add(self, verts, facing):
        """Add a triangle; its winding is flipped if needed so that its front faces `facing`."""
        a, b, c = verts
        g = cross(sub(b[0], a[0]), sub(c[0], a[0]))
        d = dot(g, facing)
        if abs(d) < 1e-12:
            raise ValueError("%s: degenerate triangle or facing perpendicular to it" % self.label)
        if d < 0:
            b, c = c, b
        self.tris.append((a, b, c))

    def add_planar(self, pts, normal):
        """Fan-free: pts is a convex quad or a triangle (3D), flat normal `normal` (axis-aligned)."""
        es, et = AXIS_BASIS[normal]
        vs = [(p, normal, (dot(p, es), dot(p, et))) for p in pts]
        self.add((vs[0], vs[1], vs[2]), normal)
        if len(vs) == 4:
            self.add((vs[0], vs[2], vs[3]), normal)


class Block:
    def __init__(self, name, color, description, placement):
        self.name = name
        self.color = color
        self.description = description
        self.placement = placement
        self.charts = []
        self.boxes = []  # solid boxes of the lattice-built blocks (documentation / collision)


# ----------------------------------------------------------------------------------------------------
# Geometry builders
# ----------------------------------------------------------------------------------------------------

def lattice_charts(boxes, label, splits=None):
    """Boundary of a union of axis-aligned boxes, on the lattice of all box coordinates.

    Every boundary cell face becomes a quad of that global lattice, so faces that meet along an edge split
    it at the same vertices: no T-junctions, the mesh is closed by construction (as long as no two cells
    touch along an edge only, which the closedness check would catch). Each connected coplanar region of
    quads with the same outward normal is one chart, except that `splits` ({axis: [coordinate]}) cuts
    charts along those lattice planes (long thin faces in pieces pack far better)."""
    splits = splits or {}
    coords = [sorted({b[0][a] for b in boxes} | {b[1][a] for b in boxes} | set(splits.get(a, ())))
              for a in range(3)]
    n = [len(c) - 1 for c in coords]
    centre = [[(c[i] + c[i + 1]) * 0.5 for i in range(len(c) - 1)] for c in coords]

    def inside(p):
        return any(all(b[0][a] < p[a] < b[1][a] for a in range(3)) for b in boxes)

    filled = set()
    for i in range(n[0]):
        for j in range(n[1]):
            for k in range(n[2]):
                if inside((centre[0][i], centre[1][j], centre[2][k])):
                    filled.add((i, j, k))

    groups = defaultdict(list)  # (axis, sign, plane index) -> in-plane cells (u, v) of the other axes
    for cell in sorted(filled):
        for axis in range(3):
            for sign in (-1, 1):
                nb = list(cell)
                nb[axis] += sign
                if tuple(nb) in filled:
                    continue
                plane = cell[axis] + (1 if sign > 0 else 0)
                others = [a for a in range(3) if a != axis]
                groups[(axis, sign, plane)].append((cell[others[0]], cell[others[1]]))

    charts = []
    for key in sorted(groups):
        axis, sign, plane = key
        others = [a for a in range(3) if a != axis]
        normal = [0, 0, 0]
        normal[axis] = sign
        normal = tuple(normal)
        cells = set(groups[key])
        seen = set()
        for start in sorted(cells):
            if start in seen:
                continue
            comp, stack = [], [start]
            seen.add(start)
            while stack:
                c = stack.pop()
                comp.append(c)
                for d in ((1, 0), (-1, 0), (0, 1), (0, -1)):
                    nc = (c[0] + d[0], c[1] + d[1])
                    ax = others[0] if d[0] else others[1]
                    crossing = coords[ax][max(c[0], nc[0]) if d[0] else max(c[1], nc[1])]
                    if crossing in splits.get(ax, ()):
                        continue
                    if nc in cells and nc not in seen:
                        seen.add(nc)
                        stack.append(nc)
            chart = Chart("%s face axis %d sign %+d plane %d" % (label, axis, sign, plane))
            for (u, v) in sorted(comp):
                corners = []
                for (du, dv) in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    p = [0.0, 0.0, 0.0]
                    p[axis] = coords[axis][plane]
                    p[others[0]] = coords[others[0]][u + du]
                    p[others[1]] = coords[others[1]][v + dv]
                    corners.append(tuple(p))
                chart.add_planar(corners, normal)
            charts.append(chart)
    return charts


def ear_clip(pts):
    """Triangulate a simple counter-clockwise polygon (2D). Clips only strictly convex ears with no other
    vertex in the closed ear, choosing the ear with the largest minimum angle (deterministic)."""
    def area2(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    def in_closed(p, a, b, c):
        return area2(a, b, p) >= -1e-12 and area2(b, c, p) >= -1e-12 and area2(c, a, p) >= -1e-12

    def min_angle(a, b, c):
        def ang(p, q, r):
            v1 = (q[0] - p[0], q[1] - p[1])
            v2 = (r[0] - p[0], r[1] - p[1])
            return math.atan2(abs(v1[0] * v2[1] - v1[1] * v2[0]), v1[0] * v2[0] + v1[1] * v2[1])
        return min(ang(a, b, c), ang(b, c, a), ang(c, a, b))

    idx = list(range(len(pts)))
    tris = []
    while len(idx) > 3:
        best = None
        m = len(idx)
        for k in range(m):
            ia, ib, ic = idx[k - 1], idx[k], idx[(k + 1) % m]
            a, b, c = pts[ia], pts[ib], pts[ic]
            if area2(a, b, c) <= 1e-12:
                continue
            if any(in_closed(pts[o], a, b, c) for o in idx if o not in (ia, ib, ic)):
                continue
            q = min_angle(a, b, c)
            if best is None or q > best[0] + 1e-12:
                best = (q, k)
        if best is None:
            raise ValueError("ear clipping failed")
        k = best[1]
        tris.append((idx[k - 1], idx[k], idx[(k + 1) % m]))
        idx.pop(k)
    assert area2(pts[idx[0]], pts[idx[1]], pts[idx[2]]) > 1e-12
    tris.append(tuple(idx))
    return tris


def box(lo, hi):
    return (tuple(lo), tuple(hi))


def block_from_boxes(block, boxes, splits=None):
    block.boxes = boxes
    block.charts = lattice_charts(boxes, block.name, splits)
    return block


def build_arch():
    b = Block("arch", (0.68, 0.64, 0.56),
              "wall panel with a round-topped opening 1.6 m wide, jambs to y = 1.6, semicircle r = 0.8 "
              "(16 segments) to y = 2.4",
              "like wall: edge along x, centred on the tile edge")
    hw, ht, hz = PANEL_HALF, WALL_HEIGHT, WALL_THICKNESS / 2
    r, yc, segs = 0.8, 1.6, 16
    # Opening outline (x, y) from the bottom of the left jamb, up, over the arc, down the right jamb.
    path = [(-r, 0.0)]
    normals = [(1.0, 0.0, 0.0)]
    for k in range(segs + 1):
        th = math.pi * (1.0 - k / segs)
        c, s = clean(math.cos(th)), clean(math.sin(th))
        if k == 0:
            c, s = -1.0, 0.0
        if k == segs:
            c, s = 1.0, 0.0
        if k == segs // 2:
            c, s = 0.0, 1.0
        path.append((r * c, yc + r * s))
        normals.append((-c, -s, 0.0))  # smooth normal, pointing into the opening
    path.append((r, 0.0))
    normals.append((-1.0, 0.0, 0.0))

    # Front (z = +hz) and back (z = -hz): the U-shaped outline, counter-clockwise seen from +z.
    outline = [(-hw, 0.0)] + path + [(hw, 0.0), (hw, ht), (-hw, ht)]
    tri_idx = ear_clip(outline)
    for zsign in (1, -1):
        normal = (0, 0, zsign)
        es, et = AXIS_BASIS[normal]
        ch = Chart("arch %s" % ("front" if zsign > 0 else "back"))
        for t in tri_idx:
            vs = []
            for i in t:
                p = (outline[i][0], outline[i][1], zsign * hz)
                vs.append((p, normal, (dot(p, es), dot(p, et))))
            ch.add(tuple(vs), normal)
        b.charts.append(ch)

    # Flat sides: top, the two bottoms, the two ends.
    def quad_chart(label, pts, normal):
        ch = Chart("arch " + label)
        ch.add_planar(pts, normal)
        b.charts.append(ch)

    quad_chart("top", [(-hw, ht, -hz), (hw, ht, -hz), (hw, ht, hz), (-hw, ht, hz)], (0, 1, 0))
    quad_chart("bottom left", [(-hw, 0, -hz), (-r, 0, -hz), (-r, 0, hz), (-hw, 0, hz)], (0, -1, 0))
    quad_chart("bottom right", [(r, 0, -hz), (hw, 0, -hz), (hw, 0, hz), (r, 0, hz)], (0, -1, 0))
    quad_chart("end -x", [(-hw, 0, -hz), (-hw, ht, -hz), (-hw, ht, hz), (-hw, 0, hz)], (-1, 0, 0))
    quad_chart("end +x", [(hw, 0, -hz), (hw, ht, -hz), (hw, ht, hz), (hw, 0, hz)], (1, 0, 0))

    # Inner strip (jambs + intrados), smooth. Chart coordinates: s = -z, t = length along the path (chord
    # lengths, so UV area matches the flat triangles exactly); e_s x e_t = normal all along.
    ch = Chart("arch inner strip")
    tpos = [0.0]
    for k in range(1, len(path)):
        tpos.append(tpos[-1] + math.hypot(path[k][0] - path[k - 1][0], path[k][1] - path[k - 1][1]))
    for k in range(len(path) - 1):
        vs = []
        for (kk, z) in ((k, -hz), (k + 1, -hz), (k + 1, hz), (k, hz)):
            p = (path[kk][0], path[kk][1], z)
            vs.append((p, normals[kk], (-z, tpos[kk])))
        facing = normalize(tuple(normals[k][a] + normals[k + 1][a] for a in range(3)))
        ch.add((vs[0], vs[1], vs[2]), facing)
        ch.add((vs[0], vs[2], vs[3]), facing)
    b.charts.append(ch)
    b.boxes = [box((-hw, 0, -hz), (-r, ht, hz)), box((r, 0, -hz), (hw, ht, hz)),
               box((-r, yc, -hz), (r, ht, hz))]  # conservative (covers the curve)
    return b


def build_barrel():
    b = Block("barrel", (0.45, 0.27, 0.14), "cylinder r = 0.4, h = 1, 24 segments, with caps",
              "stands on y = 0, axis along y through x = z = 0")
    r, h, segs = 0.4, 1.0, 24
    ring = []
    for k in range(segs):
        th = 2.0 * math.pi * k / segs
        ring.append((clean(r * math.cos(th)), clean(r * math.sin(th))))
    chord = 2.0 * r * math.sin(math.pi / segs)
    side = Chart("barrel side")
    for k in range(segs):
        vs = []
        for (kk, y) in ((k, 0.0), (k + 1, 0.0), (k + 1, h), (k, h)):
            x, z = ring[kk % segs]
            th = 2.0 * math.pi * kk / segs
            n = (clean(math.cos(th)), 0.0, clean(math.sin(th)))
            # e_t = +y, e_s = y x n = direction of decreasing angle: s = -arc (chord) length
            vs.append(((x, y, z), n, (-kk * chord, y)))
        th = 2.0 * math.pi * (k + 0.5) / segs
        facing = (math.cos(th), 0.0, math.sin(th))
        side.add((vs[0], vs[1], vs[2]), facing)
        side.add((vs[0], vs[2], vs[3]), facing)
    b.charts.append(side)
    for (y, normal) in ((h, (0, 1, 0)), (0.0, (0, -1, 0))):
        es, et = AXIS_BASIS[normal]
        cap = Chart("barrel cap y=%g" % y)
        c = (0.0, y, 0.0)
        for k in range(segs):
            p0 = (ring[k][0], y, ring[k][1])
            p1 = (ring[(k + 1) % segs][0], y, ring[(k + 1) % segs][1])
            vs = tuple((p, normal, (dot(p, es), dot(p, et))) for p in (c, p0, p1))
            cap.add(vs, normal)
        b.charts.append(cap)
    b.boxes = [box((-r, 0, -r), (r, h, r))]
    return b


def build_blocks():
    hw, ht, hz = PANEL_HALF, WALL_HEIGHT, WALL_THICKNESS / 2
    blocks = []
    blocks.append(block_from_boxes(
        Block("floor", (0.52, 0.50, 0.47), "floor tile 4 x 4 m, slab 0.2 m below the walking surface",
              "walking surface y = 0, footprint x, z in [-2, 2]; cell (i, j) at (4i, 0, 4j)"),
        [box((-2, -SLAB, -2), (2, 0, 2))]))
    blocks.append(block_from_boxes(
        Block("ceiling", (0.62, 0.62, 0.66), "ceiling tile 4 x 4 m, slab 0.2 m above its underside",
              "underside y = 0; place at y = 3 (wall height) over cell (i, j): (4i, 3, 4j)"),
        [box((-2, 0, -2), (2, SLAB, 2))]))
    blocks.append(block_from_boxes(
        Block("wall", (0.78, 0.72, 0.62), "wall panel 3.8 x 3 x 0.2 m",
              "along x, centred on the tile edge; posts (wall_corner) fill the grid vertices"),
        [box((-hw, 0, -hz), (hw, ht, hz))]))
    blocks.append(block_from_boxes(
        Block("wall_door", (0.70, 0.60, 0.48), "wall panel with a doorway 1.2 m wide, 2.2 m high",
              "like wall"),
        [box((-hw, 0, -hz), (-0.6, ht, hz)), box((0.6, 0, -hz), (hw, ht, hz)),
         box((-0.6, 2.2, -hz), (0.6, ht, hz))]))
    blocks.append(block_from_boxes(
        Block("wall_corner", (0.46, 0.44, 0.43), "corner post 0.2 x 0.2 x 3 m",
              "at every grid vertex (4i - 2, 0, 4j - 2) that a wall, door or arch touches"),
        [box((-hz, 0, -hz), (hz, ht, hz))], splits={1: [ht / 2]}))
    blocks.append(block_from_boxes(
        Block("pillar", (0.82, 0.80, 0.74), "column: 0.4 x 0.4 m shaft, 0.6 x 0.6 x 0.2 m base and capital",
              "stands on y = 0, centred on x = z = 0 (e.g. on an interior grid vertex of a room)"),
        [box((-0.3, 0, -0.3), (0.3, 0.2, 0.3)), box((-0.2, 0.2, -0.2), (0.2, ht - 0.2, 0.2)),
         box((-0.3, ht - 0.2, -0.3), (0.3, ht, 0.3))]))
    blocks.append(build_arch())
    steps, rise, run = 16, WALL_HEIGHT / 16, TILE / 16
    blocks.append(block_from_boxes(
        Block("stairs", (0.60, 0.53, 0.45),
              "16 steps, riser 0.1875 m, tread 0.25 m, 3.8 m wide, rising 3 m over the 4 m tile, solid",
              "fills a tile between its side walls; bottom step at z = +2 (front), ascends toward -z "
              "to y = 3; rotate about Y for other directions"),
        [box((-hw, 0, 2 - run * (i + 1)), (hw, rise * (i + 1), 2 - run * i)) for i in range(steps)]))
    blocks.append(block_from_boxes(
        Block("crate", (0.66, 0.47, 0.26), "crate, 1 m cube", "stands on y = 0, centred on x = z = 0"),
        [box((-0.5, 0, -0.5), (0.5, 1, 0.5))]))
    blocks.append(build_barrel())
    leg, inset = 0.08, 0.05
    tx, tz, ty0, ty1 = 0.8, 0.45, 0.70, 0.75
    legs = []
    for sx in (-1, 1):
        for sz in (-1, 1):
            x0, x1 = sorted((sx * (tx - inset), sx * (tx - inset - leg)))
            z0, z1 = sorted((sz * (tz - inset), sz * (tz - inset - leg)))
            legs.append(box((x0, 0, z0), (x1, ty0, z1)))
    blocks.append(block_from_boxes(
        Block("table", (0.50, 0.34, 0.20), "table: top 1.6 x 0.9 x 0.05 m at y = 0.70..0.75, four 0.08 m legs",
              "stands on y = 0, centred on x = z = 0, long side along x"),
        [box((-tx, ty0, -tz), (tx, ty1, tz))] + legs))
    return blocks


# ----------------------------------------------------------------------------------------------------
# UV packing
# ----------------------------------------------------------------------------------------------------

def skyline_pack(sizes, width, order):
    """Pack rectangles (already padded) into a width x width square, bottom-left skyline heuristic with
    90-degree rotation. Returns [(x, y, rotated)] or None if they do not fit."""
    sky = [[0.0, 0.0, width]]  # segments [x, y, w], left to right
    out = [None] * len(sizes)
    eps = 1e-12
    for i in order:
        best = None
        for rot in (0, 1):
            w, h = sizes[i] if not rot else (sizes[i][1], sizes[i][0])
            for si in range(len(sky)):
                x = sky[si][0]
                if x + w > width + eps:
                    break
                y, k, covered = 0.0, si, 0.0
                while covered < w - eps:
                    y = max(y, sky[k][1])
                    covered = sky[k][0] + sky[k][2] - x
                    k += 1
                if y + h > width + eps:
                    continue
                cand = (y + h, x, rot)
                if best is None or cand < best[0]:
                    best = (cand, x, y, w, h, rot)
        if best is None:
            return None
        _, x, y, w, h, rot = best
        out[i] = (x, y, rot)
        new = []
        for seg in sky:
            s0, s1 = seg[0], seg[0] + seg[2]
            if s1 <= x + eps or s0 >= x + w - eps:
                new.append(seg)
                continue
            if s0 < x:
                new.append([s0, seg[1], x - s0])
            if s1 > x + w:
                new.append([x + w, seg[1], s1 - (x + w)])
        new.append([x, y + h, w])
        new.sort()
        merged = []
        for seg in new:
            if merged and abs(merged[-1][1] - seg[1]) < eps:
                merged[-1][2] = seg[0] + seg[2] - merged[-1][0]
            else:
                merged.append(seg)
        sky = merged
    return out


def pack_charts(charts):
    """Choose one scale (UV units per metre) for all charts and place them. Returns (scale, placements)
    with placements[i] = (u0, v0, rotated) of chart i's rectangle."""
    rects = []
    area = 0.0
    for ch in charts:
        ss = [v[2][0] for t in ch.tris for v in t]
        ts = [v[2][1] for t in ch.tris for v in t]
        rects.append((min(ss), max(ss), min(ts), max(ts)))
        area += (max(ss) - min(ss)) * (max(ts) - min(ts))
    width = 1.0 - 2.0 * UV_BORDER + UV_PADDING  # bin of padded rectangles
    dims = [(r[1] - r[0], r[3] - r[2]) for r in rects]
    orders = [
        sorted(range(len(dims)), key=lambda i: (-max(dims[i]), -dims[i][0] * dims[i][1], i)),
        sorted(range(len(dims)), key=lambda i: (-min(dims[i]), -max(dims[i]), i)),
        sorted(range(len(dims)), key=lambda i: (-dims[i][0] * dims[i][1], -max(dims[i]), i)),
    ]
    best = None
    for order in orders:
        lo, hi = 0.0, 1.0 / math.sqrt(area)
        found = None
        for _ in range(48):
            mid = 0.5 * (lo + hi)
            res = skyline_pack([(w * mid + UV_PADDING, h * mid + UV_PADDING) for (w, h) in dims], width, order)
            if res is None:
                hi = mid
            else:
                lo, found = mid, (mid, res)
        if found and (best is None or found[0] > best[0] * (1 + 1e-9)):
            best = found
    scale, res = best
    places = [(x + UV_BORDER, y + UV_BORDER, rot) for (x, y, rot) in res]
    return scale, rects, places


# ----------------------------------------------------------------------------------------------------
# Mesh assembly, verification, GLB writing
# ----------------------------------------------------------------------------------------------------

class Mesh:
    def __init__(self):
        self.pos, self.nrm, self.uv, self.idx = [], [], [], []
        self.chart_rects = []  # UV rectangles (u0, v0, u1, v1) per chart
        self.chart_of_tri = []


def build_mesh(block):
    scale, rects, places = pack_charts(block.charts)
    mesh = Mesh()
    mesh.scale = scale
    for ci, ch in enumerate(block.charts):
        s0, s1, t0, t1 = rects[ci]
        u0, v0, rot = places[ci]
        w, h = (s1 - s0) * scale, (t1 - t0) * scale
        if rot:
            w, h = h, w
        mesh.chart_rects.append((u0, v0, u0 + w, v0 + h))
        lookup = {}
        for tri in ch.tris:
            ids = []
            for (p, n, st) in tri:
                a, b = st
                if rot:  # rotate (s, t) by +90 degrees: (s, t) -> (-t, s); keeps handedness
                    a, b = -st[1], st[0]
                    amin, bmax = -t1, s1
                else:
                    amin, bmax = s0, t1
                u = u0 + (a - amin) * scale
                v = v0 + (bmax - b) * scale
                key = (tuple(f32(x) for x in p), tuple(f32(x) for x in normalize(n)), (f32(u), f32(v)))
                if key not in lookup:
                    lookup[key] = len(mesh.pos)
                    mesh.pos.append(key[0])
                    mesh.nrm.append(key[1])
                    mesh.uv.append(key[2])
                ids.append(lookup[key])
            mesh.idx.append(tuple(ids))
            mesh.chart_of_tri.append(ci)
    return mesh


def tri_overlap_2d(a, b, eps=1e-9):
    """True when the interiors of 2D triangles a and b intersect (separating axis test over the six edge
    normals; touching along an edge or at a vertex is not an overlap)."""
    for tri in (a, b):
        for k in range(3):
            p, q = tri[k], tri[(k + 1) % 3]
            nx, ny = q[1] - p[1], p[0] - q[0]
            pa = [nx * v[0] + ny * v[1] for v in a]
            pb = [nx * v[0] + ny * v[1] for v in b]
            if max(pa) <= min(pb) + eps or max(pb) <= min(pa) + eps:
                return False
    return True


def _self_test_overlap():
    t = ((0, 0), (1, 0), (0, 1))
    assert not tri_overlap_2d(t, ((1, 0), (1, 1), (0, 1)))        # shared edge
    assert not tri_overlap_2d(t, ((1, 0), (2, 0), (1, 1)))        # shared vertex
    assert tri_overlap_2d(t, ((0.2, 0.2), (2, 0.2), (0.2, 2)))    # partial overlap
    assert tri_overlap_2d(t, ((0.1, 0.1), (0.3, 0.1), (0.1, 0.3)))  # contained
    assert not tri_overlap_2d(t, ((0.6, 0.6), (2, 0.6), (0.6, 2)))  # apart


def first_uv_overlap(uvs, tris, grid=32):
    """First pair of triangles (indices into tris) whose UV interiors overlap, or None. Candidate pairs
    come from a uniform grid of buckets over [0,1]^2 and a bounding-box test."""
    buckets = defaultdict(list)
    tris2d = []
    for ti, t in enumerate(tris):
        tri = tuple(uvs[i] for i in t)
        tris2d.append(tri)
        us = [p[0] for p in tri]
        vs = [p[1] for p in tri]
        for gx in range(max(0, int(min(us) * grid)), min(grid - 1, int(max(us) * grid)) + 1):
            for gy in range(max(0, int(min(vs) * grid)), min(grid - 1, int(max(vs) * grid)) + 1):
                buckets[(gx, gy)].append(ti)
    tested = set()
    for key in sorted(buckets):
        lst = buckets[key]
        for x in range(len(lst)):
            for y in range(x):
                pair = (lst[y], lst[x])
                if pair in tested:
                    continue
                tested.add(pair)
                ta, tb = tris2d[pair[0]], tris2d[pair[1]]
                if (max(p[0] for p in ta) <= min(p[0] for p in tb) or max(p[0] for p in tb) <= min(p[0] for p in ta)
                        or max(p[1] for p in ta) <= min(p[1] for p in tb)
                        or max(p[1] for p in tb) <= min(p[1] for p in ta)):
                    continue
                if tri_overlap_2d(ta, tb):
                    return pair
    return None


def verify(block, mesh):
    """Assert every invariant the brief and the baker rely on; return a dict of figures."""
    name = block.name
    _self_test_overlap()
    ntri = len(mesh.idx)
    assert ntri > 0
    # Normals unit length.
    for n in mesh.nrm:
        assert abs(math.sqrt(dot(n, n)) - 1.0) < 1e-6, (name, "normal not unit", n)
    # UVs in [0, 1], UV triangles non-degenerate and all of one orientation (no mirrored chart).
    for uv in mesh.uv:
        assert 0.0 <= uv[0] <= 1.0 and 0.0 <= uv[1] <= 1.0, (name, "UV outside [0,1]", uv)
    uv_area = 0.0
    world_area = 0.0
    ratios = []
    for t in mesh.idx:
        a, b, c = (mesh.uv[i] for i in t)
        ar = 0.5 * ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        assert ar < -1e-9, (name, "degenerate or mirrored UV triangle", t, ar)
        pa, pb, pc = (mesh.pos[i] for i in t)
        g = cross(sub(pb, pa), sub(pc, pa))
        wa = 0.5 * math.sqrt(dot(g, g))
        assert wa > 1e-9, (name, "degenerate triangle", t)
        # Shading normals on the triangle's front side.
        gn = normalize(g)
        for i in t:
            assert dot(gn, mesh.nrm[i]) > 0.5, (name, "normal disagrees with winding", t)
        uv_area += -ar
        world_area += wa
        ratios.append(-ar / wa)
    # Uniform texel density: UV area / world area the same for every triangle.
    r0 = mesh.scale * mesh.scale
    for r in ratios:
        assert abs(r / r0 - 1.0) < 1e-3, (name, "texel density not uniform", r, r0)
    # Charts padded from each other and from the border.
    rects = mesh.chart_rects
    for i, (u0, v0, u1, v1) in enumerate(rects):
        assert u0 >= UV_BORDER - 1e-7 and v0 >= UV_BORDER - 1e-7, (name, "chart too close to border")
        assert u1 <= 1.0 - UV_BORDER + 1e-7 and v1 <= 1.0 - UV_BORDER + 1e-7, (name, "chart too close to border")
        for j in range(i):
            a0, b0, a1, b1 = rects[j]
            gap = max(a0 - u1, u0 - a1, b0 - v1, v0 - b1)
            assert gap >= UV_PADDING - 1e-7, (name, "charts %d and %d closer than the padding" % (i, j), gap)
    # Actual UVs inside their chart rectangles.
    for t, ci in zip(mesh.idx, mesh.chart_of_tri):
        u0, v0, u1, v1 = rects[ci]
        for i in t:
            u, v = mesh.uv[i]
            assert u0 - 1e-6 <= u <= u1 + 1e-6 and v0 - 1e-6 <= v <= v1 + 1e-6, (name, "UV outside its chart")
    # No two UV triangles overlap (exact test on the stored float32 UVs).
    pair = first_uv_overlap(mesh.uv, mesh.idx)
    assert pair is None, (name, "UV triangles overlap", pair)
    # Closed and consistently oriented after welding positions (bitwise float32 equality).
    weld = {}
    wid = [weld.setdefault(p, len(weld)) for p in mesh.pos]
    directed = defaultdict(int)
    undirected = defaultdict(int)
    for t in mesh.idx:
        w = [wid[i] for i in t]
        assert len(set(w)) == 3, (name, "triangle with welded duplicate corners")
        for k in range(3):
            e = (w[k], w[(k + 1) % 3])
            directed[e] += 1
            undirected[tuple(sorted(e))] += 1
    for e, c in undirected.items():
        assert c == 2, (name, "edge not shared by exactly two triangles", e, c)
    for e, c in directed.items():
        assert c == 1, (name, "directed edge used twice (inconsistent orientation)", e)
    # Outward: positive signed volume (divergence theorem).
    vol = 0.0
    for t in mesh.idx:
        a, b, c = (mesh.pos[i] for i in t)
        vol += dot(a, cross(b, c)) / 6.0
    assert vol > 0, (name, "mesh is inside out", vol)
    lo = tuple(min(p[a] for p in mesh.pos) for a in range(3))
    hi = tuple(max(p[a] for p in mesh.pos) for a in range(3))
    return {"triangles": ntri, "vertices": len(mesh.pos), "charts": len(rects), "uv_utilization": uv_area,
            "world_area": world_area, "volume": vol, "min": lo, "max": hi,
            "texels_per_m_1024": mesh.scale * 1024.0}


def glb_bytes(block, mesh):
    def pack(fmt, values):
        return struct.pack("<%d%s" % (len(values), fmt), *values)

    pos = pack("f", [x for p in mesh.pos for x in p])
    nrm = pack("f", [x for n in mesh.nrm for x in n])
    uv = pack("f", [x for t in mesh.uv for x in t])
    flat_idx = [i for t in mesh.idx for i in t]
    if len(mesh.pos) < 65536:
        idx, ctype = pack("H", flat_idx), 5123  # UNSIGNED_SHORT
    else:
        idx, ctype = pack("I", flat_idx), 5125  # UNSIGNED_INT
    views, blob = [], b""
    for data, target in ((pos, 34962), (nrm, 34962), (uv, 34962), (idx, 34963)):
        views.append({"buffer": 0, "byteOffset": len(blob), "byteLength": len(data), "target": target})
        blob += data
        blob += b"\0" * (-len(blob) % 4)
    nv = len(mesh.pos)
    lo = [min(p[a] for p in mesh.pos) for a in range(3)]
    hi = [max(p[a] for p in mesh.pos) for a in range(3)]
    gltf = {
        "asset": {"generator": GENERATOR, "version": "2.0"},
        "scene": 0,
        "scenes": [{"name": block.name, "nodes": [0]}],
        "nodes": [{"name": block.name, "mesh": 0}],
        "meshes": [{"name": block.name, "primitives": [{
            "attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
            "indices": 3, "material": 0, "mode": 4}]}],
        "materials": [{"name": block.name, "doubleSided": False, "pbrMetallicRoughness": {
            "baseColorFactor": [block.color[0], block.color[1], block.color[2], 1.0],
            "metallicFactor": 0.0, "roughnessFactor": 0.8}}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": nv, "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5126, "count": nv, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": nv, "type": "VEC2"},
            {"bufferView": 3, "componentType": ctype, "count": len(flat_idx), "type": "SCALAR"},
        ],
        "bufferViews": views,
        "buffers": [{"byteLength": len(blob)}],
    }
    js = json.dumps(gltf, sort_keys=True, separators=(",", ":"), ensure_ascii=True).encode("ascii")
    js += b" " * (-len(js) % 4)
    total = 12 + 8 + len(js) + 8 + len(blob)
    out = struct.pack("<III", 0x46546C67, 2, total)
    out += struct.pack("<II", len(js), 0x4E4F534A) + js
    out += struct.pack("<II", len(blob), 0x004E4942) + blob
    return out


def fmt_num(x):
    x = round(x, 4) + 0.0
    return ("%.4f" % x).rstrip("0").rstrip(".") if x != int(x) else "%d" % x


def readme(rows):
    lines = [
        "# aobake sample kit",
        "",
        "Generated by `scripts/gen_kit.py` (Python 3 standard library only); do not edit by hand.",
        "Regenerate with `python3 scripts/gen_kit.py`; `python3 scripts/gen_kit.py --check` verifies that",
        "the files here are byte-identical to a fresh generation (exit 1 otherwise).",
        "",
        "## Conventions",
        "",
        "- Metres, +Y up, right-handed (glTF). One node, one mesh, one primitive, one material per file;",
        "  the block's origin is its pivot, no node transforms.",
        "- Grid pitch 4 m. Grid cell (i, j) spans x in [4i-2, 4i+2], z in [4j-2, 4j+2]; the floor tile of",
        "  cell (i, j) goes at translation (4i, 0, 4j). Floor walking surface y = 0 (slab y in [-0.2, 0]).",
        "- Wall height 3 m. Ceiling tiles (slab y in [0, 0.2] in their own space) go at y = 3.",
        "- Walls are 0.2 m thick and centred on the tile edge. A 4 m wall module is a 3.8 m panel",
        "  (`wall`, `wall_door`, `arch`: x in [-1.9, 1.9], z in [-0.1, 0.1], y in [0, 3]) plus a",
        "  0.2 x 0.2 m corner post (`wall_corner`) on every grid vertex (4i-2, 0, 4j-2) a wall touches.",
        "  Straight runs, L corners, T and X junctions then close with no interpenetration.",
        "- Edge along x at z = 4j+2: translation (4i, 0, 4j+2), identity rotation. Edge along z at",
        "  x = 4i+2: translation (4i+2, 0, 4j), rotation [0, 0.70710678, 0, 0.70710678] (90 deg about +Y).",
        "- Upper storeys: add 3 m to y (a floor tile at y = 3 is the walking surface of level 1).",
        "- Stairs fill one tile (3.8 m wide, between the side walls), rising 3 m (one storey) in 16 steps",
        "  from the front (z = +2) toward -z.",
        "- Props (crate, barrel, table, pillar) stand on y = 0 centred on x = z = 0.",
        "- Meshes are closed, outward-facing solids with flat normals (smooth on the barrel side and on the",
        "  arch's inner strip). TEXCOORD_0 is a non-overlapping lightmap layout: one chart per planar face or",
        "  smooth patch, uniform texel density within a block, 18/1024 UV padding between charts and 9/1024",
        "  from the border (>= 2 x 8 texels at 1024, 2 x 4 at 512). v points down (glTF); charts are not",
        "  mirrored. Materials: pbrMetallicRoughness, metallic 0, roughness 0.8, single-sided.",
        "",
        "## Blocks",
        "",
        "| file | description | bounds min (x, y, z) | bounds max (x, y, z) | triangles | vertices | charts | UV used | texels/m at 1024 | bytes |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (block, fig, size) in rows:
        lines.append("| `%s.glb` | %s | (%s) | (%s) | %d | %d | %d | %.1f%% | %.1f | %d |" % (
            block.name, block.description,
            ", ".join(fmt_num(v) for v in fig["min"]), ", ".join(fmt_num(v) for v in fig["max"]),
            fig["triangles"], fig["vertices"], fig["charts"], 100.0 * fig["uv_utilization"],
            fig["texels_per_m_1024"], size))
    lines += ["", "## Placement", ""]
    for (block, fig, size) in rows:
        lines.append("- `%s`: %s." % (block.name, block.placement))
    lines.append("")
    return "\n".join(lines)


def generate(out_dir, quiet=False):
    os.makedirs(out_dir, exist_ok=True)
    rows = []
    for block in build_blocks():
        mesh = build_mesh(block)
        fig = verify(block, mesh)
        data = glb_bytes(block, mesh)
        assert len(data) < 200 * 1024, (block.name, "file too large", len(data))
        path = os.path.join(out_dir, block.name + ".glb")
        tmp = path + ".tmp"
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
        rows.append((block, fig, len(data)))
        if not quiet:
            print("%-12s %5d tris %5d verts %3d charts  UV %5.1f%%  %6d bytes  bounds %s .. %s" % (
                block.name, fig["triangles"], fig["vertices"], fig["charts"], 100 * fig["uv_utilization"],
                len(data), tuple(round(v, 4) for v in fig["min"]), tuple(round(v, 4) for v in fig["max"])))
    with open(os.path.join(out_dir, "README.md"), "w", encoding="utf-8", newline="\n") as f:
        f.write(readme(rows))
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=DEFAULT_OUT, help="output folder (default: samples/kit)")
    ap.add_argument("--check", action="store_true",
                    help="regenerate into a temporary folder and compare bytes with --out; exit 1 on difference")
    ap.add_argument("-q", "--quiet", action="store_true")
    args = ap.parse_args(argv)
    if not args.check:
        generate(args.out, args.quiet)
        return 0
    tmp = tempfile.mkdtemp(prefix="gen_kit_")
    try:
        generate(tmp, quiet=True)
        fresh = sorted(os.listdir(tmp))
        bad = []
        for fn in fresh:
            ref = os.path.join(args.out, fn)
            if not os.path.isfile(ref):
                bad.append("%s: missing in %s" % (fn, args.out))
            elif not filecmp.cmp(os.path.join(tmp, fn), ref, shallow=False):
                bad.append("%s: differs from a fresh generation" % fn)
        if os.path.isdir(args.out):
            for fn in sorted(os.listdir(args.out)):
                if fn.endswith(".glb") and fn not in fresh:
                    bad.append("%s: not produced by gen_kit.py" % fn)
        for b in bad:
            print("gen_kit --check: " + b, file=sys.stderr)
        if bad:
            return 1
        print("gen_kit --check: %d files identical" % len(fresh))
        return 0
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    sys.exit(main())
