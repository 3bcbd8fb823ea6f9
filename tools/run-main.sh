#!/usr/bin/env bash
# Install what is missing, build (Release) and run the main job: the simulated Nao (MuJoCo) walking on the
# spot under the naowalk locomotion module (in-process, over the LoLA device socket), pushed sideways with
# 1 N·s at t = 2.5 s, with both lateral balance controllers on. Writes metrics, trace and figures to
# out/sim/walk-on-spot/ and says where they are.
# Also renders the run headless (issue 16): a video walk-on-spot.mp4 and a frame sheet frames.png next to the
# metrics. Without GL or ffmpeg naowalk-sim says so and the run completes without them.
#   NAOWALK_BUILD_DIR   build directory (default: build)
#   --no-video          no video and no frame sheet (e.g. a machine without Mesa); also NAOWALK_NO_VIDEO=1
#   extra arguments     passed to naowalk-sim, e.g. --balance open --push-impulse 2.5
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
build=${NAOWALK_BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
# Only what the main job runs: naowalk-sim and the libraries it links (not the tests or the other tools),
# so a first run on a fresh machine reaches the walking robot sooner. tools/run-tests.sh builds everything
# in the same build directory later.
sim="$build"/tools/sim/naowalk-sim
if ! cmake --build "$build" -j"$(nproc)" --target naowalk-sim || [ ! -x "$sim" ]; then
  echo "run-main: $sim was not built (MuJoCo or the module library missing, or a compile error; see above)" >&2
  exit 1
fi
out=out/sim/walk-on-spot
args=()
video=(--video "$out"/walk-on-spot.mp4 --frames 6 --frames-at events --camera front)
if [[ "${NAOWALK_NO_VIDEO:-0}" == 1 ]]; then video=(); fi
for a in "$@"; do
  if [[ "$a" == --no-video ]]; then video=(); else args+=("$a"); fi
done
if ((${#video[@]} == 0)); then echo "run-main: no video (--no-video)"; fi
mkdir -p "$out"
"$sim" --scenario walk-on-spot --balance both --push-impulse 1.0 --push-time 2.5 --seconds 6 \
  --out "$out" ${video[@]+"${video[@]}"} ${args[@]+"${args[@]}"}
