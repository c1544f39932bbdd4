#!/usr/bin/env python3
"""Runs the benchmarks and regenerates docs/benchmarks.md and the README's performance figures from that run
(nothing in either is typed in).

    scripts/benchmarks.py [--build build]            full run: writes docs/benchmarks.md and README.md
    scripts/benchmarks.py --check 0.8 [--build DIR]  short run (CI): fails when a baker/plain ratio is below 0.8
    scripts/benchmarks.py --baseline COMMIT          full run, and the compositing benchmarks (bench_runtime,
                                                     bench_assemble) built from COMMIT run side by side with this
                                                     build's (scripts/baseline.py), alternating, best of 3

The map and grid benchmarks compare the baker with a plain Embree loop written in the benchmark itself
(tests/bench_map_bake.cpp, tests/bench_grid_bake.cpp): same heightfield, same rays, rtcOccluded1, default
scene flags, in the same process, best of alternating repeats.
"""
import argparse
import json
import os
import platform
import re
import subprocess
import sys
import time

from baseline import baseline_build

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_json(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def composite_rows(out):
    """The rows of a compositing benchmark's text table, keyed by workload: bench_runtime's
    (model, lookup, seconds, evaluations, evaluations/s) and bench_assemble's (instances, composite s, write s,
    total s, evaluations, evaluations/s, ms per instance). Both print these columns since they were written."""
    rows = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) == 5 and f[0] in ("cone", "simple"):
            rows[f"bench_runtime, {f[0]}"] = (float(f[3]), float(f[4]))
        elif len(f) == 7 and f[0].isdigit():
            rows[f"bench_assemble, {f[0]} instances"] = (float(f[4]), float(f[5]))
    return rows


def side_by_side(commit, bench, repeat=3):
    """Fastest of `repeat` alternating runs of each compositing benchmark, built at `commit` and here:
    per workload (evaluations, baseline evaluations/s, these evaluations/s)."""
    print(f"building the compositing benchmarks at {commit}", flush=True)
    base = os.path.join(baseline_build(commit, ["bench_runtime", "bench_assemble"]), "tests")
    best = {}
    for _ in range(repeat):
        for who, folder in (("base", base), ("this", bench)):
            for cmd in (["bench_runtime"], ["bench_assemble", "--sizes", "250,1000"]):
                out = subprocess.run([os.path.join(folder, cmd[0])] + cmd[1:], check=True, capture_output=True,
                                     text=True).stdout
                for k, (ev, rate) in composite_rows(out).items():
                    e = best.setdefault(k, {})
                    e[who + "Evaluations"] = ev
                    e[who] = max(e.get(who, 0.0), rate)
    return {k: v for k, v in best.items() if "base" in v and "this" in v}


def cpu_name():
    try:
        with open("/proc/cpuinfo") as f:
            return next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        return platform.processor() or "unknown CPU"


def embree_version():
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "libembree3-3"], capture_output=True, text=True).stdout
        return out.split("+")[0].split("-")[0] or "3"
    except OSError:
        return "3"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--check", type=float, help="short run; exit 1 when a ratio is below this")
    ap.add_argument("--baseline", metavar="COMMIT", help="also run the compositing benchmarks built from COMMIT, side by side")
    a = ap.parse_args()
    bench = os.path.join(a.build, "tests")
    for b in ("bench_map_bake", "bench_grid_bake", "bench_assemble", "bench_runtime"):
        if not os.path.exists(os.path.join(bench, b)):
            sys.exit(f"{os.path.join(bench, b)} missing: configure with -DAOBAKE_BENCHMARKS=ON and build first")

    if a.check is not None:
        m = run_json([os.path.join(bench, "bench_map_bake"), "--resolution", "256", "--repeat", "3", "--json"])
        g = run_json([os.path.join(bench, "bench_grid_bake"), "--points", "24", "--repeat", "3", "--json"])
        bad = False
        for name, r in (("map", m), ("grid", g)):
            ok = r["ratio"] >= a.check
            bad |= not ok
            print(f"{name} bake: baker {r['baker']['raysPerSecond']:.3g} rays/s, plain Embree loop "
                  f"{r['plain']['raysPerSecond']:.3g} rays/s, ratio {r['ratio']:.3f} "
                  f"({'ok' if ok else 'BELOW'} {a.check})")
        sys.exit(1 if bad else 0)

    t0 = time.monotonic()
    print("map bake benchmark", flush=True)
    m = run_json([os.path.join(bench, "bench_map_bake"), "--json"])
    print("grid bake benchmark", flush=True)
    g = run_json([os.path.join(bench, "bench_grid_bake"), "--json"])
    print("assembly benchmark", flush=True)
    out = subprocess.run([os.path.join(bench, "bench_assemble")], check=True, capture_output=True, text=True).stdout
    asm = []
    for line in out.splitlines():
        f = line.split()
        if len(f) == 7 and f[0].isdigit():
            asm.append([int(f[0])] + [float(x) for x in f[1:]])

    print("run-time library benchmark", flush=True)
    rtb = run_json([os.path.join(bench, "bench_runtime"), "--json"])
    sbs = side_by_side(a.baseline, bench) if a.baseline else {}

    machine = (f"{os.cpu_count()} cores of an {cpu_name()}, {platform.system()} {platform.release()}, "
               f"Embree {embree_version()}, Release build")
    md = ["# Benchmarks\n",
          f"Regenerated by `scripts/benchmarks.py` on {time.strftime('%Y-%m-%d')} ({time.monotonic() - t0:.0f} s): "
          f"{machine}. Every figure below was printed by that run.\n",
          "## Map bake against a plain Embree loop (`build/tests/bench_map_bake`)\n",
          f"The heightfield y = 0.15 sin(25u) cos(31v) + 0.05 sin(97u + 53v) over the unit square ({m['triangles']:,} "
          f"triangles, UV = (u, v)), a {m['resolution']} x {m['resolution']} map ({m['coveredTexels']:,} covered texels), "
          f"{m['samples']} samples per texel, D = {m['distance']:g}, {m['threads']} threads, best of {m['repeat']} "
          "alternating runs. The plain loop is written in the benchmark: its own Embree scene with default flags "
          "and build quality, `rtcOccluded1` for every ray, the same origins and directions, TBB over texels. "
          "The baker's scene has default flags too (the map bake casts in a frame near its block instead of "
          "with robust traversal: `bake/trace/ray_scene.cpp`) and casts its rays as streams of 16 texels "
          "(`rtcOccluded1M`; each texel's first 4 rays with `rtcIntersect1M`, whose closest hits tell back faces "
          "for the inside flag, and its first 16 where one of those 4 hits a back face).\n",
          "| | rays | seconds | rays/s | hits |",
          "|---|---|---|---|---|",
          f"| plain Embree loop | {m['plain']['rays']:,.0f} | {m['plain']['seconds']:.3f} | {m['plain']['raysPerSecond']:.3g} | {m['plain']['hits']:,} |",
          f"| aobake `bakeAo` | {m['baker']['rays']:,} | {m['baker']['seconds']:.3f} | {m['baker']['raysPerSecond']:.3g} | {m['baker']['hits']:,} |",
          "",
          f"Ratio baker/plain: **{m['ratio']:.3f}**.\n",
          "## Grid bake against a plain Embree loop (`build/tests/bench_grid_bake`)\n",
          f"The same block, a {g['res'][0]} x {g['res'][1]} x {g['res'][2]} grid ({g['points']:,} points), {g['samples']} "
          f"full-sphere rays per point, D = {g['distance']:g}; the plain loop as above. Both cast only from the "
          f"{g['reached']:,} points within D of the block's box (from the others every ray misses: A = 0 without a ray). The baker's time includes "
          f"the interior fill ({g['baker']['interiorFilled']} points) and the border renormalization; it casts each "
          "point's rays 16 at a time (`rtcOccluded16`, the first 16 with `rtcIntersect16`).\n",
          "| | rays | seconds | rays/s | hits |",
          "|---|---|---|---|---|",
          f"| plain Embree loop | {g['plain']['rays']:,.0f} | {g['plain']['seconds']:.3f} | {g['plain']['raysPerSecond']:.3g} | {g['plain']['hits']:,} |",
          f"| aobake `bakeGrid` | {g['baker']['rays']:,} | {g['baker']['seconds']:.3f} | {g['baker']['raysPerSecond']:.3g} | {g['baker']['hits']:,} |",
          "",
          f"Ratio grid/plain: **{g['ratio']:.3f}**.\n",
          "## Assembly against level size (`build/tests/bench_assemble`)\n",
          "Generated layouts of rooms (4 floor tiles, 8 walls, 2 crates each) of three blocks baked at 64 x 64 with "
          "32-point grids, D = 1.\n",
          "| instances | composite s | write s (EXR + PNG per instance) | total s | texel-neighbour evaluations | evaluations/s | composite ms per instance |",
          "|---|---|---|---|---|---|---|"]
    for r in asm:
        md.append(f"| {r[0]} | {r[1]:.2f} | {r[2]:.2f} | {r[3]:.2f} | {r[4]:.3g} | {r[5]:.3g} | {r[6]:.2f} |")
    md.append("")
    mv = rtb["move"]
    md += ["## The run-time library (`build/tests/bench_runtime`)\n",
           f"`aobake::Runtime` (what the C API wraps) on the sample dungeon: {rtb['instances']} instances of "
           f"{rtb['blocks']} blocks baked at {rtb['resolution']} x {rtb['resolution']} with {rtb['gridPoints']}-point "
           "grids, D = 1, plane lookup, every instance composited into memory (no files). The level's first "
           f"composite (cone) takes {rtb['first']['seconds']:.3f} s ({rtb['first']['evaluationsPerSecond']:.3g} "
           "evaluations/s): it also makes the owner tables (which neighbour's solid each grid point lies in), which "
           "the Runtime keeps until a change near them. The table is the fastest of the composites after it.\n",
           "| model | seconds | texel-neighbour evaluations | evaluations/s |",
           "|---|---|---|---|"]
    for r in rtb["models"]:
        md.append(f"| {r['model']} | {r['seconds']:.3f} | {r['evaluations']:.4g} | {r['evaluationsPerSecond']:.3g} |")
    md += ["",
           f"Moving the crate `{mv['instance']}` by 1 cm marks {mv['marked']} of {rtb['instances']} maps dirty (the "
           f"instances whose texels lie within its grid box, old and new place); recompositing them takes "
           f"{mv['seconds']:.3f} s against {mv['allSeconds']:.3f} s for every instance ({mv['allSeconds'] / mv['seconds']:.1f}x; "
           f"{1e3 * mv['seconds'] / mv['marked']:.2f} ms per map against {1e3 * mv['allSeconds'] / rtb['instances']:.2f}). One call for one small instance (`{rtb['one']['instance']}`) "
           f"takes {rtb['one']['seconds'] * 1000:.1f} ms (the fixed cost of a call, with the owner tables kept: the "
           "neighbour search and the tiles' boxes; what the compositor derives from each block is made once, at load).\n"]
    if sbs:
        md += [f"## Compositing side by side with commit `{a.baseline}`\n",
               f"`bench_runtime` and `bench_assemble` as built from commit `{a.baseline}` (scripts/baseline.py: its own "
               "sources and CMake files, in a worktree) and from this one, run alternately in this run, the fastest "
               "of 3 each. *Evaluations* must match: the same work.\n",
               f"| benchmark | evaluations ({a.baseline}) | evaluations (this) | evaluations/s ({a.baseline}) | evaluations/s (this) | ratio |",
               "|---|---|---|---|---|---|"]
        for k, v in sbs.items():
            same = v["baseEvaluations"] == v["thisEvaluations"]
            if not same:
                print(f"warning: {k}: {a.baseline} evaluates {v['baseEvaluations']:.4g}, this build {v['thisEvaluations']:.4g}")
            md.append(f"| {k} | {v['baseEvaluations']:.4g} | {v['thisEvaluations']:.4g} | {v['base']:.3g} | {v['this']:.3g} | "
                      + (f"**{v['this'] / v['base']:.2f}x** |" if same else f"{v['this'] / v['base']:.2f}x (not the same work) |"))
        md.append("")
    md.append("CI runs `scripts/benchmarks.py --check 0.8` (a 256 x 256 map and a 24-point grid), which fails when "
              "either ratio is below 0.8.\n")
    with open(os.path.join(ROOT, "docs", "benchmarks.md"), "w") as f:
        f.write("\n".join(md))

    perf = (f"`build/tests/bench_map_bake` bakes a {m['triangles']:,}-triangle heightfield at {m['resolution']} x "
            f"{m['resolution']} with {m['samples']} samples (D = {m['distance']:g}) and, in the same run, casts the same "
            f"rays in a plain `rtcOccluded1` Embree loop written in the benchmark. On {machine.split(', Embree')[0]}: "
            f"{m['baker']['raysPerSecond']:.3g} rays/s against {m['plain']['raysPerSecond']:.3g}, ratio baker/plain "
            f"**{m['ratio']:.3f}**. `build/tests/bench_grid_bake` does the same for a {g['points']:,}-point grid "
            f"({g['samples']} rays per point): {g['baker']['raysPerSecond']:.3g} rays/s against "
            f"{g['plain']['raysPerSecond']:.3g}, ratio **{g['ratio']:.3f}** (the fill and renormalization included). "
            f" The run-time library (`build/tests/bench_runtime`, the sample dungeon, {rtb['instances']} instances at "
            f"{rtb['resolution']} x {rtb['resolution']}) composites {rtb['models'][0]['evaluationsPerSecond']:.3g} "
            f"texel-neighbour evaluations/s with the default cone model and plane lookup "
            f"({rtb['first']['evaluationsPerSecond']:.3g} in the level's first composite, which also makes the owner tables); moving one crate by 1 cm "
            f"marks {mv['marked']} maps, recomposited in {mv['seconds']:.3f} s against {mv['allSeconds']:.3f} s for all. "
            + (f" Side by side with commit `{a.baseline}` in the same run: "
               + ", ".join(f"{k} {v['this'] / v['base']:.2f}x" for k, v in sbs.items()) + "." if sbs else "")
            + " Details in `docs/benchmarks.md`; `scripts/benchmarks.py` regenerates both.")
    readme = os.path.join(ROOT, "README.md")
    with open(readme) as f:
        text = f.read()
    begin, end = "<!-- benchmarks:begin -->", "<!-- benchmarks:end -->"
    if begin not in text:
        sys.exit("README.md has no benchmarks markers")
    text = re.sub(re.escape(begin) + ".*?" + re.escape(end), begin + "\n" + perf + "\n" + end, text, flags=re.S)
    with open(readme, "w") as f:
        f.write(text)
    print(f"map ratio {m['ratio']:.3f}, grid ratio {g['ratio']:.3f}; wrote docs/benchmarks.md and README.md")


if __name__ == "__main__":
    main()
