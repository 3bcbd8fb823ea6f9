#!/usr/bin/env bash
# physics-speed.sh [build-dir] — issue 12, item 5: how much faster the simulator got, and that it computes
# the same outcomes. One command; prints two tables.
#
# Variants, run interleaved in this one script so that they share the machine's load:
#   base  naowalk-sim of main at commit 3643f6b (built here in a temporary git worktree and build dir)
#   old   this tree's naowalk-sim with the old solver/runtime settings: the default sim_parameters.ini with
#         [solver] jacobian = auto (MuJoCo's choice, dense for this model: what 3643f6b ran) and
#         [runtime] snapshots = 0 — the same model and physics, the old way of computing them
#   new   this tree's naowalk-sim with the default sim_parameters.ini
# Workloads: a 20 s walk on the spot (`--scenario walk-on-spot --seconds 20 --balance both --no-figures`,
# the module behind the device socket; the median of REPS runs) and the push sweep on the base's grid
# (`--scenario push-sweep --no-figures`, all cores; this tree with `--conditions spot --directions support,swing`:
# the base knows neither, issue 14 added walk_0.2, forward and backward; this tree's grid still has the 10 cells
# of the configuration `full` more, 52 against 42). Cost = CPU seconds (user + sys of the process and its
# threads, bash's `time`), never wall time. Ratios: (a) base / new — what a user feels; (b) old / new — the
# same physics, only the solver/runtime settings differ.
# Outcome equality, old against new: every built-in scenario except the hour-long soak (fell / did not),
# the walk's trace, every push-envelope threshold (within 1 %), the largest recoverable tilt of
# tilt-release per configuration (within 1 %).
#
# Environment: REPS (walk repetitions, default 3), THREADS (push-sweep --threads, default all cores),
# BASE_COMMIT (default 3643f6b), KEEP=1 keeps the scratch folder. Needs git, cmake, a C++ compiler (ccache
# if present), python3 (reads envelope.json), and the project's dependencies (tools/install-deps.sh).
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-"$repo/build"}
reps=${REPS:-3}
threads=${THREADS:-0}
base_commit=${BASE_COMMIT:-3643f6b}
scratch=$(mktemp -d "${TMPDIR:-/tmp}/naowalk-physics-speed.XXXXXX")
cleanup() {
  git -C "$repo" worktree remove --force "$scratch/base-src" >/dev/null 2>&1 || true
  if [ "${KEEP:-0}" = 1 ]; then echo "scratch kept: $scratch"; else rm -rf "$scratch"; fi
}
trap cleanup EXIT
launcher=()
command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

echo "== building this tree ($build) and main at $base_commit ($scratch/base-build)" >&2
cmake -S "$repo" -B "$build" -DCMAKE_BUILD_TYPE=Release "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$(nproc)" --target naowalk-sim >/dev/null
git -C "$repo" worktree add --detach "$scratch/base-src" "$base_commit" >/dev/null 2>&1
cmake -S "$scratch/base-src" -B "$scratch/base-build" -DCMAKE_BUILD_TYPE=Release -DNAOWALK_BUILD_TESTS=OFF \
  "${launcher[@]}" >/dev/null
cmake --build "$scratch/base-build" -j"$(nproc)" --target naowalk-sim >/dev/null

new_sim=$build/tools/sim/naowalk-sim
base_sim=$scratch/base-build/tools/sim/naowalk-sim
new_ini=$repo/src/sim/sim_parameters.ini
old_ini=$scratch/old.ini
base_ini=$scratch/base-src/src/sim/sim_parameters.ini
sed -e 's/^jacobian *=.*/jacobian = auto/' -e 's/^snapshots *=.*/snapshots = 0/' "$new_ini" >"$old_ini"
grep -q '^jacobian = auto' "$old_ini" && grep -q '^snapshots = 0' "$old_ini" ||
  { echo "physics-speed.sh: cannot derive the old settings from $new_ini" >&2; exit 1; }

# run VARIANT OUTDIR ARGS... — one naowalk-sim run; prints its CPU seconds (user + sys)
run() {
  local variant=$1 out=$2; shift 2
  local sim=$new_sim ini=$new_ini
  case $variant in
    base) sim=$base_sim ini=$base_ini ;;
    old) ini=$old_ini ;;
  esac
  mkdir -p "$out"
  local t
  t=$( { TIMEFORMAT='%3U %3S'; time "$sim" --sim-parameters "$ini" --out "$out" "$@" >"$out/stdout" 2>"$out/stderr"; } 2>&1 ) ||
    { echo "physics-speed.sh: $variant $* failed (see $out/stderr)" >&2; cat "$out/stderr" >&2; exit 1; }
  awk '{printf "%.3f\n", $1 + $2}' <<<"$t"
}
median() { sort -g | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }

declare -A walk=()
echo "== walk on the spot, 20 s, $reps x 3 variants" >&2
for r in $(seq "$reps"); do
  for v in base old new; do
    walk[$v]+="$(run "$v" "$scratch/walk-$v-$r" --scenario walk-on-spot --seconds 20 --balance both --no-figures) "
  done
done
echo "== push sweep, 3 variants (several minutes)" >&2
declare -A sweep=()
for v in base old new; do
  grid=()
  [ "$v" = base ] || grid=(--conditions spot --directions support,swing)  # the base's grid (see above)
  sweep[$v]=$(run "$v" "$scratch/sweep-$v" --scenario push-sweep --no-figures --threads "$threads" "${grid[@]}")
done

declare -A wmed=()
for v in base old new; do wmed[$v]=$(tr ' ' '\n' <<<"${walk[$v]}" | grep . | median); done
echo
echo "Physics speed (CPU seconds = user + sys; walk: median of $reps)"
echo
echo "| workload | base $base_commit | old settings | new | (a) base/new | (b) old/new |"
echo "|---|---|---|---|---|---|"
printf '| walk-on-spot 20 s, both | %s | %s | %s | %s | %s |\n' "${wmed[base]}" "${wmed[old]}" "${wmed[new]}" \
  "$(ratio "${wmed[base]}" "${wmed[new]}")" "$(ratio "${wmed[old]}" "${wmed[new]}")"
# The sweep's own count ("push-sweep: 52 runs in 17 s wall"; older builds printed the number first).
printf '| push-sweep (%s runs) | %s | %s | %s | %s | %s |\n' "$(grep -oE '(^|: )[0-9]+ runs' "$scratch/sweep-new/stdout" | grep -oE '[0-9]+')" \
  "${sweep[base]}" "${sweep[old]}" "${sweep[new]}" "$(ratio "${sweep[base]}" "${sweep[new]}")" \
  "$(ratio "${sweep[old]}" "${sweep[new]}")"
echo "(walk runs: base ${walk[base]}| old ${walk[old]}| new ${walk[new]})"

# ---- outcome equality, old settings against new
echo "== outcomes: every built-in scenario, tilt-release limits (old and new settings)" >&2
fails=0
rows=()
fell_of() { grep -o '"fell": [a-z]*' "$1" | cut -d' ' -f2 | paste -sd/ -; }  # every configuration's
for sc in stand walk-on-spot walk push-stand push-walk-on-spot; do
  for v in old new; do run "$v" "$scratch/scen-$sc-$v" --scenario "$sc" --no-figures >/dev/null; done
  a=$(fell_of "$scratch/scen-$sc-old/metrics.json") b=$(fell_of "$scratch/scen-$sc-new/metrics.json")
  ok=yes; [ "$a" = "$b" ] || { ok=NO; fails=$((fails + 1)); }
  f=trace.csv; [ -f "$scratch/scen-$sc-old/$f" ] || f=trace_both.csv
  if cmp -s "$scratch/scen-$sc-old/$f" "$scratch/scen-$sc-new/$f"; then same="$f identical"
  else  # column 3 is com_y in both trace formats
    same="$f: largest com_y difference $(paste -d, "$scratch/scen-$sc-old/$f" "$scratch/scen-$sc-new/$f" |
      awk -F, -v n="$(head -1 "$scratch/scen-$sc-old/$f" | awk -F, '{print NF}')" \
        'NR > 1 {d = $3 - $(n + 3); if (d < 0) d = -d; if (d > m) m = d} END {printf "%.2g", m}') m"
  fi
  rows+=("| $sc | fell $a | fell $b | $same | $ok |")
done
for v in old new; do run "$v" "$scratch/tilt-$v" --scenario tilt-release --no-figures >/dev/null; done
tilts() {  # configuration fell largest_recoverable_tilt_rad, one line each
  grep -o '"configurations": {.*' "$1" | grep -o '"configuration": "[a-z]*", "fell": [a-z]*[^}]*"largest_recoverable_tilt_rad": [-0-9.e]*' |
    sed -E 's/"configuration": "([a-z]*)", "fell": ([a-z]*).*"largest_recoverable_tilt_rad": ([-0-9.e]*)/\1 \2 \3/'
}
while read -r cfg fell_old tilt_old && read -r _ fell_new tilt_new <&3; do
  ok=$(awk -v a="$tilt_old" -v b="$tilt_new" 'BEGIN {d = a - b; if (d < 0) d = -d; print (d <= 0.01 * a) ? "yes" : "NO"}')
  [ "$fell_old" = "$fell_new" ] || ok=NO
  [ "$ok" = yes ] || fails=$((fails + 1))
  rows+=("| tilt-release $cfg | fell $fell_old, limit $tilt_old rad | fell $fell_new, limit $tilt_new rad | within 1 % | $ok |")
done < <(tilts "$scratch/tilt-old/metrics.json") 3< <(tilts "$scratch/tilt-new/metrics.json")
# push envelope: every cell of envelope.json, one "condition configuration direction phase impulse" line each,
# sorted (the base's layout {configuration: {direction: ...}}, before the conditions of issue 14, is spot's)
cells() {
  python3 - "$1" <<'PY' | sort
import json, sys
e = json.load(open(sys.argv[1]))
if "spot" not in e:
    e = {"spot": e}
for condition, configurations in e.items():
    for configuration, directions in configurations.items():
        for direction, phases in directions.items():
            for phase, impulse in phases.items():
                print(condition, configuration, direction, phase, impulse)
PY
}
env_cmp=$(paste -d' ' <(cells "$scratch/sweep-old/envelope.json") <(cells "$scratch/sweep-new/envelope.json") |
  awk '{if ($1 != $6 || $2 != $7 || $3 != $8 || $4 != $9) bad++; d = $5 - $10; if (d < 0) d = -d; if (d > 0.01 * $5) bad++;
        if (d > m) m = d; n++} END {printf "%d %d %g", n, bad + 0, m + 0}')
read -r ncells badcells maxdiff <<<"$env_cmp"
[ "$badcells" = 0 ] && [ "$ncells" -gt 0 ] || fails=$((fails + 1))
rows+=("| push-sweep envelope | $ncells cells | $ncells cells | largest difference $maxdiff N s | $([ "$badcells" = 0 ] && echo yes || echo NO) |")
# base against new: the cells both have (all of the base's), equal to the last digit?
base_env=$(join -j1 <(cells "$scratch/sweep-base/envelope.json" | awk '{print $1 "/" $2 "/" $3 "/" $4, $5}' | sort) \
  <(cells "$scratch/sweep-new/envelope.json" | awk '{print $1 "/" $2 "/" $3 "/" $4, $5}' | sort) |
  awk -v all="$(cells "$scratch/sweep-base/envelope.json" | wc -l)" '{n++; if ($2 != $3) d++}
    END {print (n == all && d == 0) ? "identical on the base'"'"'s " n " cells" : "differs (" d + 0 " of " n " shared cells)"}')

echo
echo "Outcomes, old settings against new (base $base_commit against new: envelope.json $base_env)"
echo
echo "| scenario | old settings | new | comparison | equal |"
echo "|---|---|---|---|---|"
printf '%s\n' "${rows[@]}"
echo
[ "$fails" = 0 ] && echo "all outcomes equal" || echo "$fails outcome(s) differ"
exit $((fails > 0))
