#!/usr/bin/env bash
# Install what is missing, build (Release) and run the main job: the Nao walking pattern on the spot,
# computed by the preview MPC, written to out/pattern.csv with a summary (and a figure when gnuplot is present).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
build=${NAOWALK_BUILD_DIR:-build}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j"$(nproc)"
mkdir -p out
"$build"/tools/pattern/naowalk-pattern --walk-on-spot --seconds 10 --out out/pattern.csv
"$build"/tools/pattern/naowalk-pattern --walk-on-spot --seconds 10 --summary
if command -v gnuplot >/dev/null; then
  gnuplot -e "csv='out/pattern.csv'; png='out/pattern.png'" tools/pattern/pattern.gp
  echo "figure: out/pattern.png"
fi
echo "trace: out/pattern.csv"
