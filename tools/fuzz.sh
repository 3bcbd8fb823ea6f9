#!/usr/bin/env bash
# Build the libFuzzer harnesses (clang, ASan+UBSan) and run each for SECONDS (default 60).
#   tools/fuzz.sh [SECONDS] [HARNESS...]      e.g. tools/fuzz.sh 600 fuzz_lola
# Harnesses: fuzz_lola (LoLA decoders, scanMessage, msgpack reader), fuzz_control_line (control
# commands), fuzz_config (parameter-file loader). Each starts from a copy of its committed seeds
# (test/fuzz/corpus/<name>/) in a temporary work corpus, so corpus growth never lands in the repo.
# Prints executions and coverage (libFuzzer's final cov:/ft:) per harness; exits non-zero if any harness
# crashes, leaks, times out or violates an invariant. A crashing input is kept in $build/artifacts/ (add it
# to test/fuzz/corpus/<name>/ as a regression seed once fixed). NAOWALK_FUZZ_BUILD_DIR overrides the
# build directory (default build-fuzz), NAOWALK_FUZZ_KEEP=1 keeps the work corpora.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
harnesses=("$@")
((${#harnesses[@]})) || harnesses=(fuzz_lola fuzz_control_line fuzz_config)
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be a whole number, not '$seconds'" >&2; exit 2; }

build=${NAOWALK_FUZZ_BUILD_DIR:-build-fuzz}
jobs=${NAOWALK_JOBS:-$(nproc)}
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ not found (tools/install-deps.sh --dev)" >&2; exit 2; }

# Tests and tools off: in a fuzzing build the libraries carry the fuzzer instrumentation (test/fuzz/CMakeLists.txt).
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DNAOWALK_FUZZ=ON -DNAOWALK_BUILD_TESTS=OFF -DNAOWALK_BUILD_TOOLS=OFF >/dev/null
cmake --build "$build" -j"$jobs" --target "${harnesses[@]}"

work=$(mktemp -d "${TMPDIR:-/tmp}/naowalk-fuzz.XXXXXX")
if [[ "${NAOWALK_FUZZ_KEEP:-0}" != 1 ]]; then trap 'rm -rf "$work"' EXIT; fi
artifacts="$build/artifacts"
mkdir -p "$artifacts"
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}

failed=()
summary=()
for h in "${harnesses[@]}"; do
  name=${h#fuzz_}
  seeds="test/fuzz/corpus/$name"
  [[ -d "$seeds" ]] || { echo "fuzz.sh: no seed corpus $seeds" >&2; exit 2; }
  mkdir -p "$work/$name"
  cp "$seeds"/* "$work/$name/"
  dict=()
  [[ -f "test/fuzz/$name.dict" ]] && dict=(-dict="test/fuzz/$name.dict")
  log="$work/$name.log"
  echo "fuzz.sh: $h for ${seconds} s (seeds: $(ls "$seeds" | wc -l), log: $log)"
  set +e
  # max_len 8192: twice kMaxPacketSize, so the Oversized paths are reachable. -timeout: one input taking
  # 10 s is a hang. The work corpus alone is passed, so new units go there and not into the repo.
  "$build/test/fuzz/$h" "$work/$name" "${dict[@]}" -max_total_time="$seconds" -max_len=8192 -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts/$h-" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -oE 'stat::number_of_executed_units:[[:space:]]*[0-9]+' "$log" | grep -o '[0-9]*$' || true)
  rate=$(grep -oE 'stat::average_exec_per_sec:[[:space:]]*[0-9]+' "$log" | grep -o '[0-9]*$' || true)
  last=$(grep -E '^#[0-9]+.*cov: ' "$log" | tail -1 || true)
  cov=$(sed -n 's/.*cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.*ft: \([0-9]*\).*/\1/p' <<<"$last")
  corp=$(sed -n 's/.*corp: \([0-9]*\/[0-9a-zA-Z]*\).*/\1/p' <<<"$last")
  line="$h: ${execs:-?} executions (${rate:-?}/s), cov: ${cov:-?} ft: ${ft:-?} corpus: ${corp:-?}"
  if ((rc != 0)); then
    line+=" — FAILED (exit $rc)"
    failed+=("$h")
    echo "---- $h: last lines of $log ----"
    tail -40 "$log"
    ls "$artifacts"/"$h"-* 2>/dev/null | sed 's/^/crashing input: /' || true
  fi
  echo "$line"
  summary+=("$line")
done

echo "==== fuzz summary (${seconds} s each) ===="
printf '%s\n' "${summary[@]}"
if ((${#failed[@]})); then
  echo "fuzz.sh: FAILED: ${failed[*]}" >&2
  [[ "${NAOWALK_FUZZ_KEEP:-0}" == 1 ]] || cp "$work"/*.log "$artifacts"/ 2>/dev/null || true
  exit 1
fi
