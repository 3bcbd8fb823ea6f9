#!/bin/sh
# The soak (issue 7): one hour of simulated time, lock-step, on the simulated Nao behind the LoLA socket with the
# in-process locomotion module: random segments of walking on the spot, velocity requests anywhere in the engine's
# speed box (speedBox in include/naowalk/footstep_planner.hpp: up to the planner's forward, backward, sideways and
# turning limits, combined) and standing pauses, with the default configuration (full), a push every 6-12 s toward the
# support or swing side, forward or backward, up to 80 % of full's weakest envelope cell in that direction (issue 14),
# random control-endpoint traffic (read-only, malformed and over-long lines, every 20 ms wall).
# Checked: zero falls, zero missed answers, no NaN or out-of-limit joint command, the cycle log complete (record
# count = module cycles, no drops), control requests all answered, VmRSS growth < 1 MB (less the run's own
# records of exchanges, delays and pushes, ~0.5 MB in an hour: RunResult::records_kb). Exit status 3 if any
# fails. Paced at <= 6x real time (so the cycle log's writer keeps up): ~10 minutes of wall time.
#
#   tools/soak.sh [BUILD_DIR] [SECONDS] [SEED]      defaults: build, 3600, 1
#
# Summary on stdout; metrics.json in out/soak/ (the 1.4 GB cycle log is deleted after it was checked).
set -eu
build=${1:-build}
seconds=${2:-3600}
seed=${3:-1}
exec "$build/tools/sim/naowalk-sim" --scenario soak --seconds "$seconds" --seed "$seed" --out out/soak --no-figures
