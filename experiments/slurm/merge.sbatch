#!/usr/bin/env bash
#SBATCH --job-name=betr-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=betr-merge-%j.out
# The table of one run from the shard directories of grid.sbatch: `sbatch merge.sbatch OUT`
# writes OUT/merged/{runs.csv,table.md,grid.json,trees/}.
set -euo pipefail
out=$1
bin=${BETR_EXPERIMENT:-target/release/examples/experiment}
exec "$bin" --merge "$out"/shard-* --out "$out/merged"
