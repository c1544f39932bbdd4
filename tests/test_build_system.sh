#!/bin/bash
# A game project's build with the installed CMake functions (cmake/aobake_functions.cmake) and Ninja:
# three blocks as .gltf + .bin, two levels (one uses the crate, one does not). Checks: the first build
# bakes every block and assembles both levels; a no-op rebuild runs nothing; touching the crate's .bin
# bakes the crate only and assembles only the level that uses it; deleting a map bakes that block
# again; and then nothing is left to do.
#   test_build_system.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "test_build_system: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/prefix" > /dev/null
game=$tmp/game out=$tmp/game-build
mkdir -p "$game/blocks"
# The kit's GLBs as glTF JSON + an external .bin each.
python3 - "$src/samples/kit" "$game/blocks" floor wall crate <<'PY'
import json, struct, sys, os
kit, dst = sys.argv[1], sys.argv[2]
for name in sys.argv[3:]:
    data = open(os.path.join(kit, name + ".glb"), "rb").read()
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + n])
    m = struct.unpack_from("<I", data, 20 + n)[0]
    binary = data[28 + n:28 + n + m]
    doc["buffers"][0]["uri"] = name + ".bin"
    open(os.path.join(dst, name + ".bin"), "wb").write(binary)
    json.dump(doc, open(os.path.join(dst, name + ".gltf"), "w"))
PY
level() {  # level FILE BLOCK...: a floor with the given blocks on it
  local file=$1; shift
  python3 - "$game/$file" "$out/kit" "$@" <<'PY'
import json, sys
path, kit, blocks = sys.argv[1], sys.argv[2], sys.argv[3:]
inst = [{"name": "floor", "block": "floor"}]
for k, b in enumerate(blocks):
    inst.append({"name": b, "block": b, "translation": [0.0, 0.0, -2.1 if b == "wall" else 1.0 + k]})
used = ["floor"] + blocks
json.dump({"version": 1, "blocks": {b: f"{kit}/{b}.bake.json" for b in used}, "instances": inst}, open(path, "w"))
PY
}
level hall.json wall crate
level yard.json wall
cat > "$game/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.20)
project(game CXX)
find_package(aobake CONFIG REQUIRED)
aobake_bake_blocks(kit ALL OUTPUT_DIR ${CMAKE_BINARY_DIR}/kit
  BLOCKS blocks/floor.gltf blocks/wall.gltf blocks/crate.gltf
  OPTIONS --resolution 32 --samples 16 --grid 8 --grid-samples 64)
aobake_assemble_level(hall ALL LAYOUT hall.json OUTPUT_DIR ${CMAKE_BINARY_DIR}/hall BLOCKS kit)
aobake_assemble_level(yard ALL LAYOUT yard.json OUTPUT_DIR ${CMAKE_BINARY_DIR}/yard BLOCKS kit)
CM
cmake -S "$game" -B "$out" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configure"; }

run() {  # run: ninja, its output in $tmp/ninja.log; prints what it ran (bakes and assemblies)
  ninja -C "$out" > "$tmp/ninja.log" 2>&1 || { cat "$tmp/ninja.log"; fail "ninja failed"; }
  grep -o "aobake: [a-z]* [A-Za-z_]*" "$tmp/ninja.log" | sort | tr '\n' ',' || true
}
expect() {  # expect WHAT GOT WANT
  [ "$2" = "$3" ] || { cat "$tmp/ninja.log"; fail "$1: ran '$2', expected '$3'"; }
  echo "ok: $1: ${3:-nothing}"
}
all="aobake: assembling hall,aobake: assembling yard,aobake: baking crate,aobake: baking floor,aobake: baking wall,"
expect "first build" "$(run)" "$all"
[ -f "$out/hall/manifest.json" ] && [ -f "$out/kit/crate.grid.exr" ] || fail "outputs missing"
expect "no-op rebuild" "$(run)" ""
grep -q "no work to do" "$tmp/ninja.log" || fail "ninja found work: $(cat "$tmp/ninja.log")"
sleep 1.1; touch "$game/blocks/crate.bin"
expect "touched crate.bin" "$(run)" "aobake: assembling hall,aobake: baking crate,"
expect "no-op after the touch" "$(run)" ""
rm "$out/kit/wall.ao.exr"
expect "deleted wall.ao.exr" "$(run)" "aobake: assembling hall,aobake: assembling yard,aobake: baking wall,"
[ -f "$out/kit/wall.ao.exr" ] || fail "wall.ao.exr not made again"
expect "no-op at the end" "$(run)" ""
# A changed block (its geometry moved up 5 cm) is baked and its levels re-assembled.
sed -i 's/"translation": *\[/"translation":[/' "$game/blocks/crate.gltf"
python3 - "$game/blocks/crate.gltf" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for n in d["nodes"]:
    t = n.get("translation", [0, 0, 0]); n["translation"] = [t[0], t[1] + 0.05, t[2]]
json.dump(d, open(sys.argv[1], "w"))
PY
expect "changed crate.gltf" "$(run)" "aobake: assembling hall,aobake: baking crate,"
echo "test_build_system: passed"
