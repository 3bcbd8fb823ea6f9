#!/usr/bin/env bash
# recovery.sh [build-dir] [envelope.json] [phases] — issue 14, item 4: how long the regular pace and the walking
# velocity take to come back after a push of 80 % of the full controller's own limit.
#
# For each condition of the envelope (spot: walking on the spot, pushed after the first exchange from 2.5 s;
# walk_0.2: forward at 0.2 m/s, pushed after the first exchange from 4 s), each direction and each phase (default
# 0.10 s; "all" = the envelope's five), one scenario run of `full` with a 0.1 s push at the torso CoM height of
# 0.8 × that cell's limit in envelope.json (default tools/experiments/results/envelope.json), through the module
# as a user runs it. Prints a Markdown table of pace_recovery_time_s and velocity_recovery_time_s (metrics.json;
# "–" where there is none, "fell" after a fall). Needs python3. ~2 s of CPU per run.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-"$repo/build"}
envelope=${2:-"$repo/tools/experiments/results/envelope.json"}
phases=${3:-0.10}
[ "$phases" = all ] && phases="0.00 0.05 0.10 0.15 0.20"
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

ls "$work"/*.json | xargs -P"$(nproc)" -I{} sh -c 'f={}; "$0" --scenario "$f" --out "${f%.json}" --no-figures >/dev/null 2>&1' "$sim"

echo "| condition | direction | phase s | impulse N·s | pace_recovery_time_s | velocity_recovery_time_s |"
echo "|---|---|---|---|---|---|"
python3 - "$work" <<'PY'
import glob, json, os, sys
dash = lambda v: "–" if v is None else "%.2f" % v
order = ["spot", "walk_0.2", "support", "swing", "forward", "backward"]
cells = [(os.path.basename(f)[:-5].rsplit("_", 2), f) for f in glob.glob(sys.argv[1] + "/*.json")]
for (cond, direction, phase), f in sorted(cells, key=lambda c: (order.index(c[0][0]), order.index(c[0][1]), c[0][2])):
    impulse = json.load(open(f))["pushes"][0]["impulse"]
    m = json.load(open(f[:-5] + "/metrics.json"))
    pace, velocity = ("fell", "fell") if m["fell"] else (dash(m.get("pace_recovery_time_s")),
                                                          dash(m.get("velocity_recovery_time_s")))
    print("| %s | %s | %s | %.2f | %s | %s |" % (cond, direction, phase, impulse, pace, velocity))
PY
