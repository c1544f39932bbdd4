#!/usr/bin/env bash
# The main job on the bundled samples: installs what is missing, builds, bakes the sample kit, assembles
# the dungeon level from it, ray-traces the same level as ground truth, compares the two and renders
# previews. Everything goes to out/. About 2 minutes on 2 cores after the first build (a second run skips
# the kit bake, whose outputs are then up to date).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
A=build/cli/aobake
mkdir -p out
declare -A took
step() {  # step NAME COMMAND...: runs a step and records its seconds
  local name=$1; shift
  local t0=$(date +%s.%N)
  "$@"
  took[$name]=$(python3 -c "print(f'{$(date +%s.%N) - $t0:.1f}')")
}

step bake      $A bake samples/kit/*.glb -o out/kit --resolution 256 --samples 256 --distance 1.0 --grid 32
step assemble  $A assemble samples/layouts/dungeon.json -o out/dungeon --gltf --glb
step reference $A reference samples/layouts/dungeon.json -o out/dungeon_reference --samples 128
step compare   bash -c "$A compare out/dungeon/manifest.json out/dungeon_reference/manifest.json --heatmap out/dungeon_error.png --json > out/dungeon_error.json"
step previews  bash -c "$A preview samples/kit/arch.glb --maps out/kit -o out/preview_block.png -q &&
                        $A preview out/dungeon/manifest.json -o out/preview_dungeon.png -q &&
                        $A preview out/dungeon/manifest.json --compare out/dungeon_reference/manifest.json -o out/preview_compare.png -q"

python3 - "${took[bake]}" "${took[assemble]}" "${took[reference]}" "${took[compare]}" "${took[previews]}" <<'PY'
import json, sys
bake, asm, ref, cmp_, prev = sys.argv[1:]
c = json.load(open("out/dungeon_error.json"))
e, a = c["overall"], c["all"]
m = json.load(open("out/dungeon/manifest.json"))
print()
print("demo summary")
print(f"  bake the kit (11 blocks, maps and grids)   {bake:>7} s   -> out/kit/")
print(f"  assemble dungeon.json ({m['totals']['instances']} instances)       {asm:>7} s   -> out/dungeon/ (manifest.json, level.gltf, level.glb)")
print(f"  reference (the whole level ray-traced)     {ref:>7} s   -> out/dungeon_reference/")
print(f"  compare assembled against reference        {cmp_:>7} s   -> out/dungeon_error.png")
print(f"  previews                                   {prev:>7} s   -> out/preview_block.png, out/preview_dungeon.png, out/preview_compare.png")
print(f"  assembly error against the reference over {e['texels']:,} visible texels: RMS {e['rms']:.4f}, "
      f"99th percentile {e['p99']:.4f}, max {e['maxAbs']:.4f}, {100*e['above0.05']:.1f} % of texels above 0.05")
print(f"  (over all {a['texels']:,} covered texels, with the {c['hiddenTexels']:,} the reference finds hidden: RMS {a['rms']:.4f})")
PY
