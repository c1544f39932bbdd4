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
  libpng-dev libgtest-dev libbenchmark-dev
  libcgal-dev libeigen3-dev
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [[ $(id -u) -eq 0 ]] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
