#!/usr/bin/env bash
# Builds aobake with AddressSanitizer and UndefinedBehaviorSanitizer (clang-14) in build-asan/ and runs the
# unit tests there: the tests that exercise the library in-process, and the command-line tests
# (test_malformed, test_cli_bake, test_cli_tools, test_interrupt, test_preview), which run the sanitized
# aobake command built beside them. The same folder holds the libFuzzer targets (scripts/fuzz.sh).
# Installs clang-14 and libclang-rt-14-dev when they are missing. Run after scripts/setup.sh.
# Usage: scripts/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/asan_build.sh
configure_asan_build sanitize
UNIT=(test_tclip test_texel_raster test_map_bake test_gltf_reader test_grid test_assembly test_reference
      test_stiff_cases test_samples test_unwrap test_level_gltf test_malformed test_seams
      test_cli_bake test_cli_tools test_interrupt test_preview test_runtime test_thread_pinning test_exr_deflate)
cmake --build build-asan -j"$(nproc)" --target aobake "${UNIT[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The test executables, one per core at a time; a failing one prints its log.
start=$SECONDS
printf '%s\n' "${UNIT[@]}" | xargs -P "$(nproc)" -I{} bash -c \
  'if build-asan/tests/{} --gtest_brief=1 > build-asan/{}.log 2>&1; then echo "sanitize: {} passed"; else
     echo "sanitize: {} FAILED"; cat build-asan/{}.log; exit 1; fi'
echo "sanitize: ${#UNIT[@]} test programs passed under ASan + UBSan in $((SECONDS - start)) s"
