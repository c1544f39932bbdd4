#!/usr/bin/env python3
"""Generate aobake's sample level layouts (DESIGN.md sections 4 and 8) from the sample kit.

Usage:
  scripts/gen_layouts.py [--stress N] [--out samples/layouts]   write room.json, dungeon.json, stress.json
  scripts/gen_layouts.py --check [--stress N]                   regenerate into a temporary folder and
                                                                compare bytes (exit 1 on difference)

Python 3 standard library only; deterministic (own SplitMix64 generator seeded from names, fixed float
formatting: translations rounded to 6 decimals, quaternions to 8).

Levels are built on the kit's grid (see scripts/gen_kit.py and samples/kit/README.md): cell (i, j) of level
L is x in [4i-2, 4i+2], z in [4j-2, 4j+2] with its floor surface at y = 3L. Walls go on the edges between a
room's cells and anything else (another room, a corridor, nothing), 3.8 m panels centred on the edge, and a
corner post (`wall_corner`) goes on every grid vertex that a wall, door or arch touches, so no two pieces
interpenetrate. Every instance is checked against every other (oriented boxes from the blocks' bounds,
separating-axis test): structure pieces may only touch, props are placed only where they fit, resting on
the floor (y = 0 of their level) or on each other, a few centimetres off the walls.

The blocks map names each block's baked `NAME.bake.json` relative to the layout file: the demo bakes
samples/kit into out/kit at the repository root, so from samples/layouts it is ../../out/kit/NAME.bake.json.
"""

import argparse
import filecmp
import math
import os
import shutil
import sys
import tempfile
import zlib
from collections import defaultdict

sys.dont_write_bytecode = True  # importing gen_kit must not leave scripts/__pycache__ behind
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen_kit  # noqa: E402  (same folder; block geometry and conventions)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_OUT = os.path.join(REPO, "samples", "layouts")
BAKE_PATH = "../../out/kit/%s.bake.json"
TILE = gen_kit.TILE
STOREY = gen_kit.WALL_HEIGHT
HALF_T = gen_kit.WALL_THICKNESS / 2   # walls reach 0.1 m into the cells on both sides
GAP = 0.02                            # props stand this far off wall faces and off each other
S2 = 0.70710678
Q_ID = (0.0, 0.0, 0.0, 1.0)
Q_Y90 = (0.0, S2, 0.0, S2)            # +90 deg about Y: local +x -> world -z
Q_Y180 = (0.0, 1.0, 0.0, 0.0)
Q_YM90 = (0.0, -S2, 0.0, S2)
WALL_BLOCK = {"wall": "wall", "door": "wall_door", "arch": "arch"}


def kit_bounds():
    """Block-space bounding boxes of the kit's blocks, from the generator's own geometry."""
    out = {}
    for b in gen_kit.build_blocks():
        ps = [v[0] for ch in b.charts for t in ch.tris for v in t]
        out[b.name] = (tuple(min(p[a] for p in ps) for a in range(3)), tuple(max(p[a] for p in ps) for a in range(3)))
    return out


BOUNDS = kit_bounds()


class Rng:
    """SplitMix64: tiny, fully specified, identical on every Python version."""
    M = (1 << 64) - 1

    def __init__(self, name):
        self.s = (zlib.crc32(name.encode("utf-8")) * 0x9E3779B97F4A7C15) & self.M

    def next(self):
        self.s = (self.s + 0x9E3779B97F4A7C15) & self.M
        z = self.s
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & self.M
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & self.M
        return z ^ (z >> 31)

    def uniform(self, a, b):
        return a + (b - a) * ((self.next() >> 11) / float(1 << 53))

    def choice(self, seq):
        return seq[self.next() % len(seq)]

    def chance(self, p):
        return self.uniform(0.0, 1.0) < p


def yaw(deg):
    """Quaternion (x, y, z, w) for a rotation of deg degrees about +Y, rounded as written."""
    d = deg % 360.0
    exact = {0.0: Q_ID, 90.0: Q_Y90, 180.0: Q_Y180, 270.0: Q_YM90}
    if d in exact:
        return exact[d]
    h = math.radians(deg) / 2
    return (0.0, round(math.sin(h), 8), 0.0, round(math.cos(h), 8))


def quat_matrix(q):
    x, y, z, w = q
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
            (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
            (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)))


class OBB:
    def __init__(self, lo, hi, t=(0, 0, 0), q=Q_ID):
        r = quat_matrix(q)
        c = [(lo[a] + hi[a]) * 0.5 for a in range(3)]
        self.half = [(hi[a] - lo[a]) * 0.5 for a in range(3)]
        self.axes = [tuple(r[row][col] for row in range(3)) for col in range(3)]
        self.centre = tuple(t[row] + sum(r[row][k] * c[k] for k in range(3)) for row in range(3))
        ext = [sum(abs(r[row][k]) * self.half[k] for k in range(3)) for row in range(3)]
        self.lo = tuple(self.centre[a] - ext[a] for a in range(3))
        self.hi = tuple(self.centre[a] + ext[a] for a in range(3))

    def overlaps(self, o, eps=1e-5):
        """True when the interiors intersect by more than eps (touching faces are fine)."""
        for a in range(3):
            if self.hi[a] <= o.lo[a] + eps or o.hi[a] <= self.lo[a] + eps:
                return False
        d = tuple(o.centre[a] - self.centre[a] for a in range(3))
        axes = list(self.axes) + list(o.axes)
        for u in self.axes:
            for v in o.axes:
                c = gen_kit.cross(u, v)
                if gen_kit.dot(c, c) > 1e-10:
                    axes.append(gen_kit.normalize(c))
        for L in axes:
            ra = sum(self.half[k] * abs(gen_kit.dot(self.axes[k], L)) for k in range(3))
            rb = sum(o.half[k] * abs(gen_kit.dot(o.axes[k], L)) for k in range(3))
            if abs(gen_kit.dot(d, L)) >= ra + rb - eps:
                return False
        return True


class Cell:
    def __init__(self, room, kind="floor", ceiling=False, up=None):
        self.room, self.kind, self.ceiling, self.up = room, kind, ceiling, up


def edge_key(a, b):
    return (a, b) if a <= b else (b, a)


class Level:
    def __init__(self, origin=(0.0, 0.0)):
        self.ox, self.oz = origin
        self.cells = {}       # (L, i, j) -> Cell
        self.overrides = {}   # (L, edge_key) -> "wall" | "door" | "arch" | "open" | "none"
        self.pillar_rooms = set()
        self.instances = []
        self.obbs = []
        self.names = set()
        self.grid = defaultdict(list)
        self.keepout = []     # OBBs that props must avoid (in front of openings)
        self.room_walls = defaultdict(list)  # (L, room) -> [(cell, outward direction)] of plain walls

    # -- description ------------------------------------------------------------------------------------
    def room(self, name, L, i0, j0, w, h, ceiling=False, pillars=False):
        for i in range(i0, i0 + w):
            for j in range(j0, j0 + h):
                assert (L, i, j) not in self.cells, ("cell used twice", L, i, j)
                self.cells[(L, i, j)] = Cell(name, ceiling=ceiling)
        if pillars:
            self.pillar_rooms.add((L, name))

    def connect(self, L, a, b, kind):
        assert abs(a[0] - b[0]) + abs(a[1] - b[1]) == 1, ("not neighbours", a, b)
        self.overrides[(L, edge_key(a, b))] = kind

    def stairs(self, L, i, j, up, room_below, room_above):
        """Stairs in cell (i, j) of level L rising one storey toward direction `up` ((di, dj)); the cell is
        a shaft of `room_above` at level L + 1."""
        self.cells[(L, i, j)] = Cell(room_below, kind="stairs", up=up)
        self.cells[(L + 1, i, j)] = Cell(room_above, kind="shaft")
        self.connect(L, (i, j), (i - up[0], j - up[1]), "open")   # the foot of the stairs
        self.connect(L, (i, j), (i + up[0], j + up[1]), "none")   # the stairs' solid back closes it

    # -- placement helpers --------------------------------------------------------------------------------
    def cell_centre(self, L, i, j):
        return (self.ox + TILE * i, STOREY * L, self.oz + TILE * j)

    def vertex(self, L, vi, vj):
        return (self.ox + TILE * vi - TILE / 2, STOREY * L, self.oz + TILE * vj - TILE / 2)

    def _hash_keys(self, obb):
        lo = [int(math.floor(obb.lo[a] / TILE)) for a in range(3)]
        hi = [int(math.floor(obb.hi[a] / TILE)) for a in range(3)]
        return [(x, y, z) for x in range(lo[0], hi[0] + 1) for y in range(lo[1], hi[1] + 1)
                for z in range(lo[2], hi[2] + 1)]

    def conflicts(self, obb, extra=()):
        hits = set()
        for k in self._hash_keys(obb):
            for idx in self.grid[k]:
                if idx not in hits and self.obbs[idx].overlaps(obb):
                    hits.add(idx)
        return [self.instances[i]["name"] for i in sorted(hits)] + [
            "(%s)" % n for n, o in extra if o.overlaps(obb)]

    def make(self, name, block, t, q=Q_ID):
        t = tuple(round(x, 6) + 0.0 for x in t)
        lo, hi = BOUNDS[block]
        return {"name": name, "block": block, "translation": t, "rotation": q}, OBB(lo, hi, t, q)

    def add(self, inst, obb):
        assert inst["name"] not in self.names, ("duplicate instance name", inst["name"])
        self.names.add(inst["name"])
        idx = len(self.instances)
        self.instances.append(inst)
        self.obbs.append(obb)
        for k in self._hash_keys(obb):
            self.grid[k].append(idx)

    def place_structure(self, name, block, t, q=Q_ID):
        inst, obb = self.make(name, block, t, q)
        hit = self.conflicts(obb)
        if hit:
            raise AssertionError("layout: %s (%s) interpenetrates %s" % (name, block, ", ".join(hit)))
        self.add(inst, obb)

    def try_place(self, group):
        """Place a group of props (list of (name, block, t, q)) only if none of them collides with the
        level or the keep-out zones; members of a group are designed to touch at most."""
        made = [self.make(*g) for g in group]
        for inst, obb in made:
            if inst["name"] in self.names or self.conflicts(obb, self.keepout):
                return False
        for inst, obb in made:
            self.add(inst, obb)
        return True

    # -- structure -----------------------------------------------------------------------------------------
    def build_structure(self):
        cells = self.cells
        levels = sorted({c[0] for c in cells})
        for (L, i, j) in sorted(cells):
            c = cells[(L, i, j)]
            x, y, z = self.cell_centre(L, i, j)
            if c.kind in ("floor", "stairs"):
                self.place_structure("floor-%d-%d-%d" % (L, i, j), "floor", (x, y, z))
            if c.kind == "stairs":
                q = {(0, -1): Q_ID, (0, 1): Q_Y180, (1, 0): Q_YM90, (-1, 0): Q_Y90}[c.up]
                self.place_structure("stairs-%d-%d-%d" % (L, i, j), "stairs", (x, y, z), q)
            if c.ceiling:
                self.place_structure("ceiling-%d-%d-%d" % (L, i, j), "ceiling", (x, y + STOREY, z))
        posts = set()
        for L in levels:
            done = set()
            for (LL, i, j) in sorted(cells):
                if LL != L:
                    continue
                c = cells[(L, i, j)]
                for (di, dj) in ((1, 0), (0, 1), (-1, 0), (0, -1)):
                    n = (i + di, j + dj)
                    key = edge_key((i, j), n)
                    if key in done:
                        continue
                    done.add(key)
                    kind = self.overrides.get((L, key))
                    other = cells.get((L,) + n)
                    if kind is None:
                        kind = "wall" if other is None or other.room != c.room else None
                    if kind not in WALL_BLOCK:
                        continue
                    (ai, aj), (bi, bj) = key
                    if ai != bi:   # edge along z, at x = 4 * max(i) - 2
                        vi = max(ai, bi)
                        t = (self.ox + TILE * vi - TILE / 2, STOREY * L, self.oz + TILE * aj)
                        q, tag, verts = Q_Y90, "x-%d-%d" % (vi, aj), [(vi, aj), (vi, aj + 1)]
                    else:          # edge along x, at z = 4 * max(j) - 2
                        vj = max(aj, bj)
                        t = (self.ox + TILE * ai, STOREY * L, self.oz + TILE * vj - TILE / 2)
                        q, tag, verts = Q_ID, "z-%d-%d" % (ai, vj), [(ai, vj), (ai + 1, vj)]
                    block = WALL_BLOCK[kind]
                    self.place_structure("%s-%d-%s" % (block, L, tag), block, t, q)
                    posts.update((L,) + v for v in verts)
                    if kind == "wall":
                        for cell, d in (((i, j), (di, dj)), (n, (-di, -dj))):
                            cc = cells.get((L,) + cell)
                            if cc is not None and cc.kind == "floor":
                                self.room_walls[(L, cc.room)].append((cell, d))
        # keep-out zones in front of openings (both sides), so props never block a passage
        for (L, ((ai, aj), (bi, bj))), kind in sorted(self.overrides.items()):
            if kind not in ("door", "arch", "open"):
                continue
            half_w = {"door": 1.0, "arch": 1.2, "open": 1.95}[kind]
            ax, ay, az = self.cell_centre(L, ai, aj)
            bx, by, bz = self.cell_centre(L, bi, bj)
            cx, cz = (ax + bx) / 2, (az + bz) / 2
            sx, sz = (1.6, half_w) if ai != bi else (half_w, 1.6)
            self.keepout.append(("keep-out %s %d %d,%d-%d,%d" % (kind, L, ai, aj, bi, bj), OBB(
                (cx - sx, ay, cz - sz), (cx + sx, ay + 2.5, cz + sz))))
        for (L, vi, vj) in sorted(posts):
            around = [(vi - 1, vj - 1), (vi, vj - 1), (vi - 1, vj), (vi, vj)]
            above = [cells.get((L + 1,) + a) for a in around]
            if any(a is not None and a.kind == "floor" for a in above):
                continue  # would poke into the floor slab of the storey above (e.g. at the top of stairs)
            self.place_structure("post-%d-%d-%d" % (L, vi, vj), "wall_corner", self.vertex(L, vi, vj))
        for (L, vi, vj) in sorted({(L, i + di, j + dj) for (L, i, j) in cells for di in (0, 1) for dj in (0, 1)}):
            around = [cells.get((L, vi - 1 + a, vj - 1 + b)) for a in (0, 1) for b in (0, 1)]
            if all(c is not None and c.kind == "floor" for c in around) and len({c.room for c in around}) == 1 \
                    and (L, around[0].room) in self.pillar_rooms:
                self.place_structure("pillar-%d-%d-%d" % (L, vi, vj), "pillar", self.vertex(L, vi, vj))

    # -- props ---------------------------------------------------------------------------------------------
    def wall_frame(self, L, cell, d):
        """Point on the inner face of the wall at the edge of `cell` in direction d, the inward normal and
        the direction along the wall."""
        x, y, z = self.cell_centre(L, cell[0], cell[1])
        face = (x + d[0] * (TILE / 2 - HALF_T), y, z + d[1] * (TILE / 2 - HALF_T))
        inward = (-d[0], 0.0, -d[1])
        along = (d[1], 0.0, d[0])
        return face, inward, along

    def prop_group(self, room, k, kind, L, cell, d, offset, rng):
        face, inward, along = self.wall_frame(L, cell, d)
        wall_yaw = {(0, -1): 0.0, (0, 1): 180.0, (1, 0): 90.0, (-1, 0): 270.0}[d]

        def at(dist, s, y=0.0):
            return (face[0] + inward[0] * dist + along[0] * s, face[1] + y,
                    face[2] + inward[2] * dist + along[2] * s)

        def ext(deg):  # half extent of a unit crate turned by deg, perpendicular to the wall
            r = math.radians(deg)
            return 0.5 * (abs(math.cos(r)) + abs(math.sin(r)))

        n = "%s-%d" % (room, k)
        if kind == "crate":
            a = rng.choice((0.0, 0.0, 6.0, -9.0, 14.0))
            return [("crate-%s" % n, "crate", at(GAP + ext(a), offset), yaw(wall_yaw + a))]
        if kind == "stack":
            a = rng.choice((8.0, -12.0, 17.0, -21.0, 25.0))
            return [("crate-%s-a" % n, "crate", at(GAP + 0.5, offset), yaw(wall_yaw)),
                    ("crate-%s-b" % n, "crate", at(GAP + ext(a), offset + rng.uniform(-0.08, 0.08), 1.0),
                     yaw(wall_yaw + a))]
        if kind == "pyramid":
            a = rng.choice((5.0, -7.0, 11.0))
            return [("crate-%s-a" % n, "crate", at(GAP + 0.5, offset - 0.5 - GAP), yaw(wall_yaw)),
                    ("crate-%s-b" % n, "crate", at(GAP + 0.5, offset + 0.5 + GAP), yaw(wall_yaw)),
                    ("crate-%s-c" % n, "crate", at(GAP + ext(a), offset, 1.0), yaw(wall_yaw + a))]
        if kind == "barrel":
            return [("barrel-%s" % n, "barrel", at(GAP + 0.4, offset), Q_ID)]
        if kind == "barrels":
            return [("barrel-%s-a" % n, "barrel", at(GAP + 0.4, offset - 0.4 - GAP), Q_ID),
                    ("barrel-%s-b" % n, "barrel", at(GAP + 0.4, offset + 0.4 + GAP), Q_ID)]
        if kind == "crate_barrel":
            return [("crate-%s" % n, "crate", at(GAP + 0.5, offset - 0.5), yaw(wall_yaw)),
                    ("barrel-%s" % n, "barrel", at(GAP + 0.4, offset + 0.4 + GAP), Q_ID)]
        raise ValueError(kind)

    def furnish(self, L, room, groups, tables=0, kinds=("crate", "stack", "barrel", "barrels", "crate_barrel")):
        """Put up to `groups` prop groups against the room's plain walls and `tables` tables, chosen by a
        generator seeded from the room's name; first group is always a crate stack."""
        rng = Rng("%d/%s" % (L, room))
        walls = sorted(self.room_walls.get((L, room), []))
        placed, k = 0, 0
        tries = 0
        while placed < groups and walls and tries < 8 * groups:
            tries += 1
            cell, d = walls[rng.next() % len(walls)]
            kind = "stack" if placed == 0 else rng.choice(kinds)
            offset = rng.uniform(-1.25, 1.25)
            if self.try_place(self.prop_group(room, k, kind, L, cell, d, offset, rng)):
                placed += 1
                k += 1
        rc = sorted((i, j) for (LL, i, j), c in self.cells.items() if LL == L and c.room == room and c.kind == "floor")
        for t in range(tables):
            for _ in range(6):
                i, j = rng.choice(rc)
                x, y, z = self.cell_centre(L, i, j)
                p = (x + rng.uniform(-0.5, 0.5), y, z + rng.uniform(-0.5, 0.5))
                if self.try_place([("table-%s-%d" % (room, t), "table", p, yaw(rng.choice((0.0, 90.0, 20.0, -35.0))))]):
                    break

    # -- output --------------------------------------------------------------------------------------------
    def check(self):
        names = [i["name"] for i in self.instances]
        assert len(names) == len(set(names))
        for a in range(len(self.obbs)):
            hit = [n for n in self.conflicts(self.obbs[a]) if n != names[a]]
            assert not hit, ("layout: %s interpenetrates %s" % (names[a], hit))
        for inst in self.instances:
            q = inst["rotation"]
            assert abs(math.sqrt(sum(c * c for c in q)) - 1.0) < 1e-6, inst

    def to_json(self):
        used = sorted({i["block"] for i in self.instances})

        def num(x, nd):
            return repr(round(x, nd) + 0.0)

        def vec(v, nd):
            return "[" + ", ".join(num(x, nd) for x in v) + "]"

        lines = ["{", '  "version": 1,', '  "blocks": {']
        for k, b in enumerate(used):
            lines.append('    "%s": "%s"%s' % (b, BAKE_PATH % b, "," if k + 1 < len(used) else ""))
        lines.append("  },")
        lines.append('  "instances": [')
        for k, inst in enumerate(self.instances):
            lines.append('    {"name": "%s", "block": "%s", "translation": %s, "rotation": %s, "scale": [1.0, 1.0, 1.0]}%s' % (
                inst["name"], inst["block"], vec(inst["translation"], 6), vec(inst["rotation"], 8),
                "," if k + 1 < len(self.instances) else ""))
        lines.append("  ]")
        lines.append("}")
        return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------------------------------------
# The three layouts
# ----------------------------------------------------------------------------------------------------------

def build_room():
    """A 2 x 2-tile room (8 x 8 m, centred on the origin), one doorway, a pillar in the middle, crates (one
    stacked) and barrels against the walls, a table."""
    lv = Level(origin=(-2.0, -2.0))
    lv.room("room", 0, 0, 0, 2, 2, pillars=True)
    lv.connect(0, (0, 1), (0, 2), "door")
    lv.build_structure()
    f = TILE - HALF_T  # inner wall faces at x, z = +-3.9
    e = 0.5 * (math.cos(math.radians(12)) + math.sin(math.radians(12)))
    ok = lv.try_place([
        ("crate-0", "crate", (-f + GAP + 0.5, 0.0, -f + GAP + 0.5), Q_ID),
        ("crate-1", "crate", (-f + GAP + e, 1.0, -f + GAP + e), yaw(12.0)),   # stacked, turned 12 deg
        ("crate-2", "crate", (-f + GAP + 1.5 + 0.05, 0.0, -f + GAP + 0.5), Q_ID),
        ("barrel-0", "barrel", (f - GAP - 0.4, 0.0, -f + GAP + 0.4), Q_ID),
        ("barrel-1", "barrel", (f - GAP - 1.2 - GAP, 0.0, -f + GAP + 0.4), Q_ID),
        ("table-0", "table", (2.0, 0.0, 2.0), Q_ID),
    ])
    assert ok, "room.json props collide"
    return lv


def build_dungeon():
    """Three 2 x 2 rooms joined by one-tile corridors (doorways and arches, ceilings over the corridors),
    stairs from the store room up one storey to a loft, props against the walls, stacked crates."""
    lv = Level()
    lv.room("hall", 0, 0, 0, 2, 2, pillars=True)
    lv.room("corridor-east", 0, 2, 0, 1, 1, ceiling=True)
    lv.room("store", 0, 3, 0, 2, 2)
    lv.room("corridor-south", 0, 0, 2, 1, 1, ceiling=True)
    lv.room("chapel", 0, 0, 3, 2, 2, pillars=True)
    lv.room("loft", 1, 3, 3, 2, 1)
    lv.stairs(0, 4, 2, (0, 1), "stairwell", "loft")
    lv.connect(0, (1, 0), (2, 0), "door")
    lv.connect(0, (2, 0), (3, 0), "arch")
    lv.connect(0, (0, 1), (0, 2), "arch")
    lv.connect(0, (0, 2), (0, 3), "door")
    lv.connect(0, (4, 0), (5, 0), "door")   # a way out of the store
    lv.build_structure()
    lv.furnish(0, "hall", 3, tables=1)
    lv.furnish(0, "store", 5, kinds=("stack", "pyramid", "barrels", "crate", "crate_barrel"))
    lv.furnish(0, "chapel", 3, tables=1, kinds=("barrel", "barrels", "crate"))
    lv.furnish(1, "loft", 2, kinds=("crate", "barrel", "stack"))
    return lv


def build_stress_grid(nx, nz):
    """nx x nz rooms of 2 or 3 tiles square on a 16 m pitch, each joined to its east and south neighbours by
    corridors (doorways, arches or open ends), pillars in the rooms, props against the walls."""
    lv = Level()
    sizes = {}
    for a in range(nx):
        for b in range(nz):
            rng = Rng("room %d %d" % (a, b))
            w, h = rng.choice((2, 3)), rng.choice((2, 3))
            sizes[(a, b)] = (w, h)
            lv.room("r%d.%d" % (a, b), 0, 4 * a, 4 * b, w, h, pillars=rng.chance(0.7))
    for a in range(nx):
        for b in range(nz):
            w, h = sizes[(a, b)]
            rng = Rng("corridors %d %d" % (a, b))
            if a + 1 < nx:
                lv.room("ce%d.%d" % (a, b), 0, 4 * a + w, 4 * b, 4 - w, 1, ceiling=True)
                lv.connect(0, (4 * a + w - 1, 4 * b), (4 * a + w, 4 * b), rng.choice(("door", "arch", "open")))
                lv.connect(0, (4 * a + 3, 4 * b), (4 * a + 4, 4 * b), rng.choice(("door", "arch", "open")))
            if b + 1 < nz:
                lv.room("cs%d.%d" % (a, b), 0, 4 * a, 4 * b + h, 1, 4 - h, ceiling=True)
                lv.connect(0, (4 * a, 4 * b + h - 1), (4 * a, 4 * b + h), rng.choice(("door", "arch", "open")))
                lv.connect(0, (4 * a, 4 * b + 3), (4 * a, 4 * b + 4), rng.choice(("door", "arch", "open")))
    lv.build_structure()
    for a in range(nx):
        for b in range(nz):
            w, h = sizes[(a, b)]
            lv.furnish(0, "r%d.%d" % (a, b), 2 + w + h - 4, tables=1 if (a + b) % 2 == 0 else 0,
                       kinds=("crate", "stack", "pyramid", "barrel", "barrels", "crate_barrel"))
    return lv


def build_stress(target):
    n = max(1, int(math.sqrt(target / 45.0)))
    while True:
        for dims in ((n, n), (n + 1, n)):
            lv = build_stress_grid(*dims)
            if len(lv.instances) >= target:
                return lv, dims
        n += 1


def readme(counts, stress_dims, target):
    room, dungeon, stress = counts
    return "\n".join([
        "# aobake sample layouts",
        "",
        "Generated by `scripts/gen_layouts.py` (Python 3 standard library only); do not edit by hand.",
        "Regenerate with `python3 scripts/gen_layouts.py` (`--stress N` for a stress level of at least N",
        "instances, default 2000; `--check` compares a fresh generation with these files, exit 1 on a",
        "difference). Format: DESIGN.md section 8 (TRS per instance, quaternions x, y, z, w).",
        "",
        "The blocks map points at each block's `NAME.bake.json` in `../../out/kit/`, where the demo bakes",
        "`samples/kit` (the repository's `out/kit`), relative to the layout file. Only the blocks a layout",
        "uses are listed. Kit conventions (grid 4 m, wall height 3 m, 3.8 m wall panels plus 0.2 m corner",
        "posts on every grid vertex a wall touches) are in `samples/kit/README.md`.",
        "",
        "All instances are checked against each other when generated (oriented bounding boxes of the",
        "blocks, separating-axis test): structure only touches (walls on posts, props on floors, stacked",
        "crates on crates), props keep 2 cm off walls and each other and stay out of doorways.",
        "",
        "| layout | instances | what |",
        "|---|---|---|",
        "| `room.json` | %d | one 2 x 2-tile room (8 x 8 m, centred on the origin, floor at y = 0): 4 floor tiles, 7 walls and a doorway, 8 corner posts, a pillar in the middle, a stack of two crates and a crate in the north-west corner, two barrels in the north-east corner, a table. |" % room,
        "| `dungeon.json` | %d | three 2 x 2 rooms (hall, store, chapel) joined by one-tile corridors with ceilings through doorways and arches; a door out of the store; stairs from the store up one storey (y = 3) to a two-tile loft; pillars, tables, crates (stacked), barrels against the walls. |" % dungeon,
        "| `stress.json` | %d | %d x %d rooms of 2 or 3 tiles square on a 16 m pitch, joined by corridors (ceilings) through doorways, arches or open ends, with pillars, tables and props; generated for at least %d instances. |" % (
            stress, stress_dims[0], stress_dims[1], target),
        "",
        "Instance names: `floor-L-i-j`, `ceiling-L-i-j`, `stairs-L-i-j` (level L at y = 3L, grid cell i, j",
        "centred at x = 4i, z = 4j, plus the layout's origin), walls `wall-L-x-i-j` / `wall-L-z-i-j` (the",
        "edge on the -x side of cell i, j, at x = 4i - 2, / on its -z side, at z = 4j - 2; likewise",
        "`wall_door-` and `arch-`), `post-L-i-j` and `pillar-L-i-j` (grid vertex i, j at x = 4i - 2,",
        "z = 4j - 2), props `crate-ROOM-K[-a|-b|-c]`, `barrel-ROOM-K[-a|-b]`, `table-ROOM-K`.",
        "`room.json` has its origin at (-2, 0, -2), so that the room is centred on (0, 0, 0), and names its",
        "props `crate-K`, `barrel-K`, `table-K`.",
        "",
    ])


def generate(out_dir, target, quiet=False):
    os.makedirs(out_dir, exist_ok=True)
    room = build_room()
    dungeon = build_dungeon()
    stress, dims = build_stress(target)
    counts = []
    for fn, lv in (("room.json", room), ("dungeon.json", dungeon), ("stress.json", stress)):
        lv.check()
        path = os.path.join(out_dir, fn)
        with open(path + ".tmp", "w", encoding="utf-8", newline="\n") as f:
            f.write(lv.to_json())
        os.replace(path + ".tmp", path)
        counts.append(len(lv.instances))
        if not quiet:
            per = defaultdict(int)
            for i in lv.instances:
                per[i["block"]] += 1
            print("%-13s %5d instances  %s" % (fn, len(lv.instances), ", ".join("%s %d" % kv for kv in sorted(per.items()))))
    with open(os.path.join(out_dir, "README.md"), "w", encoding="utf-8", newline="\n") as f:
        f.write(readme(counts, dims, target))
    return counts


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stress", type=int, default=2000, metavar="N",
                    help="stress.json gets the smallest room grid with at least N instances (default 2000)")
    ap.add_argument("--out", default=DEFAULT_OUT, help="output folder (default: samples/layouts)")
    ap.add_argument("--check", action="store_true",
                    help="regenerate into a temporary folder and compare bytes with --out; exit 1 on difference")
    ap.add_argument("-q", "--quiet", action="store_true")
    args = ap.parse_args(argv)
    if args.stress < 1:
        ap.error("--stress must be at least 1")
    if not args.check:
        generate(args.out, args.stress, args.quiet)
        return 0
    tmp = tempfile.mkdtemp(prefix="gen_layouts_")
    try:
        generate(tmp, args.stress, quiet=True)
        bad = []
        for fn in sorted(os.listdir(tmp)):
            ref = os.path.join(args.out, fn)
            if not os.path.isfile(ref):
                bad.append("%s: missing in %s" % (fn, args.out))
            elif not filecmp.cmp(os.path.join(tmp, fn), ref, shallow=False):
                bad.append("%s: differs from a fresh generation" % fn)
        for b in bad:
            print("gen_layouts --check: " + b, file=sys.stderr)
        if bad:
            return 1
        print("gen_layouts --check: %d files identical" % len(os.listdir(tmp)))
        return 0
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    sys.exit(main())
