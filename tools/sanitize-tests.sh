#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (gcc, RelWithDebInfo).
#   tools/sanitize-tests.sh [ctest arguments...]      e.g. tools/sanitize-tests.sh -L unit
# Configures build-asan (override with NAOWALK_ASAN_BUILD_DIR) with -DNAOWALK_SANITIZE=ON, builds everything
# and runs ctest. Any sanitizer report aborts the test that triggered it (-fno-sanitize-recover=all plus the
# options below), so ctest fails. RelWithDebInfo rather than Debug: -O2 keeps the sim tests within budget, and the
# line tables (NAOWALK_SANITIZE builds with -g1 -gz, CMakeLists.txt) still give file:line in every report.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${NAOWALK_ASAN_BUILD_DIR:-build-asan}
jobs=${NAOWALK_JOBS:-$(nproc)}

# halt_on_error/abort_on_error: a finding is a failure, never a log line. detect_leaks: LeakSanitizer at
# exit. strict_init_order / check_initialization_order: static-initialisation-order bugs.
export ASAN_OPTIONS=${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:detect_leaks=1:strict_init_order=1:check_initialization_order=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DNAOWALK_SANITIZE=ON
cmake --build "$build" -j"$jobs"
# install_consumer builds a project against the installed (instrumented) library. The exported targets do not
# carry -fsanitize, and the consumer must be compiled with it too, not only linked: Eigen switches to its own
# aligned malloc when __SANITIZE_ADDRESS__ is defined, so a non-ASan consumer frees the library's Eigen
# buffers with the wrong free (ASan: bad-free in ~WalkingEngine). CMake takes CXXFLAGS/LDFLAGS at the
# consumer's first configure: drop a consumer build left from an earlier configuration.
export CXXFLAGS="${CXXFLAGS:-} -fsanitize=address,undefined -fno-sanitize-recover=all"
export LDFLAGS="${LDFLAGS:-} -fsanitize=address,undefined"
rm -rf "$build/test/consumer-build"
start=$(date +%s)
status=0
# One ctest run like the Release suite's: no test depends on the machine's speed (the golden-log replay runs its
# module with the watchdog deadline at its maximum, module::replayConfig), so none needs running alone.
ctest --test-dir "$build" --output-on-failure -j"$jobs" "$@" || status=1
if ((status)); then
  echo "sanitize-tests: FAILED ($(( $(date +%s) - start )) s of tests)" >&2
  exit 1
fi
echo "sanitize-tests: ASan+UBSan suite passed in $(( $(date +%s) - start )) s"
