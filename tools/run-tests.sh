#!/usr/bin/env bash
# Install what is missing, build (Release) and run the whole test suite. This is what CI runs.
#   tools/run-tests.sh [ctest arguments...]     e.g. tools/run-tests.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh --dev
build=${NAOWALK_BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "$@"
# Then the whole suite under ASan+UBSan (build-asan) and a 60-second smoke of every fuzz harness (build-fuzz).
tools/sanitize-tests.sh "$@"
tools/fuzz.sh 60
