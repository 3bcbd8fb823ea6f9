#!/usr/bin/env bash
# One naowalk-sim sweep as a Slurm job array: array task K of N runs shard K/N of the sweep's run list into
# OUT/shard-K (README "Sweeps on many machines"; which runs go to which shard: src/sim/experiment_sweeps.hpp).
#
#   jid=$(sbatch --parsable --array=1-8 tools/cluster/sweep.sbatch push-sweep out/push-sweep)
#   sbatch --dependency=afterok:"$jid" --wrap 'build/tools/sim/naowalk-sim --merge out/push-sweep/shard-* --out out/push-sweep'
#
# Arguments: SCENARIO (push-sweep, tilt-release, model-sensitivity, push-walk-on-spot), OUT (a directory on a
# file system every node sees), then any further naowalk-sim options (the same for every task: the merge
# refuses shards run with different parameters). Submit from the repository, built beforehand
# (cmake --build build --target naowalk-sim); $NAOWALK_SIM names another binary. The array must be 1-N
# (a throttle such as 1-8%2 is fine): N is the array's task count. Each task uses the cores Slurm gives it
# (--cpus-per-task) for its own thread pool.
#SBATCH --job-name=naowalk-sweep
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
usage="usage: sbatch --array=1-N tools/cluster/sweep.sbatch SCENARIO OUT [naowalk-sim options...]"
scenario=${1:?$usage}
out=${2:?$usage}
shift 2
k=${SLURM_ARRAY_TASK_ID:?not an array task: $usage}
n=${SLURM_ARRAY_TASK_COUNT:?not an array task: $usage}
if [ "${SLURM_ARRAY_TASK_MIN:-1}" != 1 ] || [ "${SLURM_ARRAY_TASK_MAX:-$n}" != "$n" ]; then
  echo "sweep.sbatch: the array must be 1-$n (got ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?}): $usage" >&2
  exit 2
fi
cd "${SLURM_SUBMIT_DIR:-.}"
sim=${NAOWALK_SIM:-build/tools/sim/naowalk-sim}
exec "$sim" --scenario "$scenario" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-0}" --no-figures \
  --out "$out/shard-$k" "$@"
