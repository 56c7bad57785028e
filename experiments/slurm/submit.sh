#!/usr/bin/env bash
# Runs an experiment grid on a Slurm cluster: N shards as a job array, then the merge once
# every shard has finished. From the repository's root, with the release build on a shared
# file system:
#   cargo build --release --example experiment
#   bash experiments/slurm/submit.sh OUT N [EXPERIMENT_FLAGS...]
# e.g. `bash experiments/slurm/submit.sh /shared/grid 16 --seeds 5 --seconds 600`.
# Prints the merge job's id; the table lands in OUT/merged/table.md. sbatch flags for your
# site (partition, account, time) go in SBATCH_* variables, e.g. SBATCH_PARTITION.
set -euo pipefail
out=$1
n=$2
shift 2
here=$(dirname "$0")
mkdir -p "$out"
array=$(sbatch --parsable --array="0-$((n - 1))" --chdir="$PWD" --output="$out/grid-%A_%a.out" \
    "$here/grid.sbatch" "$out" "$@")
sbatch --parsable --dependency="afterok:$array" --chdir="$PWD" --output="$out/merge-%j.out" \
    "$here/merge.sbatch" "$out"
