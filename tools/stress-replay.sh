#!/usr/bin/env bash
# Why a golden-log replay runs its module with the watchdog deadline at its maximum — reproduced.
#   tools/stress-replay.sh [build-dir] [rounds] [busy]        defaults: build, 5, 3
# Replays each golden log ROUNDS times with naowalk-replay against a naowalk-module that is starved of the CPU
# (pinned to core 0 at nice 19 beside BUSY spin loops), once with the configuration the log was recorded with
# (answer_deadline 6 ms) and once with naowalk-replay --print-config (the recorded one, answer_deadline 1 s).
# Per round it prints whether the replay passed, its mismatches and the module's watchdog holds
# (status "missed_deadlines"). With 6 ms the starved module misses deadlines, every hold is an answer that
# differs from the log (the previous command, about one cycle's motion) and the replay fails; with 1 s it
# passes. That is the fresh-clone CI failure of test_golden_replay under ASan, where a cycle is ~15x slower.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
rounds=${2:-5}
busy=${3:-3}
replay=$build/tools/replay/naowalk-replay
module=$build/tools/module/naowalk-module
for b in "$replay" "$module"; do
  [[ -x $b ]] || { echo "stress-replay: $b not built (cmake --build $build)" >&2; exit 2; }
done

work=$(mktemp -d)
pids=()
cleanup() {
  if ((${#pids[@]})); then
    kill "${pids[@]}" 2>/dev/null || true
    wait "${pids[@]}" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
for ((i = 0; i < busy; ++i)); do
  taskset -c 0 bash -c 'while :; do :; done' &
  pids+=("$!")
done

port=$((20000 + $$ % 20000))
# One replay: prints "passed|FAILED mismatched=N holds=M".
replay_once() {  # log ini
  local log=$1 ini=$2 dev=$work/dev.sock out=$work/replay.txt rc=0 holds="?" status
  "$replay" "$log" --device "$dev" --control-port "$port" > "$out" 2>&1 &
  local rp=$!
  sleep 0.2
  taskset -c 0 nice -n 19 "$module" --device "$dev" --control-port "$port" --config "$ini" > /dev/null 2>&1 &
  local mp=$!
  wait "$rp" || rc=$?
  # The module's own count of the answers its watchdog sent (the hold) because a cycle missed the deadline.
  if exec 3<> "/dev/tcp/127.0.0.1/$port"; then
    printf 'status\n' >&3
    IFS= read -r -t 10 status <&3 || true
    exec 3>&-
    holds=$(sed -n 's/.*"missed_deadlines":\([0-9]*\).*/\1/p' <<< "$status")
  fi
  kill "$mp" 2>/dev/null || true
  wait "$mp" 2>/dev/null || true
  local mismatched
  mismatched=$(sed -n 's/.*compared, \([0-9]*\) mismatched.*/\1/p' "$out")
  if ((rc == 0)); then echo "passed mismatched=${mismatched:-?} holds=$holds"
  else echo "FAILED mismatched=${mismatched:-?} holds=$holds"; fi
  port=$((port + 1))
}

for log in test/data/golden-walk.nwlog test/data/golden-push.nwlog; do
  "$replay" "$log" --print-config > "$work/replay.ini"
  sed 's/^answer_deadline *= *.*/answer_deadline = 0.006/' "$work/replay.ini" > "$work/recorded.ini"
  grep -q '^answer_deadline = 0.006$' "$work/recorded.ini" || { echo "stress-replay: no answer_deadline key" >&2; exit 2; }
  for variant in recorded replay; do
    failed=0
    for ((r = 1; r <= rounds; ++r)); do
      line=$(replay_once "$log" "$work/$variant.ini")
      [[ $line == passed* ]] || failed=$((failed + 1))
      echo "$(basename "$log") deadline=$([[ $variant == recorded ]] && echo 6ms || echo 1s) round $r: $line"
    done
    echo "== $(basename "$log") deadline=$([[ $variant == recorded ]] && echo 6ms || echo 1s): $failed of $rounds replays failed"
  done
done
