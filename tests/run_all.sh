#!/usr/bin/env bash
# The test command of the README: builds balins (Release), runs every test,
# then builds once more with AddressSanitizer + UndefinedBehaviorSanitizer and
# runs the tests again. Run from the repository root.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="${BALINS_JOBS:-2}"
# Ninja when installed (tools/install_deps.sh installs it): unlike the
# Makefiles it compiles a library's files while the libraries it depends on
# still build, so both cores stay busy at the ends of the long solver and
# lidar files. An existing build folder keeps the generator it was made with.
generator=()
if command -v ninja >/dev/null; then generator=(-G Ninja); fi
# configure <dir> <cmake args...>: the generator is given for a new folder only.
configure() {
  local dir="$1"; shift
  if [ -f "$dir/CMakeCache.txt" ]; then
    cmake -S . -B "$dir" "$@" >/dev/null
  else
    cmake -S . -B "$dir" "${generator[@]}" "$@" >/dev/null
  fi
}

# phase <title>: a header with the clock time and the seconds since the start,
# so that a CI log shows where its time went.
started=$(date +%s)
phase() { echo "== $1 == [$(date +%T), +$(( $(date +%s) - started )) s]"; }

phase "Release build and tests"
configure build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"

if [ "${BALINS_SKIP_SANITIZE:-0}" != "1" ]; then
  phase "ASan + UBSan build and tests"
  # -O1 without -g (NDEBUG as in the Release pass): the usual optimisation for ASan; it compiles the
  # Eigen-heavy code about 3x faster than -O2 -g, which keeps the whole CI run within its budget.
  configure build-sanitize -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -DNDEBUG" \
            -DBALINS_SANITIZE=ON -DBALINS_BUILD_BENCHMARKS=OFF
  # Only what the sanitized tests run: the test executables and the libraries
  # they link, not the balins command line (only the SLOW tests run it).
  cmake --build build-sanitize -j"$jobs" --target balins_tests
  # Tests labelled "slow" (long end-to-end runs) are skipped under the sanitizers.
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    ctest --test-dir build-sanitize --output-on-failure -j"$jobs" -LE slow
fi

# Embedded checks (tests/embedded_checks.sh): the examples against an install
# of the Release build above, the minimal configuration cross-built for
# aarch64 with tests and examples under qemu. BALINS_SKIP_EMBEDDED=1 skips
# them, BALINS_SKIP_AARCH64=1 only the aarch64 part.
if [ "${BALINS_SKIP_EMBEDDED:-0}" != "1" ]; then
  phase "Embedded checks"
  bash tests/embedded_checks.sh
fi
phase "Done"
