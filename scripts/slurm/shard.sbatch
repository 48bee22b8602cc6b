#!/usr/bin/env bash
# One shard of a Monte Carlo study: array task I runs every MC_SHARDS-th run from I into
# $MC_OUT/shard-I. Submitted by submit.sh, which sets the MC_* variables (see there).
#
# --resume is always given: on a first submission the folder is new and it changes nothing; when
# a shard that was killed (scancel, time limit, node failure) is submitted again, it keeps every
# run that had finished and does only the others. sim refuses to resume a folder that holds
# another study (its study.json), so a reused MC_OUT cannot mix two studies.
set -euo pipefail
i=${SLURM_ARRAY_TASK_ID:?run this as a Slurm array task (see submit.sh)}
if [[ -n ${MC_SCENARIO_FILE:-} ]]; then
    scenario=(--scenario-file "$MC_SCENARIO_FILE")
else
    scenario=(--scenario "$MC_SCENARIO")
fi
# shellcheck disable=SC2086 # MC_ARGS is a list of flags
exec "$MC_SIM" monte-carlo "${scenario[@]}" --runs "$MC_RUNS" --seed "$MC_SEED" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$i/$MC_SHARDS" --out "$MC_OUT/shard-$i" \
    --resume $MC_ARGS
