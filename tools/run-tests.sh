#!/usr/bin/env bash
# Install what is missing, build (Release) and run the whole test suite. This is what CI runs.
#   tools/run-tests.sh [ctest arguments...]     e.g. tools/run-tests.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh --dev
build=${NAOWALK_BUILD_DIR:-build}

# The three builds take ~1.3 GB at their peak (Release 0.07, ASan+UBSan 1.0, fuzz 0.23 GB). Refuse at once, with
# the numbers, when the disk cannot hold what is not built yet, rather than fail in a linker 15 minutes in.
need_kb=$((1500 * 1024))
for d in "$build" "${NAOWALK_ASAN_BUILD_DIR:-build-asan}" "${NAOWALK_FUZZ_BUILD_DIR:-build-fuzz}"; do
  [[ -d "$d" ]] && need_kb=$((need_kb - $(du -sk "$d" | cut -f1)))
done
free_kb=$(df -Pk . | awk 'NR == 2 { print $4 }')
if ((free_kb < need_kb)); then
  echo "run-tests: $((free_kb / 1024)) MB free on $(df -P . | awk 'NR == 2 { print $6 }'), the builds need" \
       "$((need_kb / 1024)) MB more; free some space and run again" >&2
  exit 2
fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "$@"
# Then the whole suite under ASan+UBSan (build-asan) and a 60-second smoke of every fuzz harness (build-fuzz).
tools/sanitize-tests.sh "$@"
tools/fuzz.sh 60
