#!/usr/bin/env bash
# sweep-shards.sh NAOWALK_SIM SCRATCH — CTest sim_sweep_shards (issue 12, item 6): every sweep of naowalk-sim,
# run as 3 shards and merged, writes exactly the bytes of the unsharded run; malformed --shard values and
# shards that do not belong together are refused with a clear message.
#
# The grids are small so the test stays short under the sanitizers: push-sweep with one configuration, one
# phase, both conditions, one lateral and one sagittal direction, a 2 N·s bisection and 1 s survival (≤ 4 pushes
# per cell; 6 cells: the fixed pose swing and forward, then spot and walk_0.2 each swing and forward; 2 per shard); tilt-release without the tilt search, 2 s runs (2 configurations: shard 3 is empty);
# model-sensitivity with two variants, one impulse and 3 s runs (shard 3 empty); speed-sweep with one configuration,
# three directions (one cell per shard), 4 s holds and a coarse bisection (2–4 trials per cell). Figures are off:
# gnuplot's PNGs are not part of the comparison (the merge redraws them from the merged data when they are on).
set -euo pipefail
sim=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")  # absolute: the script changes directory
scratch=$2
rm -rf "$scratch"
mkdir -p "$scratch"
cd "$scratch"

fail() {
  echo "FAILED: $*" >&2
  exit 1
}

# expect_error "MESSAGE" COMMAND...: the command fails and says MESSAGE on stderr.
expect_error() {
  local message=$1
  shift
  if "$@" >out.txt 2>err.txt; then fail "'$*' succeeded, expected: $message"; fi
  grep -qF -- "$message" err.txt || { cat err.txt >&2; fail "'$*': stderr does not say: $message"; }
  echo "refused as expected: $*: $(head -1 err.txt)"
}

# Malformed --shard values, before any simulation.
expect_error "--shard '0/3': K must be in 1 … N = 3 (shards count from 1)" "$sim" --scenario push-sweep --shard 0/3 --out bad
expect_error "--shard '4/3': K must be in 1 … N = 3" "$sim" --scenario push-sweep --shard 4/3 --out bad
expect_error "--shard 'a/b': expected K/N, two whole numbers such as 2/8" "$sim" --scenario push-sweep --shard a/b --out bad
expect_error "--shard '3': expected K/N" "$sim" --scenario tilt-release --shard 3 --out bad
expect_error "--shard: 'walk-on-spot' is not a sweep" "$sim" --scenario walk-on-spot --shard 1/2 --out bad
expect_error "--merge: give the output directory with --out DIR" "$sim" --merge somewhere
expect_error "--directions: 'sideways' is not forward|backward|left|right|turn_left|turn_right" "$sim" \
  --scenario speed-sweep --directions forward,sideways --out bad
expect_error "--directions: left is given twice" "$sim" --scenario speed-sweep --directions left,left --out bad
expect_error "speed-sweep: --survive (the hold time) must be in [4, 120] s" "$sim" --scenario speed-sweep --survive 200 \
  --out bad
expect_error "--resolution: speed-sweep takes M_S or M_S,RAD_S" "$sim" --scenario speed-sweep --resolution 0.1,0.1,0.1 \
  --out bad
expect_error "--survive: push-sweep: must be in (0, 10] s" "$sim" --scenario push-sweep --survive 30 --out bad
expect_error "--directions: push-sweep: 'left' is not support|swing|forward|backward" "$sim" --scenario push-sweep \
  --directions swing,left --out bad
expect_error "--directions: forward is given twice" "$sim" --scenario push-sweep --directions forward,forward --out bad
expect_error "--conditions: 'walk_fast' is not spot or walk_V (V: forward speed in (0, 0.5] m/s)" "$sim" \
  --scenario push-sweep --conditions spot,walk_fast --out bad
expect_error "--conditions: walk_0.20 is given twice" "$sim" --scenario push-sweep --conditions walk_0.2,walk_0.20 --out bad
expect_error "--conditions: 'tilt-release' takes none" "$sim" --scenario tilt-release --conditions spot --out bad
[ ! -e bad ] || fail "a refused run wrote its output directory"

# sweep NAME ARGS...: the unsharded run into NAME/whole, 3 shards into NAME/shard-K, the merge into NAME/merged;
# then every file of the unsharded output must be in the merge with the same bytes, and nothing else.
sweep() {
  local name=$1
  shift
  local t0=$SECONDS
  "$sim" "$@" --no-figures --out "$name"/whole >"$name".whole.log
  for k in 1 2 3; do "$sim" "$@" --no-figures --shard "$k"/3 --out "$name"/shard-"$k" >"$name".shard-"$k".log; done
  [ ! -e "$name"/shard-1/metrics.json ] || fail "$name: a shard wrote the sweep's outputs"
  "$sim" --merge "$name"/shard-3 "$name"/shard-1 "$name"/shard-2 --out "$name"/merged --no-figures >"$name".merge.log
  (cd "$name"/whole && find . -type f | sort) >"$name".whole.files
  (cd "$name"/merged && find . -type f | sort) >"$name".merged.files
  diff "$name".whole.files "$name".merged.files || fail "$name: the merge has other files than the unsharded run"
  [ -s "$name".whole.files ] || fail "$name: no output"
  while read -r f; do
    cmp "$name/whole/$f" "$name/merged/$f" || fail "$name: $f differs between the unsharded run and the merge"
  done <"$name".whole.files
  echo "$name: 3 shards merged == unsharded, byte for byte: $(tr '\n' ' ' <"$name".whole.files)($((SECONDS - t0)) s)"
}

sweep push-sweep --scenario push-sweep --balance both --phases 0.1 --resolution 2 --survive 1 \
  --conditions spot,walk_0.2 --directions swing,forward --threads 2
sweep tilt-release --scenario tilt-release --no-tilt-search --seconds 2 --threads 2
printf '[default]\n\n[delay 3 cycles]\ntiming.delay_cycles = 3\n' >variants.ini
sweep model-sensitivity --scenario model-sensitivity --variants variants.ini --scan-impulses 3.0:0.5:3.0 \
  --seconds 3 --threads 2
sweep speed-sweep --scenario speed-sweep --balance open --directions forward,left,turn_right --survive 4 \
  --resolution 0.08,0.4 --threads 2

# Shards that do not belong together.
expect_error "missing shard(s) 2/3 of push-sweep" "$sim" --merge push-sweep/shard-1 push-sweep/shard-3 --out m1
cp -r push-sweep/shard-2 push-sweep/shard-2-again
expect_error "shard 2/3 given twice" "$sim" --merge push-sweep/shard-1 push-sweep/shard-2 push-sweep/shard-2-again \
  push-sweep/shard-3 --out m2
expect_error "shards of different sweeps" "$sim" --merge push-sweep/shard-1 push-sweep/shard-2 tilt-release/shard-3 --out m3
"$sim" --scenario tilt-release --no-tilt-search --seconds 2 --tilt 0.05 --no-figures --shard 3/3 --out other-tilt >/dev/null
expect_error "different parameters: tilt = 0.10000000000000001 in" "$sim" --merge tilt-release/shard-1 \
  tilt-release/shard-2 other-tilt --out m4
"$sim" --scenario tilt-release --no-tilt-search --seconds 2 --no-figures --shard 3/4 --out four >/dev/null
expect_error "different shard counts" "$sim" --merge tilt-release/shard-1 tilt-release/shard-2 four --out m5
expect_error "not a shard output" "$sim" --merge tilt-release/shard-1 tilt-release/shard-2 push-sweep/whole --out m6
for m in m1 m2 m3 m4 m5 m6; do [ ! -e "$m"/metrics.json ] || fail "a refused merge wrote $m/metrics.json"; done

cd /
rm -rf "$scratch"
echo "sweep shards: all checks passed"
