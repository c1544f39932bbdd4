#!/usr/bin/env bash
# Runs every test of aobake (what CI runs): installs what is missing, builds, runs ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/install_validator.sh || echo "test: the glTF validator could not be installed; its checks are skipped"
ctest --test-dir build --output-on-failure -j"$(nproc)"
