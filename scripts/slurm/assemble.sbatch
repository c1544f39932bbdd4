#!/bin/bash
# Slurm job: composite a level from the blocks the bake array wrote,
#
#   $AOBAKE assemble $LAYOUT -o $ASSEMBLE_OUT $ASSEMBLE_OPTIONS
#
# Submit it after the array with a dependency, so that it starts only when every array task ended
# with exit status 0 (submit.sh does this):
#
#   sbatch --dependency=afterok:$ARRAY_JOB_ID --kill-on-invalid-dep=yes scripts/slurm/assemble.sbatch
#
# Environment (passed from the submitting shell, --export=ALL):
#   AOBAKE            the aobake binary (default: aobake on PATH)
#   LAYOUT            the layout file (JSON), required. Its "blocks" name the NAME.bake.json reports,
#                     relative to the layout file: they must point into the bake array's OUT.
#   ASSEMBLE_OUT      the output folder for the level's maps and manifest.json, required.
#   ASSEMBLE_OPTIONS  further assemble options, separated by white space (e.g. "--glb").
#   STATUS_DIR        optional: a folder where the job writes assemble.rc (its exit status) when it ends.
#
# The #SBATCH lines below are only defaults; options given to sbatch on its command line win.
#SBATCH --job-name=aobake-assemble
#SBATCH --output=aobake-assemble-%j.log
#SBATCH --ntasks=1
#SBATCH --nodes=1

set -euo pipefail

if [ -n "${STATUS_DIR:-}" ]; then
  write_status() {
    local rc=$?
    mkdir -p "$STATUS_DIR" && echo "$rc" > "$STATUS_DIR/assemble.rc"
  }
  trap write_status EXIT
fi

fail() {
  echo "assemble.sbatch: $*" >&2
  exit 2
}

[ -n "${LAYOUT:-}" ] || fail "LAYOUT (the layout file) is not set"
[ -n "${ASSEMBLE_OUT:-}" ] || fail "ASSEMBLE_OUT (the output folder) is not set"
AOBAKE=${AOBAKE:-aobake}

options=()
if [ -n "${ASSEMBLE_OPTIONS:-}" ]; then
  read -r -a options <<< "$ASSEMBLE_OPTIONS"
fi

echo "aobake assemble: job ${SLURM_JOB_ID:-?} on $(hostname -s), in $(pwd)"
"$AOBAKE" assemble "$LAYOUT" -o "$ASSEMBLE_OUT" "${options[@]}"
echo "aobake assemble: done"
