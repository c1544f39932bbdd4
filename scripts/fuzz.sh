#!/usr/bin/env bash
# Fuzzes aobake's readers: builds the libFuzzer targets (tests/fuzz/) into build-asan/ with clang-14,
# AddressSanitizer and UndefinedBehaviorSanitizer, then runs fuzz_gltf, fuzz_layout and fuzz_grid for
# SECONDS each (default 60), one after the other. Exits 1 when any target finds a crash, a sanitizer
# report, an escaping exception, a timeout (> 10 s per input) or an allocation beyond 2 GiB; the file
# that triggers it is printed ("crash file: ...").
#
# Usage: scripts/fuzz.sh [SECONDS]        (FUZZ_JOBS=N builds with N jobs instead of one per core)
# Run after scripts/setup.sh (or scripts/test.sh), which installs the libraries aobake builds against;
# this script adds clang-14 and libFuzzer (libclang-rt-14-dev) when they are missing.
#
# Each target starts from a copy of its seeds (tests/fuzz/corpus/KIND, in build-asan/corpus/KIND, which
# later runs keep growing) and reads tests/malformed/ as further seeds; the committed files are never
# written. Full logs: build-asan/logs/TARGET.log; findings: build-asan/artifacts/TARGET/.
set -euo pipefail
cd "$(dirname "$0")/.."

SECS="${1:-60}"
if ! [[ "$SECS" =~ ^[0-9]+$ ]] || ((SECS == 0)); then
  echo "usage: scripts/fuzz.sh [SECONDS]" >&2
  exit 2
fi

start=$(date +%s)
# The same folder and configuration as scripts/sanitize.sh, so that the libraries built there are reused.
source scripts/asan_build.sh
configure_asan_build fuzz
cmake --build build-asan -j"${FUZZ_JOBS:-$(nproc)}" --target fuzz_gltf fuzz_layout fuzz_grid
echo "fuzz: built in $(($(date +%s) - start)) s; running each target for $SECS s"

declare -A SEEDS=(
  [gltf]="tests/malformed/gltf tests/malformed/glb tests/malformed/crashes"
  [layout]="tests/malformed/layout"
  [grid]="tests/malformed/grid"
)
mkdir -p build-asan/logs
failed=0
for kind in gltf layout grid; do
  target="fuzz_$kind"
  corpus="build-asan/corpus/$kind"
  artifacts="build-asan/artifacts/$target"
  log="build-asan/logs/$target.log"
  mkdir -p "$corpus" "$artifacts"
  cp -n tests/fuzz/corpus/"$kind"/* "$corpus"/
  set +e
  # shellcheck disable=SC2086  # SEEDS holds several folders
  "build-asan/tests/fuzz/$target" -max_total_time="$SECS" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$artifacts/" "$corpus" ${SEEDS[$kind]} >"$log" 2>&1
  rc=$?
  set -e
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
  if ((rc == 0)); then
    echo "fuzz: $target: ok, ${runs:-?} inputs in $SECS s (${rate:-?}/s), corpus $(find "$corpus" -type f | wc -l) files"
  else
    failed=1
    echo "fuzz: $target: FAILED (exit $rc) after ${runs:-?} inputs; the end of $log:"
    grep -v -E '^#[0-9]+|^\s*NEW_FUNC|^"' "$log" | tail -n 60
    crash=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -n 1)
    echo "crash file: ${crash:-(none written; see $log)}"
    [[ -n "$crash" ]] && echo "reproduce: build-asan/tests/fuzz/$target $crash"
  fi
done
echo "fuzz: done in $(($(date +%s) - start)) s"
exit $failed
