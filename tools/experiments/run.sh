#!/usr/bin/env bash
# Regenerate every number and figure of tools/experiments/experiments.md (issue 6) in one command:
#   tools/experiments/run.sh [build-dir]        (default: build)
# Builds naowalk-sim, runs the joint identification (joint-response) and the CoM phase comparison (com-phase.sh),
# tilt-release (open, avc), push-walk-on-spot at 3 N·s (all four configurations), the speed sweep (open, both) and
# a 30 s forward walk at 0.3 m/s (issue 13),
# the push envelope (push-sweep: 204 cells, ~6 min on 2 cores) and the model sensitivity (model-sensitivity over the variants of
# tools/experiments/model-variants.ini), each a sweep on all cores, copies the metrics and the figures next to
# the document (tools/experiments/results/, tools/experiments/figures/), and renders the frame sheets and videos
# (film.sh, ~1 min), the field walk's tables (field-walk-ablation.sh, field-walk-variants.sh, swing-clearance.sh, turning.sh)
# and the recovery times after pushes at 80 % of the envelope (recovery.sh, five phases × five noise seeds, ~1 min).
# About 17 min on 2 cores.
# Across machines: run the sweeps with --shard K/N and merge them (README "Sweeps on many machines").
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-${NAOWALK_BUILD_DIR:-build}}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target naowalk-sim -j2
sim="$build"/tools/sim/naowalk-sim
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$sim" --scenario tilt-release --out "$out"/tilt-release
"$sim" --scenario push-walk-on-spot --push-impulse 3.0 --out "$out"/push-walk-on-spot
"$sim" --scenario push-sweep --out "$out"/push-sweep
"$sim" --scenario model-sensitivity --out "$out"/model-sensitivity >/dev/null
"$sim" --scenario joint-response --out "$out"/joint-response >/dev/null
# The field walk (issue 13): the speed sweep (open, both and the default full) and 30 s forward at 0.3 m/s.
"$sim" --scenario speed-sweep --balance open --out "$out"/speeds-open >/dev/null
"$sim" --scenario speed-sweep --balance both --out "$out"/speeds-both >/dev/null
"$sim" --scenario speed-sweep --balance full --out "$out"/speeds-full >/dev/null
"$sim" --scenario tools/sim/scenarios/forward-0.3.json --no-figures --out "$out"/forward >/dev/null
# Two recovery steps after a forward push (issue 14).
"$sim" --scenario tools/sim/scenarios/recovery-step.json --no-figures --out "$out"/recovery-step >/dev/null
res=tools/experiments/results
fig=tools/experiments/figures
mkdir -p "$res" "$fig"
# The joint identification (issue 12): the fits and one figure per joint group (the trace, ~2.5 MB, is not kept).
cp "$out"/joint-response/joint-response.json "$res"/
for g in hip_yaw_pitch hip_roll hip_pitch knee_pitch ankle_pitch ankle_roll; do
  if [ -f "$out/joint-response/joint-response_$g.png" ]; then cp "$out/joint-response/joint-response_$g.png" "$fig"/; fi
done
tools/experiments/com-phase.sh "$build"
# The field walk's on/off table and its robustness over the model variants (issue 13, ~4 + ~6 min).
tools/experiments/field-walk-ablation.sh "$build" > "$res"/field-walk-ablation.md
tools/experiments/field-walk-variants.sh "$build" > "$res"/field-walk-variants.md
tools/experiments/swing-clearance.sh "$build" > "$res"/swing-clearance.md
tools/experiments/turning.sh "$build" > "$res"/turning.md
cp "$out"/tilt-release/metrics.json "$res"/tilt-release.json
cp "$out"/push-walk-on-spot/metrics.json "$res"/push-walk-on-spot.json
cp "$out"/push-sweep/envelope.json "$out"/push-sweep/envelope.md "$res"/
tools/experiments/recovery.sh "$build" "$res"/envelope.json all > "$res"/recovery.md
cp "$out"/model-sensitivity/model-sensitivity.md "$res"/
for c in open both full; do
  cp "$out"/speeds-$c/speeds.md "$res"/speeds-$c.md
  cp "$out"/speeds-$c/speeds.json "$res"/speeds-$c.json
  if [ -f "$out/speeds-$c/speeds.png" ]; then cp "$out/speeds-$c/speeds.png" "$fig"/speeds-$c.png; fi
done
cp "$out"/forward/metrics.json "$res"/forward-0.3.json
if command -v gnuplot >/dev/null; then
  gnuplot -e "csv='$out/forward/trace.csv'; png='$fig/forward_walk.png'; v=0.3; t0=10; t1=13" tools/experiments/forward_walk.gp
  gnuplot -e "csv='$out/recovery-step/trace.csv'; png='$fig/recovery_step.png'; t0=2.3; t1=4.0" tools/experiments/recovery_step.gp
fi
for f in tilt-release/roll_rate push-walk-on-spot/com_lateral push-walk-on-spot/step_timing push-sweep/envelope; do
  if [ -f "$out/$f.png" ]; then cp "$out/$f.png" "$fig/$(echo "$f" | tr / _).png"; fi
done
# The frame sheets (figures/frames_*.png) and videos (out/experiments/videos/, not committed) of issue 16.
tools/experiments/film.sh "$build"
echo "results in $res, figures in $fig (numbers quoted in tools/experiments/experiments.md)"
