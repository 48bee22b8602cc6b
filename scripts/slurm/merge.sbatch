#!/usr/bin/env bash
# The last job of a Monte Carlo study: runs after every shard has ended (--dependency=afterany),
# and merges $MC_OUT/shard-0 .. shard-(MC_SHARDS-1) into $MC_OUT/merged. When a shard is missing
# or did not finish, `sim monte-carlo merge` names it, writes nothing and exits 1 (this job then
# FAILS); `submit.sh --resubmit` runs those shards again with --resume, and the merge after them.
set -euo pipefail
dirs=()
for ((i = 0; i < MC_SHARDS; i++)); do
    dirs+=("$MC_OUT/shard-$i")
done
status=0
"$MC_SIM" monte-carlo merge "${dirs[@]}" --out "$MC_OUT/merged" || status=$?
if [[ $status -eq 1 ]]; then
    echo "some shards did not finish; to run them again (same MC_* variables):" >&2
    echo "    ${MC_SUBMIT:-scripts/slurm/submit.sh} --resubmit" >&2
fi
exit "$status"
