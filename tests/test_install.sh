#!/bin/bash
# The run-time library as an engine gets it: `cmake --install` into a temporary prefix, the examples in
# samples/embed built out of tree against it (find_package(aobake CONFIG)), run on the sample dungeon
# (its kit baked small here), and their maps checked bit-identical to `aobake assemble`'s; then one
# instance moved by 1 cm: the maps the runtime recomposites equal a fresh assembly of the moved layout,
# and every map it did not recomposite is unchanged there. Also: the installed shared library needs none
# of Embree, OpenMesh, CGAL or CLI11.
#   test_install.sh BUILD_DIR SOURCE_DIR AOBAKE
set -euo pipefail
build=$1 src=$2 aobake=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "test_install: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/prefix" > /dev/null
lib=$(find "$tmp/prefix" -name "libaobake_runtime.so.*" -type f | head -1)
[ -n "$lib" ] || fail "no shared library installed"
if readelf -d "$lib" | grep NEEDED | grep -iE "embree|openmesh|cgal|cli11|png"; then fail "$lib needs a bake-time library"; fi
cmake -S "$src/samples/embed" -B "$tmp/embed" -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/embed.log" 2>&1 || { cat "$tmp/embed.log"; fail "configure"; }
cmake --build "$tmp/embed" > "$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "build"; }
pkg=$(PKG_CONFIG_PATH=$(dirname "$lib")/pkgconfig pkg-config --cflags --libs aobake-runtime)
echo "pkg-config: $pkg"
[[ "$pkg" == *"-laobake_runtime"* ]] || fail "pkg-config gives $pkg"

"$aobake" bake "$src"/samples/kit/*.glb -o "$tmp/kit" --resolution 64 --samples 16 --distance 1.0 --grid 16 -q
sed "s#../../out/kit/#$tmp/kit/#" "$src/samples/layouts/dungeon.json" > "$tmp/dungeon.json"
moved=floor-0-0-0
"$aobake" assemble "$tmp/dungeon.json" -o "$tmp/asm" -q
mkdir -p "$tmp/c" "$tmp/cpp"
"$tmp/embed/embed_c" "$tmp/dungeon.json" "$tmp/c" "$moved"
"$tmp/embed/embed_cpp" "$tmp/dungeon.json" "$tmp/cpp" "$moved"

same() {  # same A B: the two maps' values are identical
  local r
  r=$("$aobake" compare "$1" "$2" --json | grep -A5 '"all"' | grep maxAbs | tr -dc '0-9.e-')
  [ "$r" = "0.0" ] || fail "$1 and $2 differ (max $r)"
}
n=0
for f in "$tmp"/asm/*.ao.exr; do
  b=$(basename "$f")
  same "$f" "$tmp/c/$b"
  same "$f" "$tmp/cpp/$b"
  n=$((n + 1))
done
[ "$n" -gt 100 ] || fail "only $n assembled maps"
echo "$n maps bit-identical to aobake assemble (C and C++)"

# The moved layout assembled from scratch against the runtime's incremental update.
python3 - "$tmp/dungeon.json" "$tmp/moved.json" "$moved" <<'PY'
import json, sys
lay = json.load(open(sys.argv[1]))
for i in lay["instances"]:
    if i["name"] == sys.argv[3]:
        t = i.get("translation", [0, 0, 0])
        i["translation"] = [t[0], t[1] + 0.01, t[2]]
json.dump(lay, open(sys.argv[2], "w"))
PY
"$aobake" assemble "$tmp/moved.json" -o "$tmp/asm_moved" -q
k=0
for f in "$tmp"/cpp/moved/*.ao.exr; do same "$f" "$tmp/asm_moved/$(basename "$f")"; k=$((k + 1)); done
[ "$k" -gt 0 ] || fail "nothing recomposited after the move"
for f in "$tmp"/asm_moved/*.ao.exr; do
  b=$(basename "$f")
  [ -e "$tmp/cpp/moved/$b" ] || same "$f" "$tmp/asm/$b"
done
echo "after the move: $k of $n maps recomposited; they equal a fresh assembly, and the others did not change"
