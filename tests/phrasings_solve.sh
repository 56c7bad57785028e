#!/usr/bin/env bash
# `solve --goals` with each sentence of tests/data/phrasings (offline, one
# evaluation: the planned tree as it is) reaches every goal of its task. Prints the share
# per task; fails when a sentence not marked '# miss:' falls short.
# Usage: bash tests/phrasings_solve.sh target/release/examples/solve
set -euo pipefail
solve=$1
dir="$(dirname "$0")/data/phrasings"
failed=0
for file in "$dir"/*.txt; do
  task=$(basename "$file" .txt)
  want=$(grep -c '?"' "$(dirname "$0")/../bt-sim/tasks/$task.json")
  reached=0 total=0
  while IFS= read -r line; do
    [ -z "$line" ] && continue
    total=$((total + 1))
    text=${line%% # miss: *}
    got=$(env -u BETR_LLM_BASE_URL "$solve" --task "$task" --goals "$text" --evaluations 1 --json 2>/dev/null \
      | python3 -c 'import json,sys; print(json.load(sys.stdin)["benchmark"]["goals_reached"])' 2>/dev/null || echo 0)
    if [ "$got" = "$want" ]; then
      reached=$((reached + 1))
    elif [ "$text" = "$line" ]; then
      echo "$task: '$text' reaches $got of $want goals" >&2
      failed=1
    fi
  done < "$file"
  echo "$task: $reached of $total sentences reach every goal"
done
exit $failed
