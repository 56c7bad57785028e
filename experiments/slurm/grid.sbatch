#!/usr/bin/env bash
#SBATCH --job-name=betr-grid
#SBATCH --cpus-per-task=2
#SBATCH --output=betr-grid-%A_%a.out
# One shard of an experiment grid per array task: `sbatch --array=0-(N-1) grid.sbatch OUT
# EXPERIMENT_FLAGS...` runs shard $SLURM_ARRAY_TASK_ID of N into OUT/shard-I. A task that
# Slurm requeues (a node lost, a preemption) finds its grid.json and resumes: finished runs
# are kept. submit.sh submits the array and the merge after it.
set -euo pipefail
out=$1
shift
bin=${BETR_EXPERIMENT:-target/release/examples/experiment}
i=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
threads=${SLURM_CPUS_PER_TASK:-2}
dir="$out/shard-$i"
if [ -f "$dir/grid.json" ]; then
    exec "$bin" --resume "$dir" --threads "$threads"
fi
exec "$bin" "$@" --shard "$i/$n" --out "$dir" --threads "$threads"
