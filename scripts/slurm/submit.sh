#!/usr/bin/env bash
# Runs a Monte Carlo study (`sim monte-carlo`) on a Slurm cluster: one array task per shard
# (shard.sbatch), then one job that merges them once all have ended (merge.sbatch,
# --dependency=afterany).
#
#   scripts/slurm/submit.sh               submit the study
#   scripts/slurm/submit.sh --resubmit    submit again the shards that did not finish (killed,
#                                         timed out, failed), with --resume, and a new merge
#
# The study is set by the MC_* variables below: edit the defaults, or set them in the
# environment (MC_RUNS=200 MC_SHARDS=4 scripts/slurm/submit.sh). --resubmit needs the same
# values as the submission. Partition, account or QOS come from Slurm's own input variables
# (SBATCH_PARTITION, SBATCH_ACCOUNT, SBATCH_QOS). MC_OUT must be on a file system that every
# node sees; MC_SIM must be a sim binary that every node can run.
#
# Output: $MC_OUT/shard-I/ (one per task), $MC_OUT/merged/{runs.csv, summary.json, overrun.svg,
# study.json}, and the jobs' logs in $MC_OUT/logs/. The last line printed is
# `submitted: array=<job id> merge=<job id>` (array is empty when no shard needed resubmitting).
set -euo pipefail

: "${MC_SIM:=sim}"                    # the sim binary (a path, or a name on PATH)
: "${MC_SCENARIO:=paper-default}"     # a built-in scenario ...
: "${MC_SCENARIO_FILE:=}"             # ... or a scenario file (used when set)
: "${MC_RUNS:=1000}"                  # runs in the whole study
: "${MC_SHARDS:=10}"                  # array tasks; shard I does runs I, I+N, I+2N, ...
: "${MC_SEED:=1}"                     # study seed
: "${MC_ARGS:=}"                      # more flags for every shard: --compare-open-loop, ...
: "${MC_CPUS:=2}"                     # cores per task (= sim --jobs)
: "${MC_MEM:=2G}"                     # memory per task
: "${MC_TIME:=02:00:00}"              # time limit per task
: "${MC_OUT:=study}"                  # output folder
: "${MC_NAME:=mc-$(basename "$MC_OUT")}"   # job name of the tasks and the merge

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
die() {
    echo "submit.sh: $*" >&2
    exit 2
}

resubmit=false
case "${1:-}" in
    "") ;;
    --resubmit) resubmit=true ;;
    *) die "unknown argument '$1' (use no argument, or --resubmit)" ;;
esac
[[ $MC_RUNS =~ ^[1-9][0-9]*$ ]] || die "MC_RUNS=$MC_RUNS: need a whole number >= 1"
[[ $MC_SHARDS =~ ^[1-9][0-9]*$ ]] || die "MC_SHARDS=$MC_SHARDS: need a whole number >= 1"
((MC_SHARDS <= MC_RUNS)) || die "MC_SHARDS=$MC_SHARDS: need at most MC_RUNS=$MC_RUNS shards"
command -v sbatch >/dev/null || die "sbatch not found: run this on a Slurm submit host"

# The jobs run elsewhere, later: give them absolute paths.
if [[ $MC_SIM == */* ]]; then
    MC_SIM=$(realpath "$MC_SIM")
else
    MC_SIM=$(command -v "$MC_SIM") || die "MC_SIM: no '$MC_SIM' on PATH (give its path)"
fi
[[ -x $MC_SIM ]] || die "MC_SIM=$MC_SIM: not an executable"
if [[ -n $MC_SCENARIO_FILE ]]; then
    MC_SCENARIO_FILE=$(realpath "$MC_SCENARIO_FILE")
    [[ -f $MC_SCENARIO_FILE ]] || die "MC_SCENARIO_FILE=$MC_SCENARIO_FILE: no such file"
fi
MC_OUT=$(realpath -m "$MC_OUT")
MC_SUBMIT="$here/submit.sh"
export MC_SIM MC_SCENARIO MC_SCENARIO_FILE MC_RUNS MC_SHARDS MC_SEED MC_ARGS MC_OUT MC_SUBMIT
mkdir -p "$MC_OUT/logs"

# A shard is finished when its runs.csv is there and its runs.csv.part is not (sim writes the
# part file first and removes it last; `sim monte-carlo merge` checks the same, and more).
shards=()
for ((i = 0; i < MC_SHARDS; i++)); do
    d="$MC_OUT/shard-$i"
    if ! $resubmit || [[ ! -f $d/runs.csv || -f $d/runs.csv.part ]]; then
        shards+=("$i")
    fi
done

if $resubmit; then
    active=$(squeue -h -u "$(id -un)" -n "$MC_NAME" -t PENDING,RUNNING,COMPLETING,CONFIGURING,SUSPENDED -o %i)
    [[ -z $active ]] || die "jobs of $MC_NAME are still queued or running (${active//$'\n'/ }): wait for them, or scancel them"
    echo "unfinished shards: ${shards[*]:-none}"
fi

common=(--parsable --job-name="$MC_NAME" --export=ALL)
array=""
dependency=()
if ((${#shards[@]} > 0)); then
    list=$(IFS=,; echo "${shards[*]}")
    array=$(sbatch "${common[@]}" --array="$list" --cpus-per-task="$MC_CPUS" --mem="$MC_MEM" \
        --time="$MC_TIME" --output="$MC_OUT/logs/shard-%a-job%A.out" "$here/shard.sbatch")
    array=${array%%;*}
    dependency=(--dependency="afterany:$array")
    echo "shards ${list//,/, } of $MC_SHARDS: array job $array ($MC_RUNS runs in all; cores per shard: $MC_CPUS)"
fi
merge=$(sbatch "${common[@]}" "${dependency[@]}" --cpus-per-task=1 --mem=1G --time=00:30:00 \
    --output="$MC_OUT/logs/merge-job%j.out" "$here/merge.sbatch")
merge=${merge%%;*}
echo "merge: job $merge${array:+, once every shard has ended}; result in $MC_OUT/merged, logs in $MC_OUT/logs"
echo "submitted: array=$array merge=$merge"
