#!/usr/bin/env bash
# The frame sheets and videos of tools/experiments/experiments.md (issue 16), rendered headless:
#   tools/experiments/film.sh [build-dir]      (default: build; also run by tools/experiments/run.sh)
# Sheets (small PNGs, committed): tools/experiments/figures/frames_*.png. Videos (not committed): out/experiments/
# videos/*.mp4. Each film is one lock-step run of naowalk-sim with --video and --frames; rendering does not change
# the run (test_render_determinism). Without GL or ffmpeg naowalk-sim says so and the sheets are left as they are.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-${NAOWALK_BUILD_DIR:-build}}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target naowalk-sim -j2
sim="$build"/tools/sim/naowalk-sim
fig=tools/experiments/figures
videos=out/experiments/videos
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
mkdir -p "$fig" "$videos"
film() {  # name camera frames-at naowalk-sim-arguments...
  local name=$1 camera=$2 at=$3
  shift 3
  "$sim" "$@" --no-figures --out "$out/$name" --camera "$camera" --video "$videos/$name.mp4" \
    --frames 6 --frames-at "$at" --frames-file "$fig/frames_$name.png"
}
# Tilt and release, 0.1 rad onto the right sole's outer edge, open loop, seen from the front. (The film is the
# scenario path: the module warms up on the flat robot and the tilt comes after, unlike Experiment 1's held
# warm-up; there the AVC at 0.1 rad falls, see experiments.md.)
film tilt-release front even --scenario tilt-release --balance open --tilt 0.1 --seconds 3
# A 3 N·s push while walking on the spot, both controllers: push start, the recovery steps, the fall if any.
film push-walk front events --scenario push-walk-on-spot --balance both --push-impulse 3.0 --seconds 5
# Forward walking at 0.1 m/s from a scenario file, from the side.
film fast-walk side even --scenario tools/sim/scenarios/fast-walk.json --seconds 6
ls -l "$fig"/frames_*.png "$videos"/*.mp4
