#!/usr/bin/env python3
"""Regenerates docs/evaluation.md and its plots: every method's error against its run time, measured
against the truth in this run (README "Evaluation"). Run through scripts/evaluate.sh, which builds first.

  scripts/evaluate.py [--out out/eval] [--quick] [--baseline COMMIT]

Sections:
  1. map bake convergence: 16..4096 samples and --target-error values against a 65536-sample bake, and
     error against whole-process seconds on a 115,200-triangle heightfield (optionally beside another build);
  2. assembly: model x lookup x grid size against the contact-aware `aobake reference` on the sample room
     and dungeon (visible, all-texel and screen-space figures), the lookup's offset, the remaining error
     by cause, a flush seam before and after (scripts/evaluate_assembly.py);
  3. T_clip: the numeric method's points against error and seconds; table size against bilinear error;
  4. thread scaling, 1 against 2 threads.
Every number in the document is printed by this run; nothing is copied from elsewhere.
"""
import argparse
import json
import math
import os
import platform
import re
import resource
import shutil
import statistics
import subprocess
import sys
import time

from baseline import baseline_build  # noqa: E402 (scripts/ is on sys.path when run as a script)
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaluate_assembly  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
AOBAKE = os.path.join(ROOT, "build", "cli", "aobake")
DOCS = os.path.join(ROOT, "docs")


def run(args, **kw):
    """Runs aobake with these arguments and returns (stdout, seconds)."""
    cmd = [AOBAKE] + args
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, **kw)
    dt = time.monotonic() - t0
    if p.returncode != 0:
        sys.exit(f"evaluate: {' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    print("  $ aobake " + " ".join(args[:8]) + (" ..." if len(args) > 8 else "") + f"  ({dt:.1f} s)", flush=True)
    return p.stdout, dt


def compare(a, b, extra=(), full=False):
    """Error figures of `aobake compare` (visible texels; with full, the whole report: overall, all, ...)."""
    out, _ = run(["compare", a, b, "--json", *extra])
    return json.loads(out) if full else json.loads(out)["overall"]


def bake(inputs, outdir, extra):
    out, dt = run(["bake", *inputs, "-o", outdir, "--force", "--json", "-q", *extra])
    return json.loads(out), dt


def loglog(path, title, xlabel, ylabel, series, reference=None):
    plt.figure(figsize=(6.4, 4.2))
    for label, xs, ys, style in series:
        plt.loglog(xs, ys, style, label=label)
    if reference:
        plt.axvline(reference[1], color="grey", linestyle=":", label=reference[0])
    plt.title(title)
    plt.xlabel(xlabel)
    plt.ylabel(ylabel)
    plt.grid(True, which="both", alpha=0.3)
    plt.legend(fontsize=8)
    plt.tight_layout()
    plt.savefig(path, dpi=110)
    plt.close()


def baseline_binary(commit, out):
    """Builds aobake at `commit` (scripts/baseline.py: a git worktree under out/) and returns its path."""
    return os.path.join(baseline_build(commit, ["aobake"], ["-DAOBAKE_BENCHMARKS=OFF"]), "cli", "aobake")


def time_to(rows, target):
    """Whole-process seconds at which RMS reaches `target`, interpolated log-log between the two runs around it."""
    pts = sorted((r["rms"], r["wall"]) for r in rows)
    for (e0, t0), (e1, t1) in zip(pts, pts[1:]):
        if e0 <= target <= e1 and e0 > 0 and e1 > e0:
            f = (math.log(target) - math.log(e0)) / (math.log(e1) - math.log(e0))
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
    return None


def alternate(glb, cases, variants, rounds=3):
    """Runs each case under each variant's environment, alternating, `rounds` times: (case, variant) -> a list of
    (whole-process seconds, page faults, fixed seconds = load + raster + BVH + write, trace seconds)."""
    runs = {}
    for _ in range(rounds):
        for label, args in cases:
            for variant, env in variants:
                d = os.path.join(os.path.dirname(glb), "pages")
                before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_minflt
                t0 = time.monotonic()
                subprocess.run([AOBAKE, "bake", *args, "-o", d, "-q", "--force"], check=True, capture_output=True,
                               env={**os.environ, **env})
                wall = time.monotonic() - t0
                faults = resource.getrusage(resource.RUSAGE_CHILDREN).ru_minflt - before
                name = os.path.splitext(os.path.basename(args[0]))[0]
                with open(os.path.join(d, name + ".bake.json")) as f:
                    ph = json.load(f)["phases"]
                fixed = sum(v for k, v in ph.items() if k in ("load", "raster", "bvh", "write"))
                runs.setdefault((label, variant), []).append((wall, faults, fixed, ph.get("trace", 0.0)))
    return runs


def alternation_table(md, caption, columns, cases, variants, runs):
    """A table of alternate()'s medians: one row per case and variant; columns = [(title, index, format)]."""
    md.append(caption + "\n")
    md.append("| bake | " + " | ".join(c[0] for c in columns) + " |")
    md.append("|---|" + "---|" * len(columns))
    for label, _ in cases:
        for variant, _ in variants:
            rs = runs[(label, variant)]
            cells = [variant] + [format(sorted(r[i] for r in rs)[len(rs) // 2], f) for _, i, f in columns[1:]]
            md.append(f"| {label} | " + " | ".join(cells) + " |")
    md.append("")


def pages_table(glb, common, quick, md):
    """The command line's allocator on transparent huge pages against 4 KiB pages (README, "Which library does
    what"): the same binary, with MALLOC_CONF=thp:never for the second, alternating, median of 3."""
    version = subprocess.run([AOBAKE, "--version"], check=True, capture_output=True, text=True).stdout
    if "transparent huge pages: always" not in version:
        allocator = next((l for l in version.splitlines() if l.startswith("allocator: ")), "allocator: ?")
        md.append("(The allocator's page sizes are not compared: this `aobake` runs on "
                  f"{allocator.removeprefix('allocator: ')}.)\n")
        return
    # A large block, where the fixed phases are most of a bake: the same heightfield with more triangles, 1 sample.
    n = 500 if quick else 1000
    large = os.path.join(os.path.dirname(glb), "heightfield_large.glb")
    made = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "make_heightfield.py"), large, "--n", str(n)],
                          check=True, capture_output=True, text=True).stdout
    triangles = int(re.search(r"(\d+) triangles", made).group(1))
    cases = [("heightfield, 256 samples", [glb, *common, "--samples", "256"]),
             (f"{triangles:,}-triangle heightfield, 1 sample", [large, *common, "--samples", "1"]),
             ("kit stairs.glb (defaults: 512 x 512, 256 samples, grid)", [os.path.join(ROOT, "samples", "kit", "stairs.glb")])]
    variants = [("2 MiB", {}), ("4 KiB", {"MALLOC_CONF": "thp:never"})]
    runs = alternate(glb, cases, variants)
    alternation_table(md, "The command line's allocator (jemalloc on transparent huge pages) against the same binary on "
                      "4 KiB pages (`MALLOC_CONF=thp:never`), median of 3 alternating runs. *Fixed seconds* is load + "
                      "raster + BVH + write from the report's phases.",
                      [("pages", None, None), ("seconds", 0, ".2f"), ("page faults", 1, ","), ("fixed seconds", 2, ".3f")],
                      cases, variants, runs)


def pinning_table(glb, common, md):
    """The command line's threads pinned one per CPU (cli/thread_pinning.h) against the same binary with
    AOBAKE_PIN_THREADS=0, alternating, median of 5."""
    version = subprocess.run([AOBAKE, "--version"], check=True, capture_output=True, text=True).stdout
    line = next((l for l in version.splitlines() if l.startswith("threads ")), "threads: ?")
    if "threads pinned" not in line:
        md.append(f"(Pinned and free threads are not compared: this `aobake` says \"{line}\".)\n")
        return
    cases = [(f"heightfield, {n} samples", [glb, *common, "--samples", str(n)]) for n in (16, 256)]
    cases.append(("kit stairs.glb (defaults)", [os.path.join(ROOT, "samples", "kit", "stairs.glb")]))
    variants = [("pinned", {}), ("free (AOBAKE_PIN_THREADS=0)", {"AOBAKE_PIN_THREADS": "0"})]
    runs = alternate(glb, cases, variants, rounds=5)
    alternation_table(md, f"The command line's threads pinned one per CPU (`aobake --version`: \"{line}\") against the "
                      "same binary with `AOBAKE_PIN_THREADS=0`, median of 5 alternating runs.",
                      [("threads", None, None), ("seconds", 0, ".2f"), ("fixed seconds", 2, ".3f"), ("trace seconds", 3, ".3f")],
                      cases, variants, runs)


def heightfield_section(a, out, docs, md):
    """Error against whole-process seconds on a >= 100k-triangle block, optionally beside another build."""
    print("1b. error against run time on the heightfield", flush=True)
    hdir = os.path.join(out, "hf")
    os.makedirs(hdir, exist_ok=True)
    glb = os.path.join(hdir, "heightfield.glb")
    subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "make_heightfield.py"), glb, "--n", "240"], check=True,
                   capture_output=True)
    res = "128" if a.quick else "256"
    common = ["--resolution", res, "--distance", "0.5", "--no-grid"]
    truthN = "1024" if a.quick else "8192"
    truth_dir = os.path.join(hdir, "truth")
    rep, _ = bake([glb], truth_dir, common + ["--samples", truthN, "--seed", "777"])
    triangles = rep[0]["mesh"]["triangles"]
    truth_est = rep[0]["ao"]["rmsError"]
    truth = os.path.join(truth_dir, "heightfield.ao.exr")
    # 192 as well: the time to RMS 0.01 is interpolated between the runs around it, and RMS 0.01 lies between
    # 192 and 256 samples here (a bracket of 128 to 256 put it too low for both builds).
    fixed = [16, 64, 256] if a.quick else [16, 32, 64, 128, 192, 256, 512, 1024]
    targets = [0.02, 0.01] if a.quick else [0.04, 0.02, 0.01, 0.005]
    builds = [(AOBAKE, "this")] + ([(baseline_binary(a.baseline, out), "base")] if a.baseline else [])
    settings = [["--samples", str(n)] for n in fixed] + [["--target-error", str(e)] for e in targets]

    def repeats(st):
        """The quick settings run 3 times (the median is kept): a single run of a fraction of a second is noisy."""
        return 3 if (st[0] == "--samples" and int(st[1]) <= 256) or (st[0] == "--target-error" and float(st[1]) >= 0.02) else 1

    # The builds' runs alternate, setting by setting, so that a change in the machine's speed during the
    # evaluation reaches both alike.
    rows = {tag: [] for _, tag in builds}
    for st in settings:
        walls = {tag: [] for _, tag in builds}
        for _ in range(repeats(st)):
            for exe, tag in builds:
                d = os.path.join(hdir, tag + "".join(st).replace("--", "-"))
                shutil.rmtree(d, ignore_errors=True)
                t0 = time.monotonic()
                subprocess.run([exe, "bake", glb, "-o", d, "-q", "--force", "--max-samples", "16384", *common, *st],
                               check=True, capture_output=True)
                walls[tag].append(time.monotonic() - t0)
        for _, tag in builds:
            d = os.path.join(hdir, tag + "".join(st).replace("--", "-"))
            with open(os.path.join(d, "heightfield.bake.json")) as f:
                r = json.load(f)
            c = compare(os.path.join(d, "heightfield.ao.exr"), truth)
            rows[tag].append({"setting": " ".join(st), "kind": st[0], "wall": statistics.median(walls[tag]),
                              "rays": r["ao"]["raysCast"], "trace": r["ao"]["seconds"], "rms": c["rms"],
                              "est": r["ao"]["rmsError"], "phases": r.get("phases", {})})
    ours = rows["this"]
    base = rows.get("base")
    md.append(f"### Error against whole-process seconds, {triangles:,}-triangle block\n")
    md.append(f"The benchmark heightfield (`scripts/make_heightfield.py`, {triangles:,} triangles, UV = (u, v)) at {res} x {res}, "
              f"D = 0.5, against a {truthN}-sample bake with another seed (its estimated RMS: {truth_est:.5f}). *Seconds* is "
              "the whole `aobake bake` process (load, raster, BVH, trace, gutter, writing the maps); the settings up to 256 "
              "samples or `--target-error 0.02` are run 3 times and give the median."
              + (f" *Before* is the same command built from commit `{a.baseline}` (before the issue on speed and the "
                 "error estimate), run in this same evaluation, its runs alternating with this build's." if base else "") + "\n")
    md.append("| build | setting | rays | seconds | trace seconds | RMS error | estimated RMS | estimated / measured |")
    md.append("|---|---|---|---|---|---|---|---|")
    for tag, rows in (("this", ours), ("before", base or [])):
        for r in rows:
            md.append(f"| {tag} | {r['setting']} | {r['rays']:,} | {r['wall']:.2f} | {r['trace']:.2f} | {r['rms']:.5f} | "
                      f"{r['est']:.5f} | {r['est'] / r['rms'] if r['rms'] > 0 else float('nan'):.2f} |")
    md.append("")
    if ours and ours[len(fixed) - 1]["phases"]:
        ph = ours[len(fixed) - 1]["phases"]
        md.append(f"Seconds per phase of the {fixed[-1]}-sample bake (`phases` in the report): "
                  + ", ".join(f"{k} {v:.3f}" for k, v in sorted(ph.items(), key=lambda kv: -kv[1])) + ".\n")
    pages_table(glb, common, a.quick, md)
    pinning_table(glb, common, md)
    lines = []
    for tag, rows in (("this", ours), ("before", base or [])):
        for kind, label in (("--samples", "fixed samples"), ("--target-error", "--target-error")):
            t = time_to([r for r in rows if r["kind"] == kind], 0.01)
            lines.append((tag, label, t))
    text = "Time to RMS 0.01 (interpolated between the two runs around it): " + "; ".join(
        f"{tag}, {label}: {t:.2f} s" if t else f"{tag}, {label}: not bracketed" for tag, label, t in lines) + "."
    if base:
        best_this = min((t for tag, _, t in lines if tag == "this" and t), default=None)
        best_base = min((t for tag, _, t in lines if tag == "before" and t), default=None)
        if best_this and best_base:
            text += f" Fastest against fastest: **{best_base / best_this:.2f}x**."
    md.append(text + "\n")
    ser = []
    for tag, rows, mk in (("this", ours, "o"), ("before", base or [], "s")):
        f = [r for r in rows if r["kind"] == "--samples"]
        e = [r for r in rows if r["kind"] == "--target-error"]
        if f:
            ser.append((f"{tag}: fixed samples", [r["wall"] for r in f], [r["rms"] for r in f], mk + "-"))
        if e:
            ser.append((f"{tag}: --target-error", [r["wall"] for r in e], [r["rms"] for r in e], mk + "--"))
    ser.append(("this: estimated RMS (fixed)", [r["wall"] for r in ours if r["kind"] == "--samples"],
                [r["est"] for r in ours if r["kind"] == "--samples"], "x:"))
    loglog(os.path.join(docs, "eval_heightfield_time.png"), f"{triangles:,}-triangle block: RMS against seconds",
           "whole-process seconds", "RMS error (V)", ser)
    md.append("![heightfield: error against seconds](eval_heightfield_time.png)\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "eval"))
    ap.add_argument("--quick", action="store_true", help="smaller settings (a smoke run; numbers not for the docs)")
    ap.add_argument("--baseline", metavar="COMMIT", help="also time the heightfield bakes with aobake built from this "
                    "commit (a git worktree in out/baseline-COMMIT), side by side")
    a = ap.parse_args()
    out = a.out
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    # A quick (smoke) run writes its report and plots beside its outputs, never over the committed docs.
    docs = out if a.quick else DOCS
    os.makedirs(docs, exist_ok=True)
    t_start = time.monotonic()
    kit = os.path.join(ROOT, "samples", "kit")
    md = []
    cpu = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    md.append("# Evaluation: error against run time\n")
    md.append(f"Regenerated by `scripts/evaluate.sh` on {time.strftime('%Y-%m-%d')}, {os.cpu_count()} cores of an {cpu}, "
              f"{platform.system()} {platform.release()}; every figure below was printed by that run "
              f"(`{os.path.relpath(out, ROOT)}` keeps its outputs). Errors are in V = 1 - AO, over covered texels (section 1) "
              f"and over the texels no neighbour hides (section 2).\n")

    # ---- 1. Map bake convergence ---------------------------------------------------------------------------
    print("1. map bake convergence", flush=True)
    res = "64" if a.quick else "128"
    block = os.path.join(kit, "stairs.glb")
    common = ["--resolution", res, "--distance", "1", "--no-grid"]
    truthN = "4096" if a.quick else "65536"
    truth_dir = os.path.join(out, "conv", "truth")
    bake([block], truth_dir, common + ["--samples", truthN, "--seed", "12345"])
    truth_map = os.path.join(truth_dir, "stairs.ao.exr")
    rows = []
    for n in [16, 64, 256, 1024, 4096]:
        d = os.path.join(out, "conv", f"n{n}")
        rep, dt = bake([block], d, common + ["--samples", str(n)])
        c = compare(os.path.join(d, "stairs.ao.exr"), truth_map)
        est = rep[0]["ao"]["rmsError"]
        rows.append(("samples", n, rep[0]["ao"]["seconds"], c["rms"], c["maxAbs"], est, rep[0]["ao"]["raysCast"]))
        triangles = rep[0]["mesh"]["triangles"]
    for e in [0.05, 0.02, 0.01, 0.005]:
        d = os.path.join(out, "conv", f"e{e}")
        rep, dt = bake([block], d, common + ["--target-error", str(e), "--max-samples", "16384"])
        c = compare(os.path.join(d, "stairs.ao.exr"), truth_map)
        rows.append(("target-error", e, rep[0]["ao"]["seconds"], c["rms"], c["maxAbs"], rep[0]["ao"]["rmsError"],
                     rep[0]["ao"]["raysCast"]))
    md.append("## 1. Map bake convergence\n")
    md.append(f"Block `samples/kit/stairs.glb` ({triangles} triangles) at {res} x {res}, D = 1, against a {truthN}-sample bake "
              "with another seed. *Estimated* is the bake's own RMS of its per-texel standard-error estimate (the "
              "half-split estimate: the two halves of the texel's scrambled Sobol sequence, README \"AO\"); the issue's "
              "bound for estimated / measured is [0.8, 1.5] (the binomial bound used before gave 3.2 to 13).\n")
    md.append("| setting | rays | seconds | RMS error | max error | estimated RMS | estimated / measured |")
    md.append("|---|---|---|---|---|---|---|")
    for kind, v, sec, rms, mx, est, rays in rows:
        label = f"{v} samples" if kind == "samples" else f"--target-error {v}"
        md.append(f"| {label} | {rays:,} | {sec:.2f} | {rms:.5f} | {mx:.4f} | {est:.5f} | {est / rms if rms > 0 else float('nan'):.2f} |")
    md.append("")
    fixed = [r for r in rows if r[0] == "samples"]
    adapt = [r for r in rows if r[0] == "target-error"]
    loglog(os.path.join(docs, "eval_map_convergence.png"), "Map bake: error against seconds", "seconds", "error (V)",
           [("fixed samples: RMS", [r[2] for r in fixed], [r[3] for r in fixed], "o-"),
            ("fixed samples: max", [r[2] for r in fixed], [r[4] for r in fixed], "o--"),
            ("target error: RMS", [r[2] for r in adapt], [r[3] for r in adapt], "s-"),
            ("target error: max", [r[2] for r in adapt], [r[4] for r in adapt], "s--"),
            ("fixed samples: estimated RMS", [r[2] for r in fixed], [r[5] for r in fixed], "x:")])
    md.append("![map bake convergence](eval_map_convergence.png)\n")
    heightfield_section(a, out, docs, md)

    # ---- 2. Assembly against the reference -----------------------------------------------------------------
    print("2. assembly against the reference", flush=True)
    evaluate_assembly.section(evaluate_assembly.Ctx(run, compare, loglog, ROOT, out, docs, a.quick), md)

    # ---- 3. T_clip ------------------------------------------------------------------------------------------
    print("3. T_clip", flush=True)
    tout, _ = run(["tclip", "-o", os.path.join(out, "tclip_numeric.exr"), "--method", "numeric", "--points",
                   "65536" if a.quick else "262144"])
    numeric = [(int(m.group(1)), float(m.group(2)), float(m.group(3)))
               for m in re.finditer(r"^\s+(\d+)\s+([0-9.e+-]+)\s+([0-9.e+-]+)\s*$", tout, re.M)]
    sizes = []
    for s in [8, 16, 32, 64, 128, 256]:
        sout, _ = run(["tclip", "-o", os.path.join(out, f"tclip{s}.exr"), "--size", str(s)])
        sizes.append((s, float(re.search(r"closed form: ([0-9.e+-]+)", sout).group(1))))
    md.append("## 3. T_clip\n")
    md.append("The numeric method (the thesis's points on the sphere, cosine-weighted: a spherical Fibonacci lattice) "
              "against the closed form, at the 64 x 64 table's texel centres:\n")
    md.append("| points | max error | seconds |")
    md.append("|---|---|---|")
    for p, e, s in numeric:
        md.append(f"| {p:,} | {e:.3e} | {s:.3f} |")
    md.append("\nThe closed-form table's worst bilinear-interpolation error against the closed form, by table size (the "
              "worst cells are the corners c = ±1, A near 1/2, where T behaves like sqrt(1 ± c)):\n")
    md.append("| table size | worst bilinear error |")
    md.append("|---|---|")
    for s, e in sizes:
        md.append(f"| {s} x {s} | {e:.3e} |")
    md.append("")
    plt.figure(figsize=(9.6, 3.8))
    plt.subplot(1, 2, 1)
    plt.loglog([n[2] for n in numeric], [n[1] for n in numeric], "o-")
    for p, e, s in numeric:
        plt.annotate(f"{p}", (s, e), fontsize=7)
    plt.title("T_clip numeric: error against seconds")
    plt.xlabel("seconds (64 x 64 table)")
    plt.ylabel("max error")
    plt.grid(True, which="both", alpha=0.3)
    plt.subplot(1, 2, 2)
    plt.loglog([s[0] for s in sizes], [s[1] for s in sizes], "s-")
    plt.title("T_clip table: bilinear error against size")
    plt.xlabel("table size")
    plt.ylabel("worst bilinear error")
    plt.grid(True, which="both", alpha=0.3)
    plt.tight_layout()
    plt.savefig(os.path.join(docs, "eval_tclip.png"), dpi=110)
    plt.close()
    md.append("![T_clip numeric method and table size](eval_tclip.png)\n")

    # ---- 4. Thread scaling ----------------------------------------------------------------------------------
    print("4. thread scaling", flush=True)
    tr = []
    for t in [1, 2]:
        reps, dt = bake([os.path.join(kit, "arch.glb")], os.path.join(out, f"threads{t}"),
                        ["--resolution", "256", "--samples", "256", "--distance", "1", "--threads", str(t)])
        tr.append((t, reps[0]["ao"]["seconds"], reps[0]["ao"]["raysPerSecond"], reps[0]["grid"]["seconds"], dt))
        thread_grid = reps[0]["parameters"]["grid"]["points"]
    md.append("## 4. Thread scaling\n")
    md.append(f"`samples/kit/arch.glb`, 256 x 256, 256 samples, a {thread_grid}-point grid:\n")
    md.append("| threads | map seconds | rays/s | grid seconds | whole command seconds |")
    md.append("|---|---|---|---|---|")
    for t, s, r, g, dt in tr:
        md.append(f"| {t} | {s:.2f} | {r:.3g} | {g:.2f} | {dt:.2f} |")
    md.append(f"\nSpeed-up of the map bake with 2 threads: {tr[0][1] / tr[1][1]:.2f}x. The outputs are bit-identical for "
              "both thread counts (tests `MapBake.BitIdenticalForOneAndTwoThreads`, `CliBake.PixelsAreBitIdenticalForOneAndTwoThreads`).\n")

    md.append(f"---\nThis run took {time.monotonic() - t_start:.0f} s.\n")
    path = os.path.join(docs, "evaluation.md")
    with open(path, "w") as f:
        f.write("\n".join(md))
    print(f"wrote {os.path.relpath(path, ROOT)} in {time.monotonic() - t_start:.0f} s")


if __name__ == "__main__":
    main()
