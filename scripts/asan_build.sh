# Sourced by scripts/sanitize.sh and scripts/fuzz.sh: `configure_asan_build TAG` installs clang-14 and
# libFuzzer (libclang-rt-14-dev) when missing and configures build-asan/ (AddressSanitizer and
# UndefinedBehaviorSanitizer, libFuzzer targets), the one folder and configuration both scripts build in.
source scripts/apt_packages.sh
configure_asan_build() {
  ensure_packages "$1" clang-14 libclang-rt-14-dev cmake ninja-build
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DAOBAKE_SANITIZE=ON -DAOBAKE_FUZZ=ON -DAOBAKE_BENCHMARKS=OFF >/dev/null
}
