#!/usr/bin/env bash
# The README's test command (tools/run-tests.sh) while N busy processes compete for the CPU.
#   tools/run-tests-under-load.sh [N] [run-tests arguments...]      N: busy processes, default one per core
# No test outcome may depend on the machine's speed or load; this is how that is checked. The busy
# processes are plain spin loops at the tests' own priority, so the scheduler shares every core between
# them and the tests. They are stopped when the tests end, fail or are interrupted. Combine with taskset to
# squeeze the whole run onto fewer cores, e.g. `taskset -c 0 tools/run-tests-under-load.sh`.
set -euo pipefail
cd "$(dirname "$0")/.."

n=$(nproc)
if (($# > 0)) && [[ $1 =~ ^[0-9]+$ ]]; then
  n=$1
  shift
fi

pids=()
stop_load() {
  if ((${#pids[@]})); then
    kill "${pids[@]}" 2>/dev/null || true
    wait "${pids[@]}" 2>/dev/null || true
  fi
  pids=()
}
trap stop_load EXIT
trap 'exit 130' INT TERM

for ((i = 0; i < n; ++i)); do
  (while :; do :; done) &
  pids+=("$!")
done
echo "run-tests-under-load: $n busy process(es) beside the tests (pids ${pids[*]})"

start=$(date +%s)
status=0
tools/run-tests.sh "$@" || status=$?
stop_load
echo "run-tests-under-load: tools/run-tests.sh exited $status after $(($(date +%s) - start)) s with $n busy process(es)"
exit "$status"
