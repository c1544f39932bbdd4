#!/usr/bin/env bash
# Installs the Khronos glTF validator (npm package gltf-validator, pinned) into build/npm, where
# tests/test_level_gltf finds it and tests/validate_gltf.js loads it. Idempotent: does nothing when the
# pinned version is already there. Installs Node.js and npm from Debian (nodejs npm) only when `node` or
# `npm` is missing. Without network access the install fails with npm's message and the validator
# tests skip.
# Usage: scripts/install_validator.sh
set -euo pipefail
cd "$(dirname "$0")/.."

VERSION="2.0.0-dev.3.10"   # the newest release on npm (2024); bump deliberately, outputs are checked against it
PREFIX="build/npm"

source scripts/apt_packages.sh
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  ensure_packages install_validator nodejs npm
fi

installed=""
pkg="$PREFIX/node_modules/gltf-validator/package.json"
[[ -f $pkg ]] && installed=$(node -p "require('./$pkg').version" 2>/dev/null || true)
if [[ $installed != "$VERSION" ]]; then
  echo "install_validator: installing gltf-validator@$VERSION into $PREFIX"
  mkdir -p "$PREFIX"
  npm install --prefix "$PREFIX" --no-audit --no-fund --loglevel=error --save-exact "gltf-validator@$VERSION" >/dev/null
fi
