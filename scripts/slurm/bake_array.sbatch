#!/bin/bash
# Slurm array job: each array task bakes its share of a kit with
#
#   $AOBAKE bake KIT... -o $OUT --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT $BAKE_OPTIONS
#
# Submit it as an array of N tasks (N = the number of shards), usually through submit.sh:
#
#   AOBAKE=build/cli/aobake KIT="samples/kit/arch.glb samples/kit/wall.glb" OUT=out/kit \
#   BAKE_OPTIONS="--resolution 512 --samples 256 --distance 1.0" \
#     sbatch --array=0-$((N-1)) scripts/slurm/bake_array.sbatch
#
# Task I bakes every N-th block (in order of block name) from I; the N tasks together write exactly
# the files one `aobake bake KIT... -o OUT $BAKE_OPTIONS` would, byte for byte (the reports differ only
# in their timings). All tasks write into the same OUT, so OUT must be on a file system every node
# sees (here: the one machine).
#
# Environment (sbatch passes the submitting shell's environment to the job: --export=ALL):
#   AOBAKE        the aobake binary (default: aobake on PATH). The string is recorded in the outputs'
#                 command line: use the same string as for any run you want to compare with.
#   KIT           the input files or folders, separated by white space (no white space inside a path;
#                 use KIT_LIST for that). Relative paths are relative to the job's working directory,
#                 which is the directory sbatch was run in. Prefer an explicit, sorted list over a
#                 folder or a glob: the order of the inputs is part of the recorded command line.
#   KIT_LIST      instead of KIT: a file with one input path per line (blank lines are skipped).
#   OUT           the output folder (shared by all tasks), required.
#   BAKE_OPTIONS  further bake options, separated by white space (e.g. "--resolution 64 --samples 32").
#                 Leave out -q to have each task's log list the blocks it baked.
#   STATUS_DIR    optional: a folder where each task writes bake-I.rc (its exit status) when it ends.
#
# The #SBATCH lines below are only defaults; options given to sbatch on its command line win.
#SBATCH --job-name=aobake-bake
#SBATCH --output=aobake-bake-%A_%a.log
#SBATCH --ntasks=1
#SBATCH --nodes=1

set -euo pipefail

# Record this task's exit status where asked (also when it fails part way through).
if [ -n "${STATUS_DIR:-}" ]; then
  write_status() {
    local rc=$?
    mkdir -p "$STATUS_DIR" && echo "$rc" > "$STATUS_DIR/bake-${SLURM_ARRAY_TASK_ID:-x}.rc"
  }
  trap write_status EXIT
fi

fail() {
  echo "bake_array.sbatch: $*" >&2
  exit 2
}

[ -n "${SLURM_ARRAY_TASK_ID:-}" ] || fail "not an array task: submit with sbatch --array=0-(N-1)"
[ -n "${SLURM_ARRAY_TASK_COUNT:-}" ] || fail "SLURM_ARRAY_TASK_COUNT is not set"
[ -n "${OUT:-}" ] || fail "OUT (the output folder) is not set"
AOBAKE=${AOBAKE:-aobake}

# The shard I/N. The array must be 0..N-1 (no step, no gaps) for the N shards to cover every block.
shard_index=$SLURM_ARRAY_TASK_ID
shard_count=$SLURM_ARRAY_TASK_COUNT
if [ -n "${SLURM_ARRAY_TASK_MIN:-}" ] && [ "$SLURM_ARRAY_TASK_MIN" != 0 ]; then
  fail "the array must start at 0 (got --array=$SLURM_ARRAY_TASK_MIN-...)"
fi
if [ -n "${SLURM_ARRAY_TASK_MAX:-}" ] && [ "$SLURM_ARRAY_TASK_MAX" != $((shard_count - 1)) ]; then
  fail "the array must be 0-$((shard_count - 1)) without a step (max is $SLURM_ARRAY_TASK_MAX)"
fi

# Inputs: from KIT_LIST (one per line) or KIT (white space separated, no globbing).
inputs=()
if [ -n "${KIT_LIST:-}" ]; then
  [ -r "$KIT_LIST" ] || fail "KIT_LIST $KIT_LIST cannot be read"
  while IFS= read -r line || [ -n "$line" ]; do
    [ -n "$line" ] && inputs+=("$line")
  done < "$KIT_LIST"
elif [ -n "${KIT:-}" ]; then
  read -r -a inputs <<< "$KIT"
fi
[ "${#inputs[@]}" -gt 0 ] || fail "no inputs: set KIT or KIT_LIST"

options=()
if [ -n "${BAKE_OPTIONS:-}" ]; then
  read -r -a options <<< "$BAKE_OPTIONS"
fi

echo "aobake bake: shard $shard_index/$shard_count of job ${SLURM_ARRAY_JOB_ID:-?} on $(hostname -s), in $(pwd)"
mkdir -p "$OUT"
"$AOBAKE" bake "${inputs[@]}" -o "$OUT" --shard "$shard_index/$shard_count" "${options[@]}"
echo "aobake bake: shard $shard_index/$shard_count done"
