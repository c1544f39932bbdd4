#!/usr/bin/env bash
# The main job on the bundled samples: installs what is missing, builds, and bakes every block of
# samples/kit into out/kit.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
mkdir -p out
start=$(date +%s.%N)
build/cli/aobake bake samples/kit/*.glb -o out/kit --resolution 512 --samples 256 --distance 1.0
end=$(date +%s.%N)
printf 'demo: baked %d blocks into out/kit in %.1f s\n' "$(ls samples/kit/*.glb | wc -l)" "$(echo "$end - $start" | bc -l 2>/dev/null || python3 -c "print($end-$start)")"
