#!/usr/bin/env bash
# Runs every test of aobake (what CI runs): installs what is missing, builds, runs ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/install_validator.sh || echo "test: the glTF validator could not be installed; its checks are skipped"
# The run-time library alone (-DAOBAKE_RUNTIME_ONLY=ON), configured so that Embree, OpenMesh, CGAL and
# CLI11 cannot be found even though they are installed; its shared library must need none of them.
cmake -S . -B build-runtime -G Ninja -DCMAKE_BUILD_TYPE=Release -DAOBAKE_RUNTIME_ONLY=ON >/dev/null
cmake --build build-runtime -j"$(nproc)"
if readelf -d build-runtime/bake/runtime/libaobake_runtime.so | grep NEEDED | grep -iE "embree|openmesh|cgal|cli11"; then
  echo "test: the runtime-only library needs a bake-time library" >&2
  exit 1
fi
echo "test: runtime-only build OK: $(readelf -d build-runtime/bake/runtime/libaobake_runtime.so | grep -c NEEDED) needed libraries, none of Embree/OpenMesh/CGAL/CLI11"
ctest --test-dir build --output-on-failure -j"$(nproc)"
