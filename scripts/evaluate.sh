#!/usr/bin/env bash
# Regenerates docs/evaluation.md and its plots (error against run time of every method, measured in this
# run). Installs what is missing (python3-matplotlib for the plots, python3-numpy and python3-openimageio to
# read maps), builds, runs scripts/evaluate.py.
# About 20 minutes on 2 cores. Usage: scripts/evaluate.sh [--quick] [--baseline COMMIT]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
source scripts/apt_packages.sh
/usr/bin/python3 -c "import matplotlib, numpy, OpenImageIO" 2>/dev/null ||
  ensure_packages evaluate python3-matplotlib python3-numpy python3-openimageio
exec /usr/bin/python3 scripts/evaluate.py "$@"
