#!/usr/bin/env bash
# The 10-minute tables, made in parts: each new task's grid (5 variants x 5 seeds,
# 600 s a run) runs as two shards, one per core (taskset, one thread a run, so a run has a
# core to itself whatever the other core does). Each call runs at most RUNS runs per shard,
# continuing where the last call stopped; a task whose two shards are complete gets its
# table in experiments/<task>_10_minutes (experiment --merge).
#
#   experiments/ten_minutes/run.sh [RUNS]     RUNS per shard this call (default 1)
#
# BETR_SHARDS ("0 1"): the shards this call runs (one core busy elsewhere: "1" alone).
# For a try-out: BETR_RUN_SECONDS (600), BETR_TABLES (experiments: where the tables go and
# the shards under ten_minutes/), BETR_CORES ("0 1": the cores of shards 0 and 1).
set -euo pipefail
cd "$(dirname "$0")/../.."
runs=${1:-1}
seconds=${BETR_RUN_SECONDS:-600}
tables=${BETR_TABLES:-experiments}
here=$tables/ten_minutes
read -r -a cores <<< "${BETR_CORES:-0 1}"
read -r -a shards <<< "${BETR_SHARDS:-0 1}"
tasks=(two_settings tower robust_cubes lidded_bin)
cargo build --release --example experiment
# A copy, so that a build while the runs go on does not replace the binary under them.
mkdir -p target/ten_minutes
# Another call's runs may be using it: copied only when the build differs.
bin=target/ten_minutes/experiment
cmp -s target/release/examples/experiment "$bin" || cp target/release/examples/experiment "$bin"
cells=25 # 5 variants x 5 seeds

# The language model's part of lidded_bin is its recorded exchange (docs/figures.md, "Harder tasks").
model() { [ "$1" = lidded_bin ] && echo --llm-recording tests/data/lidded_bin.exchange.jsonl || true; }
done_rows() { [ -f "$1/runs.csv" ] && echo $(($(wc -l < "$1/runs.csv") - 1)) || echo 0; }

shard() { # shard I: RUNS runs on core I, task after task
    local i=$1 left=$runs size=$(((cells - $1 + 1) / 2))
    for t in "${tasks[@]}"; do
        local dir=$here/$t/shard$i done
        done=$(done_rows "$dir")
        [ "$done" -ge "$size" ] && continue
        [ "$left" -le 0 ] && break
        local take=$((size - done < left ? size - done : left))
        # shellcheck disable=SC2046
        if [ -f "$dir/grid.json" ]; then
            taskset -c "${cores[$i]}" "$bin" --resume "$dir" --threads 1 --max-runs "$take" $(model "$t")
        else
            taskset -c "${cores[$i]}" "$bin" --tasks "$t" --variants FULL,NO_BO,NO_GP,NO_LLM,NO_PLANNER \
                --seeds 5 --seconds "$seconds" --threads 1 --shard "$i/2" --max-runs "$take" \
                $(model "$t") --out "$dir"
        fi > /dev/null
        left=$((left - take))
    done
}

mkdir -p "$here"
pids=()
for i in "${shards[@]}"; do
    shard "$i" 2>> "$here/shard$i.log" &
    pids+=($!)
done
for p in "${pids[@]}"; do wait "$p"; done
for t in "${tasks[@]}"; do
    a=$here/$t/shard0 b=$here/$t/shard1
    if [ "$(done_rows "$a")" -ge 13 ] && [ "$(done_rows "$b")" -ge 12 ]; then
        "$bin" --merge "$a" "$b" --out "$tables/${t}_10_minutes" > /dev/null
        echo "$t: table in $tables/${t}_10_minutes/table.md"
    else
        echo "$t: $(done_rows "$a") of 13 and $(done_rows "$b") of 12 runs"
    fi
done
