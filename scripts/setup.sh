#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine for aobake and builds it: installs the Debian packages that are
# missing (idempotent: nothing is installed when all are present), then configures and builds build/.
# Usage: scripts/setup.sh [extra cmake -D options]
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  cmake ninja-build g++ pkg-config python3
  libembree-dev libtbb-dev libopenmesh-dev openimageio-tools libopenexr-dev
  libtinygltf-dev libstb-dev libglm-dev libcli11-dev nlohmann-json3-dev libxxhash-dev
  libpng-dev libjemalloc-dev libdeflate-dev libgtest-dev libbenchmark-dev
  libcgal-dev libeigen3-dev
)
source scripts/apt_packages.sh
ensure_packages setup "${PACKAGES[@]}"

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
