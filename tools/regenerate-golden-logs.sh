#!/usr/bin/env bash
# Regenerate the golden cycle logs in test/data (the replay tests, CTest label `replay`, check against them).
#   tools/regenerate-golden-logs.sh [build-dir]      (default: build)
# Run it after a deliberate change of the engine's or the module's behaviour, look at the summary lines,
# and commit the new logs together with the change. Each log must stay < 1 MB.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-${NAOWALK_BUILD_DIR:-build}}
cmake --build "$build" --target naowalk-replay -j2
for scenario in walk push; do
  out=test/data/golden-$scenario.nwlog
  "$build"/tools/replay/naowalk-replay --record "$out" --scenario "$scenario"
  size=$(stat -c %s "$out")
  if [ "$size" -ge 1048576 ]; then echo "error: $out is $size bytes (limit 1 MB)" >&2; exit 1; fi
done
