#!/usr/bin/env bash
# recovery.sh [build-dir] [envelope.json] [phases] [seeds] — issue 14, item 4: how long the regular pace and the
# walking velocity take to come back after a push of 80 % of the full controller's own limit.
#
# For each condition of the envelope (spot: walking on the spot, pushed after the first exchange from 2.5 s;
# walk_0.2: forward at 0.2 m/s, pushed after the first exchange from 4 s), each direction and each phase (default
# 0.10 s; "all" = the envelope's five), scenario runs of `full` with a 0.1 s push at the torso CoM height of
# 0.8 × that cell's limit in envelope.json (default tools/experiments/results/envelope.json), through the module
# as a user runs it, once per sensor-noise seed 1 … seeds (default 5; the scenarios' default seed is 1).
# Why several seeds: the pace counts as regular when three steps keep their duration and their sway stays within
# 20 % of the sway before the push, and the undisturbed gait's own sway varies by up to ±20 % from cycle to
# cycle, so one run's time jumps by a gait cycle (0.5 s) with the noise (spot, support side: 1.52 s with seed 1,
# 0.70–0.77 s with seeds 2–8). Prints a Markdown table per cell: the median and the range over the seeds of
# pace_recovery_time_s and velocity_recovery_time_s, "median [shortest, longest]" (metrics.json; "–" where there is
# none, "fell" after a fall; both count as longer than any time), the medians of the velocity's forward and sideways
# components on their own (forward_ / sideways_velocity_recovery_time_s: which of the two holds a walking cell back),
# and in how many seeds the cell's target holds (on the spot the pace within 1.0 s, walking the velocity within
# 1.5 s); then the totals. Needs python3. ~2 s of CPU per run.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-"$repo/build"}
envelope=${2:-"$repo/tools/experiments/results/envelope.json"}
phases=${3:-0.10}
[ "$phases" = all ] && phases="0.00 0.05 0.10 0.15 0.20"
seeds=${4:-5}
[[ "$seeds" =~ ^[1-9][0-9]*$ ]] || { echo "recovery.sh: seeds must be a positive whole number, not '$seeds'" >&2; exit 2; }
sim=$build/tools/sim/naowalk-sim
[ -x "$sim" ] || { echo "recovery.sh: $sim not built (cmake --build $build --target naowalk-sim)" >&2; exit 1; }
work=$(mktemp -d "${TMPDIR:-/tmp}/naowalk-recovery.XXXXXX")
trap 'rm -rf "$work"' EXIT

# One scenario file per cell; the walking start and the earliest push time are the envelope's (experiments.hpp).
python3 - "$envelope" "$work" $phases <<'PY'
import json, sys
envelope, work, phases = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3:]
for cond, start, walk in (("spot", 2.5, {"action": "walk-on-spot"}),
                          ("walk_0.2", 4.0, {"action": "move", "vx": 0.2, "vy": 0, "vtheta": 0})):
    for direction in ("support", "swing", "forward", "backward"):
        for phase in phases:
            limit = envelope[cond]["full"][direction]["%.2f" % float(phase)]
            if limit is None: continue
            scenario = {"name": "recovery", "controller": "module", "balance": "full", "seconds": start + 6,
                        "stop_after_fall": 1.0, "events": [dict(walk, time=0.0)],
                        "pushes": [{"impulse": round(0.8 * limit, 3), "duration": 0.1, "height": 0.043, "time": start,
                                    "after_exchange": True, "phase": float(phase), "direction": direction}]}
            json.dump(scenario, open("%s/%s_%s_%s.json" % (work, cond, direction, phase), "w"))
PY

for f in "$work"/*.json; do
  for seed in $(seq 1 "$seeds"); do echo "$f $seed"; done
done | xargs -P"$(nproc)" -L1 sh -c '"$0" --scenario "$1" --seed "$2" --out "${1%.json}/seed$2" --no-figures >/dev/null 2>&1' "$sim"

echo "| condition | direction | phase s | impulse N·s | pace_recovery_time_s median [range] | velocity_recovery_time_s median [range] | forward / sideways median | target met (seeds) |"
echo "|---|---|---|---|---|---|---|---|"
python3 - "$work" "$seeds" <<'PY'
import glob, json, math, os, sys
work, seeds = sys.argv[1], int(sys.argv[2])
order = ["spot", "walk_0.2", "support", "swing", "forward", "backward"]
target = {"spot": ("pace_recovery_time_s", 1.0), "walk_0.2": ("velocity_recovery_time_s", 1.5)}

def text(v):
    return "fell" if v == "fell" else "–" if v is None else "%.2f" % v

def key(v):  # longer than any time: none ("–"), and after it a fall
    return (math.inf, v == "fell") if v in (None, "fell") else (v, False)

def median(values):
    return text(sorted(values, key=key)[(len(values) - 1) // 2])

def summary(values):  # median [shortest, longest]
    s = sorted(values, key=key)
    return median(s) if s[0] == s[-1] else "%s [%s, %s]" % (median(s), text(s[0]), text(s[-1]))

def outcome(m, name):  # a time, None, or "fell"
    return "fell" if m["fell"] else m.get(name)

cells = [(os.path.basename(f)[:-5].rsplit("_", 2), f) for f in glob.glob(work + "/*.json")]
met_runs = falls = 0
for (cond, direction, phase), f in sorted(cells, key=lambda c: (order.index(c[0][0]), order.index(c[0][1]), c[0][2])):
    impulse = json.load(open(f))["pushes"][0]["impulse"]
    runs = [json.load(open("%s/seed%d/metrics.json" % (f[:-5], k))) for k in range(1, seeds + 1)]
    name, limit = target[cond]
    met = sum(1 for m in runs if outcome(m, name) not in (None, "fell") and m[name] <= limit)
    met_runs += met
    falls += sum(1 for m in runs if m["fell"])
    parts = " / ".join(median([outcome(m, "%s_velocity_recovery_time_s" % c) for m in runs]) for c in ("forward", "sideways"))
    print("| %s | %s | %s | %.2f | %s | %s | %s | %d / %d |" %
          (cond, direction, phase, impulse, summary([outcome(m, "pace_recovery_time_s") for m in runs]),
           summary([outcome(m, "velocity_recovery_time_s") for m in runs]), parts, met, seeds))
print("\n%d cells × %d seeds: the target met in %d of %d runs, %d falls." %
      (len(cells), seeds, met_runs, len(cells) * seeds, falls))
PY
