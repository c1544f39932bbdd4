"""Section 2 of docs/evaluation.md: the assembly against the contact-aware reference (scripts/evaluate.py
calls section()). Every figure is measured in the run:

  2.1 model (cone, simple) x lookup (plane, plain) x grid size, on the sample room and dungeon: visible-texel
      RMS and p99, all-texel RMS, screen-space RMS over the six fixed cameras of `aobake preview --views`,
      grid seconds, assembly seconds; plots of error against seconds;
  2.2 the plane lookup's offset along the normal;
  2.3 the remaining visible error by cause (the room): the product of overlapping occluders (each
      neighbour's exact occlusion, from pair references, multiplied, against the whole level traced),
      each pair's own error (one neighbour alone: grid and cone), receivers within one grid cell of a
      neighbour's solid (`assemble --diagnostics`), the blocks' own maps;
  2.4 a flush seam before (plain lookup) and after (plane lookup), as pictures.

Maps and grids are read with OpenImageIO's Python module and numpy (Debian's python3-openimageio,
python3-numpy; scripts/evaluate.sh installs them).
"""
import json
import os
import shutil

import numpy as np
import OpenImageIO as oiio


def read_plane(path, channel=0):
    img = oiio.ImageInput.open(path)
    if img is None:
        raise SystemExit(f"evaluate: cannot read {path}: {oiio.geterror()}")
    px = img.read_image(format="float")
    img.close()
    return px[..., channel]


class Ctx:
    """What the section needs from scripts/evaluate.py: the aobake runner, the compare helper, the plot
    helper, the output and docs folders, and whether this is a quick (smoke) run."""

    def __init__(self, run, compare, loglog, root, out, docs, quick):
        self.run, self.compare, self.loglog = run, compare, loglog
        self.root, self.out, self.docs, self.quick = root, out, docs, quick


def write_layout(src, path, instances=None, blocks_dir="baked"):
    with open(src) as f:
        lay = json.load(f)
    if instances is not None:
        lay["instances"] = instances
    used = sorted(set(i["block"] for i in lay["instances"]))
    lay["blocks"] = {b: os.path.join(blocks_dir, b + ".bake.json") for b in used}
    with open(path, "w") as f:
        json.dump(lay, f, indent=1)
    return lay


def screen_space(ctx, manifest, ref_manifest, picture):
    """Mean over the six fixed views of the screen-space figures of `preview --compare`."""
    size = "320x180" if ctx.quick else "640x360"
    out, _ = ctx.run(["preview", manifest, "--compare", ref_manifest, "--views", "--json", "--ao-only", "--ss", "1",
                      "--size", size, "-o", picture, "-q"])
    return json.loads(out)["mean"]


def section(ctx, md):
    run, compare = ctx.run, ctx.compare
    kit = os.path.join(ctx.root, "samples", "kit")
    layouts = ["room"] if ctx.quick else ["room", "dungeon"]
    srcs = {l: os.path.join(ctx.root, "samples", "layouts", l + ".json") for l in layouts}
    used = {}
    for l in layouts:
        with open(srcs[l]) as f:
            used[l] = sorted(set(i["block"] for i in json.load(f)["instances"]))
    every = sorted(set(b for l in layouts for b in used[l]))
    mres = "64" if ctx.quick else "256"
    msamples = "64" if ctx.quick else "256"
    rsamples = "64" if ctx.quick else "512"
    grid_sizes = [8, 16] if ctx.quick else [8, 16, 32, 64]
    default_grid = 16 if ctx.quick else 32
    base = os.path.join(ctx.out, "asm")

    # Bake the kit once per grid size (the maps are the same; the grids differ).
    grid_seconds = {}  # (layout, g) -> seconds of the grids of the blocks the layout uses
    grid_points = {}
    for g in grid_sizes:
        bdir = os.path.join(base, f"g{g}", "baked")
        out, _ = run(["bake", *[os.path.join(kit, b + ".glb") for b in every], "-o", bdir, "--force", "--json", "-q",
                      "--resolution", mres, "--samples", msamples, "--distance", "1", "--grid", str(g)])
        reps = {r["block"]: r for r in json.loads(out)}
        for l in layouts:
            grid_seconds[(l, g)] = sum(reps[b]["grid"]["seconds"] for b in used[l])
            grid_points[(l, g)] = sum(np.prod(reps[b]["grid"]["resolution"]) for b in used[l])
        rays_per_point = reps[every[0]]["grid"]["raysPerPoint"]
        for l in layouts:
            write_layout(srcs[l], os.path.join(base, f"g{g}", l + ".json"))

    # The truth: each level ray-traced with its contacts classified (the maps do not depend on the grid).
    refs = {}
    for l in layouts:
        rdir = os.path.join(base, "reference_" + l)
        out, _ = run(["reference", os.path.join(base, f"g{default_grid}", l + ".json"), "-o", rdir, "--samples", rsamples,
                      "--json", "-q"])
        m = json.loads(out)
        est = np.sqrt(np.mean([e["rmsError"] ** 2 for e in m["instances"]]))
        covered = m["totals"]["hiddenTexels"]
        refs[l] = {"manifest": os.path.join(rdir, "manifest.json"), "seconds": m["seconds"], "est": est,
                   "hidden": m["totals"]["hiddenTexels"], "contact": m["totals"]["contactTexels"],
                   "enclosed": m["totals"]["enclosedTexels"], "instances": len(m["instances"])}

    # The hidden texels against what a literal reference (--contact 0, every texel's own AO) calls open:
    # the share of the texels with literal V >= 0.5 that stay visible (the bound: at least 90 %).
    open_kept = {}
    for l in layouts:
        ldir = os.path.join(base, "reference_literal_" + l)
        run(["reference", os.path.join(base, f"g{default_grid}", l + ".json"), "-o", ldir, "--samples", rsamples,
             "--contact", "0", "-q"])
        with open(refs[l]["manifest"]) as f:
            rm = json.load(f)
        kit_dir = os.path.join(base, f"g{default_grid}", "baked")
        n_open = n_kept = 0
        covered_of = {}  # block -> covered mask, read once per block
        for e in rm["instances"]:
            if e["block"] not in covered_of:
                covered_of[e["block"]] = read_plane(os.path.join(kit_dir, e["block"] + ".position.exr"), 3) > 0.5
            covered = covered_of[e["block"]]
            literal = read_plane(os.path.join(ldir, e["name"] + ".ao.exr"))
            hidden = read_plane(os.path.join(os.path.dirname(refs[l]["manifest"]), e["hidden"])) > 0.5
            is_open = covered & (literal >= 0.5)
            n_open += int(is_open.sum())
            n_kept += int((is_open & ~hidden).sum())
        open_kept[l] = (n_open, n_kept)

    # 2.1 model x lookup x grid.
    results = []
    variants = [("cone", "plane"), ("cone", "plain"), ("simple", "plane"), ("simple", "plain")]
    for l in layouts:
        for g in grid_sizes:
            lay = os.path.join(base, f"g{g}", l + ".json")
            for model, lookup in variants:
                adir = os.path.join(base, f"g{g}", f"{l}_{model}_{lookup}")
                out, _ = run(["assemble", lay, "-o", adir, "--json", "-q", "--model", model, "--lookup", lookup])
                am = json.loads(out)
                c = compare(os.path.join(adir, "manifest.json"), refs[l]["manifest"], full=True)
                ss = screen_space(ctx, os.path.join(adir, "manifest.json"), refs[l]["manifest"],
                                  os.path.join(adir, "screen.png"))
                results.append({"layout": l, "g": g, "model": model, "lookup": lookup, "c": c, "ss": ss,
                                "grid_s": grid_seconds[(l, g)], "asm_s": am["compositeSeconds"], "total_s": am["seconds"],
                                "points": grid_points[(l, g)]})

    md.append("## 2. Assembly against the reference\n")
    md.append(f"Layouts `samples/layouts/{{{','.join(layouts)}}}.json`, maps {mres} x {mres} with {msamples} samples, D = 1, "
              f"grids of {rays_per_point} rays per point. The truth is `aobake reference` of the same level with "
              f"{rsamples} samples per texel and the same texels; its hidden texels (in contact with another instance, "
              "or enclosed: DESIGN.md section 5) get V = 0 and are left out of the *visible* figures, the headline. "
              "*All* is every covered texel. *Screen* is the mean over the six fixed cameras of `aobake preview --views` "
              "(four three-quarter views, top, eye height) of the RMS of the per-pixel V difference over the pixels "
              "that show geometry. *Grid seconds* bakes the grids of the blocks the layout uses (once per kit); "
              "*assembly seconds* composites the level.\n")
    md.append("| layout | instances | reference seconds | hidden texels (contact, enclosed) | reference's estimated RMS |")
    md.append("|---|---|---|---|---|")
    for l in layouts:
        r = refs[l]
        md.append(f"| {l} | {r['instances']} | {r['seconds']:.1f} | {r['hidden']:,} ({r['contact']:,}, {r['enclosed']:,}) | "
                  f"{r['est']:.4f} |")
    md.append("")
    md.append("Hidden texels against a literal reference (`--contact 0`: every texel keeps its own traced AO): of the "
              "covered texels that it calls open (V >= 0.5), "
              + "; ".join(f"{l}: {open_kept[l][1]:,} of {open_kept[l][0]:,} ({100.0 * open_kept[l][1] / max(open_kept[l][0], 1):.1f} %)"
                          for l in layouts)
              + " stay visible; the hidden rest are the contacts and enclosed texels.\n")
    md.append("| layout | grid points | model | lookup | visible RMS | visible p99 | all RMS | screen RMS | screen p99 | "
              "grid seconds | assembly seconds |")
    md.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in results:
        c = r["c"]
        md.append(f"| {r['layout']} | {r['g']} | {r['model']} | {r['lookup']} | {c['overall']['rms']:.4f} | "
                  f"{c['overall']['p99']:.4f} | {c['all']['rms']:.4f} | {r['ss']['rms']:.4f} | {r['ss']['p99']:.4f} | "
                  f"{r['grid_s']:.2f} | {r['asm_s']:.3f} |")
    md.append("")
    for l in layouts:
        best = min((r for r in results if r["layout"] == l), key=lambda r: r["c"]["overall"]["rms"])
        dflt = next(r for r in results if r["layout"] == l and r["g"] == default_grid and r["model"] == "cone"
                    and r["lookup"] == "plane")
        plain = next(r for r in results if r["layout"] == l and r["g"] == default_grid and r["model"] == "cone"
                     and r["lookup"] == "plain")
        md.append(f"- **{l}**: the best visible RMS is {best['c']['overall']['rms']:.4f} ({best['model']}, {best['lookup']}, "
                  f"{best['g']}-point grids). At the default settings ({default_grid}-point grids, cone, plane) the visible "
                  f"RMS is {dflt['c']['overall']['rms']:.4f} (plain lookup: {plain['c']['overall']['rms']:.4f}), the screen-space "
                  f"RMS {dflt['ss']['rms']:.4f} (plain: {plain['ss']['rms']:.4f}); the reference's own estimated RMS "
                  f"({refs[l]['est']:.4f}, a binomial bound that Sobol sampling beats, section 1) is "
                  f"{refs[l]['est'] / dflt['c']['overall']['rms']:.2f} of that error.")
    md.append("")
    for l in layouts:
        series = []
        for (model, lookup), style in zip(variants, ["o-", "s--", "^:", "v-."]):
            rs = [r for r in results if r["layout"] == l and r["model"] == model and r["lookup"] == lookup]
            series.append((f"{model}, {lookup}: visible RMS", [r["grid_s"] + r["asm_s"] for r in rs],
                           [r["c"]["overall"]["rms"] for r in rs], style))
        rs = [r for r in results if r["layout"] == l and r["model"] == "cone" and r["lookup"] == "plane"]
        series.append(("cone, plane: screen RMS", [r["grid_s"] + r["asm_s"] for r in rs], [r["ss"]["rms"] for r in rs], "x-"))
        ctx.loglog(os.path.join(ctx.docs, f"eval_assembly_{l}.png"),
                   f"{l}: assembly against the reference (grids {grid_sizes[0]}..{grid_sizes[-1]} points)",
                   "seconds (grids of the blocks + assembly)", "error (V)", series, ("reference bake", refs[l]["seconds"]))
        md.append(f"![{l}: assembly error against seconds](eval_assembly_{l}.png)\n")

    # 2.2 the plane lookup's offset along n.
    md.append("### 2.2 Offset of the plane lookup\n")
    md.append(f"`--lookup-offset F` takes the plane lookup's trilinear weights F grid spacings along the normal (the "
              f"tangent plane stays at the texel). Cone model, {default_grid}-point grids:\n")
    md.append("| layout | offset | visible RMS | visible p99 | screen RMS |")
    md.append("|---|---|---|---|---|")
    offsets = {}
    for l in layouts:
        lay = os.path.join(base, f"g{default_grid}", l + ".json")
        for f in [0.0, 0.25, 0.5]:
            if f == 0.0:
                r = next(r for r in results if r["layout"] == l and r["g"] == default_grid and r["model"] == "cone"
                         and r["lookup"] == "plane")
                c, ss = r["c"], r["ss"]
            else:
                adir = os.path.join(base, f"g{default_grid}", f"{l}_offset{f}")
                run(["assemble", lay, "-o", adir, "-q", "--lookup-offset", str(f)])
                c = compare(os.path.join(adir, "manifest.json"), refs[l]["manifest"], full=True)
                ss = screen_space(ctx, os.path.join(adir, "manifest.json"), refs[l]["manifest"], os.path.join(adir, "screen.png"))
            offsets[(l, f)] = c["overall"]["rms"]
            md.append(f"| {l} | {f} | {c['overall']['rms']:.4f} | {c['overall']['p99']:.4f} | {ss['rms']:.4f} |")
    gain = max(offsets[(l, 0.0)] - min(offsets[(l, f)] for f in [0.25, 0.5]) for l in layouts)
    if gain <= 0:
        md.append(f"\nNo offset does better than none on these levels (the best loses {-gain:.4f} visible RMS), so the "
                  "default stays 0.\n")
    else:
        md.append(f"\nThe best offset gains at most {gain:.4f} visible RMS over no offset on these levels, "
                  + ("within the reference's noise, so the default stays 0.\n" if gain < 0.002 else "so it is worth a look.\n"))

    # 2.2b where the grid's layers fall: the same kit at grid sizes around the default.
    align_sizes = [] if ctx.quick else [24, 28, 32, 36, 40, 48]
    if align_sizes:
        md.append("### 2.3 Grid size and where its layers fall\n")
        md.append("Which grid layers lie just in front of or behind a face (a wall's, a floor's top) changes with the grid "
                  "size, and the plane lookup's error with it. Cone model, plane lookup, the same maps and references:\n")
        md.append("| grid points | wall grid points (x, y, z) | room visible RMS | room screen RMS | dungeon visible RMS | "
                  "dungeon screen RMS |")
        md.append("|---|---|---|---|---|---|")
        for g in align_sizes:
            bdir = os.path.join(base, f"g{g}", "baked")
            if g not in grid_sizes:
                run(["bake", *[os.path.join(kit, b + ".glb") for b in every], "-o", bdir, "--force", "-q",
                     "--resolution", mres, "--samples", msamples, "--distance", "1", "--grid", str(g)])
            with open(os.path.join(bdir, "wall.bake.json")) as f:
                wres = json.load(f)["grid"]["resolution"]
            row = [str(g), " x ".join(str(v) for v in wres)]
            for l in layouts:
                lay = os.path.join(base, f"g{g}", l + ".json")
                write_layout(srcs[l], lay)
                r = next((r for r in results if r["layout"] == l and r["g"] == g and r["model"] == "cone"
                          and r["lookup"] == "plane"), None)
                if r:
                    c, ss = r["c"], r["ss"]
                else:
                    adir = os.path.join(base, f"g{g}", f"{l}_cone_plane")
                    run(["assemble", lay, "-o", adir, "-q"])
                    c = compare(os.path.join(adir, "manifest.json"), refs[l]["manifest"], full=True)
                    ss = screen_space(ctx, os.path.join(adir, "manifest.json"), refs[l]["manifest"],
                                      os.path.join(adir, "screen.png"))
                row += [f"{c['overall']['rms']:.4f}", f"{ss['rms']:.4f}"]
            md.append("| " + " | ".join(row) + " |")
        md.append("")

    # 2.3 error by cause, on the room.
    by_cause(ctx, md, base, default_grid, srcs["room"], refs["room"], mres, msamples, kit)

    # 2.4 a flush seam before and after.
    md.append("### 2.5 A flush seam before and after\n")
    lay = os.path.join(base, f"g{default_grid}", "room.json")
    cam = "0.8,1.6,-1.2,0,1.0,-3.9,55"
    for lookup, name in [("plain", "before"), ("plane", "after")]:
        adir = os.path.join(base, f"g{default_grid}", f"room_cone_{lookup}")
        pic = os.path.join(ctx.docs, f"seam_{name}.png")
        run(["preview", os.path.join(adir, "manifest.json"), "--compare", refs["room"]["manifest"], "--ao-only",
             "--heat-scale", "0.1", "--camera", cam, "--size", "640x400", "-o", pic, "-q"])
    md.append(f"The sample room's north wall from inside (`--camera {cam}`): a corner post between two wall panels "
              "(two flush seams), the wall's foot, a stack of crates. Each picture is `aobake preview --compare --ao-only "
              "--heat-scale 0.1`: assembled | reference | |difference| (white at 0.1 and above).\n")
    md.append("Before, the plain lookup (the thesis's trilinear lookup):\n\n![flush seam, plain lookup](seam_before.png)\n")
    md.append("After, the plane lookup (the default):\n\n![flush seam, plane lookup](seam_after.png)\n")


def by_cause(ctx, md, base, g, src, ref, mres, msamples, kit):
    """The remaining visible error of the default assembly of the room, broken down by cause."""
    run, compare = ctx.run, ctx.compare
    bdir = os.path.join(base, f"g{g}", "baked")
    lay_path = os.path.join(base, f"g{g}", "room.json")
    adir = os.path.join(base, f"g{g}", "room_diag")
    out, _ = run(["assemble", lay_path, "-o", adir, "--json", "-q", "--diagnostics"])
    am = json.loads(out)
    with open(ref["manifest"]) as f:
        rm = json.load(f)
    rdir = os.path.dirname(ref["manifest"])
    ref_by = {e["name"]: e for e in rm["instances"]}
    with open(lay_path) as f:
        layout = json.load(f)
    samples = "64" if ctx.quick else "256"
    own_samples = "512" if ctx.quick else "4096"
    truth_maps = {}

    # Pair truths: receiver i with one neighbour j alone, ray-traced; and i alone (its own occlusion, traced
    # the same way, so that V_ij / V_i is j's exact share of the occlusion).
    pdir = os.path.join(base, "pairs")
    shutil.rmtree(pdir, ignore_errors=True)
    os.makedirs(pdir)
    inst = {i.get("name"): i for i in layout["instances"]}
    blocks_rel = os.path.relpath(bdir, pdir)
    sums = {k: [0.0, 0] for k in ["total", "product", "pairs", "facing", "rest", "own"]}
    level_ref = {}
    pair_err2, pair_n = 0.0, 0
    lone_dir = os.path.join(pdir, "level")
    # The level traced with the pairs' sample count (so the product's comparison has one noise level).
    write_layout(src, os.path.join(pdir, "level.json"), layout["instances"], blocks_rel)
    run(["reference", os.path.join(pdir, "level.json"), "-o", lone_dir, "--samples", samples, "-q"])
    with open(os.path.join(lone_dir, "manifest.json")) as f:
        lm = {e["name"]: e for e in json.load(f)["instances"]}
    cover = {}
    for e in am["instances"]:
        name, block = e["name"], e["block"]
        if block not in cover:
            cover[block] = read_plane(os.path.join(bdir, block + ".position.exr"), 3) > 0.5
        visible = cover[block] & (read_plane(os.path.join(rdir, ref_by[name]["hidden"])) < 0.5)
        truth = read_plane(os.path.join(lone_dir, lm[name]["map"]))
        asm = read_plane(os.path.join(adir, e["map"]))
        err = asm - read_plane(os.path.join(rdir, ref_by[name]["map"]))
        facing = np.zeros_like(asm, dtype=bool)
        if "diagnostics" in e:
            facing = read_plane(os.path.join(adir, e["diagnostics"]), 0) > 0
        for key, sel in [("total", visible), ("facing", visible & facing), ("rest", visible & ~facing)]:
            sums[key][0] += float((err[sel] ** 2).sum())
            sums[key][1] += int(sel.sum())
        # Own map: the block's bake against a bake of the block with many more samples (another seed).
        if block not in truth_maps:
            tdir = os.path.join(pdir, "own_truth")
            run(["bake", os.path.join(kit, block + ".glb"), "-o", tdir, "--force", "-q", "--no-grid", "--resolution", mres,
                 "--samples", own_samples, "--seed", "7", "--distance", "1"])
            truth_maps[block] = read_plane(os.path.join(tdir, block + ".ao.exr"))
        own = read_plane(os.path.join(bdir, block + ".ao.exr")) - truth_maps[block]
        sums["own"][0] += float((own[visible] ** 2).sum())
        sums["own"][1] += int(visible.sum())
        alone_l = os.path.join(pdir, f"{name}.json")
        write_layout(src, alone_l, [inst[name]], blocks_rel)
        alone_d = os.path.join(pdir, f"{name}_alone")
        run(["reference", alone_l, "-o", alone_d, "--samples", samples, "-q"])
        v_alone = read_plane(os.path.join(alone_d, name + ".ao.exr"))
        product = v_alone.copy()
        for j in e.get("neighbours", []):
            pl = os.path.join(pdir, f"{name}__{j}.json")
            write_layout(src, pl, [inst[name], inst[j]], blocks_rel)
            pd = os.path.join(pdir, f"{name}__{j}")
            run(["reference", pl, "-o", pd, "--samples", samples, "-q"])
            v_pair = read_plane(os.path.join(pd, name + ".ao.exr"))
            with np.errstate(divide="ignore", invalid="ignore"):
                share = np.where(v_alone > 0, np.clip(v_pair / v_alone, 0, 1), 0.0)
            product *= share
            # The pair's own assembly error: i with j alone, composited, against the pair traced.
            pa = os.path.join(pd, "assembled")
            run(["assemble", pl, "-o", pa, "-q"])
            mp = os.path.join(pa, f"{name}.ao.exr")
            a_pair = read_plane(mp) if os.path.exists(mp) else read_plane(os.path.join(bdir, block + ".ao.exr"))
            # j's occlusion of i as the assembly estimates it, against the truth of the pair.
            pe = a_pair - v_pair
            pair_err2 += float((pe[visible] ** 2).sum())
            pair_n += int(visible.sum())
        pe = product - truth
        sums["product"][0] += float((pe[visible] ** 2).sum())
        sums["product"][1] += int(visible.sum())
    rms = {k: np.sqrt(v[0] / v[1]) if v[1] else 0.0 for k, v in sums.items()}
    total2 = sums["total"][0]
    md.append("### 2.4 What the remaining error is made of (the room)\n")
    md.append(f"The default assembly ({g}-point grids, cone, plane) of `samples/layouts/room.json` against its reference, "
              f"over its visible texels (RMS {rms['total']:.4f}). Pair truths and the level for the product were traced "
              f"with {samples} samples per texel.\n")
    md.append("| cause | how it is measured | RMS | texels | share of the squared error |")
    md.append("|---|---|---|---|---|")
    md.append(f"| receivers within one grid cell of a neighbour's solid | visible texels where some neighbour's plane "
              f"lookup was *facing* (`assemble --diagnostics`) | {rms['facing']:.4f} | {sums['facing'][1]:,} | "
              f"{100 * sums['facing'][0] / total2:.1f} % |")
    md.append(f"| the other visible texels | | {rms['rest']:.4f} | {sums['rest'][1]:,} | "
              f"{100 * sums['rest'][0] / total2:.1f} % |")
    md.append(f"| the product of overlapping occluders | each neighbour's exact occlusion (pair traced alone, divided by "
              f"the receiver traced alone) multiplied, against the whole level traced | {rms['product']:.4f} | "
              f"{sums['product'][1]:,} | (alone) |")
    md.append(f"| grid and cone, one neighbour at a time | each receiver with one neighbour alone: assembled against "
              f"traced, pooled over pairs | {np.sqrt(pair_err2 / max(pair_n, 1)):.4f} | {pair_n:,} texel-pairs | (alone) |")
    md.append(f"| the blocks' own maps | the block's {msamples}-sample bake against a {own_samples}-sample bake with another "
              f"seed, over the instances' visible texels | {rms['own']:.4f} | {sums['own'][1]:,} | (alone) |")
    md.append("\nThe rows marked *alone* are each measured on their own (they do not add up); they say which step "
              "would pay: the product row is what even exact per-neighbour occlusion would leave.\n")
