#!/usr/bin/env bash
# The main job on the bundled samples: installs what is missing, builds, and bakes every block of
# samples/kit into out/kit.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
start=$SECONDS
build/cli/aobake bake samples/kit/*.glb -o out/kit --resolution 512 --samples 256 --distance 1.0
echo "demo: baked $(ls samples/kit/*.glb | wc -l) blocks into out/kit in $((SECONDS - start)) s"
