#!/bin/bash
# Submit a sharded aobake bake to Slurm: an array of N bake tasks (bake_array.sbatch), then, when all of
# them succeeded, one assemble job (assemble.sbatch).
#
# Usage:
#   [VAR=value ...] scripts/slurm/submit.sh N
#
#   N                  the number of shards (array tasks 0..N-1)
#
# Environment (the jobs get it too, sbatch --export=ALL; see the two .sbatch files):
#   AOBAKE             the aobake binary (default: aobake on PATH)
#   KIT or KIT_LIST    the bake inputs (white space separated, or a file with one path per line)
#   OUT                the bake output folder (shared by all array tasks)
#   BAKE_OPTIONS       further bake options, e.g. "--resolution 512 --samples 256 --distance 1.0"
#   LAYOUT             the layout to assemble; when unset, no assemble job is submitted
#   ASSEMBLE_OUT       the assemble output folder (required with LAYOUT)
#   ASSEMBLE_OPTIONS   further assemble options, e.g. "--glb"
#   LOG_DIR            where the job logs go (default: the current directory):
#                      bake-JOBID_TASK.log and assemble-JOBID.log
#   STATUS_DIR         optional: where the jobs write bake-I.rc and assemble.rc (their exit status)
#   SBATCH_OPTIONS     further sbatch options for both submissions, e.g. "--partition=gpu --time=1:00:00"
#
# The jobs run in the current directory: relative paths in the variables are relative to it.
#
# Prints the job ids, one "name=id" a line:
#   bake_job=ID
#   assemble_job=ID      (only with LAYOUT)
#
# Example (from the repository root):
#   AOBAKE=build/cli/aobake KIT="$(echo samples/kit/*.glb)" OUT=out/kit \
#   BAKE_OPTIONS="--resolution 512 --samples 256 --distance 1.0" \
#   LAYOUT=samples/layouts/dungeon.json ASSEMBLE_OUT=out/dungeon LOG_DIR=logs \
#     scripts/slurm/submit.sh 4
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

usage() {
  sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
}

fail() {
  echo "submit.sh: $*" >&2
  exit 2
}

[ $# -eq 1 ] || usage
n=$1
case $n in
  '' | *[!0-9]* | 0*) fail "N must be a positive integer, got '$n'" ;;
esac

# Check what the jobs need now rather than in the queue.
[ -n "${OUT:-}" ] || fail "OUT (the bake output folder) is not set"
[ -n "${KIT:-}${KIT_LIST:-}" ] || fail "set KIT (input paths) or KIT_LIST (a file of them)"
if [ -n "${LAYOUT:-}" ]; then
  [ -n "${ASSEMBLE_OUT:-}" ] || fail "LAYOUT is set but ASSEMBLE_OUT (the assemble output folder) is not"
  [ -r "$LAYOUT" ] || fail "LAYOUT $LAYOUT cannot be read"
fi
command -v sbatch > /dev/null || fail "sbatch not found (is Slurm installed?)"

log_dir=${LOG_DIR:-.}
mkdir -p "$log_dir"
if [ -n "${STATUS_DIR:-}" ]; then
  mkdir -p "$STATUS_DIR"
fi

extra=()
if [ -n "${SBATCH_OPTIONS:-}" ]; then
  read -r -a extra <<< "$SBATCH_OPTIONS"
fi

# --parsable prints "jobid" or "jobid;cluster".
bake_job=$(sbatch --parsable --export=ALL --array="0-$((n - 1))" \
  --output="$log_dir/bake-%A_%a.log" "${extra[@]}" "$here/bake_array.sbatch")
bake_job=${bake_job%%;*}
echo "bake_job=$bake_job"

if [ -n "${LAYOUT:-}" ]; then
  # afterok: only when every array task ended with exit status 0. --kill-on-invalid-dep: if one
  # failed, Slurm cancels the assemble job instead of leaving it pending forever.
  if ! assemble_job=$(sbatch --parsable --export=ALL --dependency="afterok:$bake_job" \
    --kill-on-invalid-dep=yes --output="$log_dir/assemble-%j.log" "${extra[@]}" \
    "$here/assemble.sbatch"); then
    scancel "$bake_job" || true
    fail "submitting the assemble job failed; cancelled the bake array $bake_job"
  fi
  assemble_job=${assemble_job%%;*}
  echo "assemble_job=$assemble_job"
fi
