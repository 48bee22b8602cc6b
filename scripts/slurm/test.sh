#!/usr/bin/env bash
# End-to-end test of scripts/slurm on a real, one-node Slurm cluster started here.
#
# It installs slurm-wlm and munge (apt) when they are absent, starts munged, slurmctld and slurmd
# in a temporary folder (own key, own ports, a slurm.conf for this machine's cores and memory),
# and runs a small study (4 shards of 5 runs) through submit.sh. One array task is cancelled
# half-way (scancel): the merge job that follows must fail naming that shard and write nothing;
# `submit.sh --resubmit` must run that shard alone, keeping its finished runs. The merged
# runs.csv, summary.json and study.json must then equal those of the same study run in one
# process. Every daemon it started, and every job process, is stopped on exit, passed or failed.
#
#   scripts/slurm/test.sh
#
# Exit status: 0 passed, 1 failed, 77 skipped (the Slurm packages cannot be reached by apt; the
# apt commands' own output is printed, and written to $SLURM_TEST_SKIP_FILE when that is set).
# It builds sim in the dev profile with `cargo test --workspace --no-run`: after CI's
# `cargo test --workspace`, a no-op.
# SLURM_TEST_REFERENCE_SEED=2 runs the one-process study with another seed, which must make the
# comparison fail (to see the failure path and its cleanup); SLURM_TEST_KEEP=1 keeps the folder.
set -euo pipefail

RUNS=20
SHARDS=4
SEED=3
KILLED=1                      # the shard cancelled half-way
REFERENCE_SEED=${SLURM_TEST_REFERENCE_SEED:-$SEED}
WAIT_LIMIT=180                # seconds, for each wait on the cluster
SKIPPED=77

t0=$SECONDS
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
log() { printf '[%3ds] %s\n' $((SECONDS - t0)) "$*"; }
indent() { sed "s/^/    $1/"; }
passed=0
pass() {
    passed=$((passed + 1))
    log "ok: $*"
}
fail() {
    log "FAILED: $*"
    exit 1
}
# skip REASON [HEADING OUTPUT]...: exit 77 with the reason and, under each heading, the output of
# the command that decided it (indented), on stdout and in $SLURM_TEST_SKIP_FILE when that is set
# (.ci/run prints it again in its summary line).
skip() {
    local reason=$1 evidence="" heading
    shift
    while (($# >= 2)); do
        heading=$1
        evidence+="  $heading"$'\n'"$(sed 's/^/    /' <<<"${2:-(no output)}")"$'\n'
        shift 2
    done
    log "skipped: $reason"
    printf '%s' "$evidence"
    if [[ -n ${SLURM_TEST_SKIP_FILE:-} ]]; then
        printf '%s\n%s' "$reason" "$evidence" >"$SLURM_TEST_SKIP_FILE"
    fi
    exit $SKIPPED
}

if [[ $EUID -ne 0 ]]; then
    if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
        exec sudo -n --preserve-env=PATH,HOME,CARGO_HOME,RUSTUP_HOME,CARGO_TARGET_DIR,SLURM_TEST_REFERENCE_SEED,SLURM_TEST_KEEP,SLURM_TEST_SKIP_FILE "$0" "$@"
    fi
    fail "needs root (it installs packages and starts slurmd), or sudo without a password"
fi

T=$(mktemp -d /tmp/slurm-test.XXXXXX)
chmod 755 "$T" # munged wants every folder above its socket open to all
conf="$T/slurm.conf"
mkdir -p "$T/log"
munged_pid="" ctld_pid="" slurmd_pid="" policy_rc=""

# Slurm commands of this cluster only: the daemons and the jobs get the marker ISAC_SLURM_TEST=<folder>, by
# which the cleanup finds what the cluster started (job steps, sim) and nothing else.
slurm() { SLURM_CONF=$conf "$@"; }
mark=(env SLURM_CONF="$conf" ISAC_SLURM_TEST="$T")
cluster_pids() {
    local f pid
    for f in /proc/[0-9]*/environ; do
        pid=${f#/proc/}
        pid=${pid%/environ}
        [[ $pid == "$$" || $pid == "$BASHPID" ]] && continue
        if grep -qsxzF "ISAC_SLURM_TEST=$T" "$f" 2>/dev/null; then
            echo "$pid"
        fi
    done
}
alive() { kill -0 "$1" 2>/dev/null; }
stop() { # stop PID..., TERM then KILL after 10 s
    local pid n
    for pid in "$@"; do kill -TERM "$pid" 2>/dev/null || true; done
    for ((n = 0; n < 100; n++)); do
        local left=0
        for pid in "$@"; do alive "$pid" && left=1; done
        ((left)) || return 0
        sleep 0.1
    done
    for pid in "$@"; do kill -KILL "$pid" 2>/dev/null || true; done
}

cleanup() {
    local rc=$? n
    set +e
    trap - EXIT INT TERM
    if [[ -n $ctld_pid ]] && alive "$ctld_pid"; then
        slurm scancel --user=root >/dev/null 2>&1
        for ((n = 0; n < 150; n++)); do
            [[ -z $(slurm squeue -h -o %i 2>/dev/null) ]] && break
            sleep 0.1
        done
    fi
    [[ -n $slurmd_pid ]] && stop "$slurmd_pid"
    [[ -n $ctld_pid ]] && stop "$ctld_pid"
    [[ -n $munged_pid ]] && stop "$munged_pid"
    local left
    left=$(cluster_pids)
    if [[ -n $left ]]; then
        # shellcheck disable=SC2086
        stop $left
        left=$(cluster_pids)
    fi
    [[ -n $policy_rc ]] && rm -f "$policy_rc"
    for n in $munged_pid $ctld_pid $slurmd_pid; do wait "$n" 2>/dev/null; done
    if [[ -n $left ]]; then
        echo "still running after the cleanup:"
        # shellcheck disable=SC2086
        ps -o pid,ppid,args -p "$(echo $left | tr ' ' ',')"
        rc=1
    fi
    if ((rc != 0 && rc != SKIPPED)); then
        for f in "$T"/log/* "$T"/study/logs/*; do
            [[ -f $f ]] || continue
            echo "---- ${f#"$T"/} (last lines)"
            tail -n 15 "$f"
        done
    fi
    if [[ -n ${SLURM_TEST_KEEP:-} ]]; then
        echo "kept $T"
    else
        rm -rf "$T"
    fi
    if ((rc == 0)); then
        log "no daemon or job left running"
        echo "slurm: $((passed + 1)) passed, 0 failed"
    elif ((rc == SKIPPED)); then
        echo "slurm: skipped"
    else
        echo "slurm: $passed passed, 1 failed"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'log "interrupted (SIGINT)"; exit 130' INT
trap 'log "interrupted (SIGTERM)"; exit 143' TERM
# shellcheck disable=SC2154 # status is set in the trap
trap 'status=$?; log "FAILED: line $LINENO: $BASH_COMMAND (exit $status)"' ERR

# ---- packages
have_slurm() { command -v slurmctld && command -v slurmd && command -v sbatch && command -v munged; } >/dev/null
if ! have_slurm; then
    log "installing slurm-wlm and munge (apt)"
    export DEBIAN_FRONTEND=noninteractive
    update_rc=0
    apt-get update -qq >"$T/log/apt.log" 2>&1 || update_rc=$?
    # apt-cache's answer is captured whole, then tested: a pipe into `grep -q` fails under
    # pipefail with 141 when grep exits first (apt-cache gets SIGPIPE), which once made this
    # check report a registry that could be reached as unreachable.
    candidate='Candidate: [^(]' # a version, not "(none)"
    for p in slurm-wlm munge; do
        policy_status=0
        policy=$(apt-cache policy "$p" 2>&1) || policy_status=$?
        if ((policy_status != 0)) || [[ ! $policy =~ $candidate ]]; then
            skip "apt has no installable package $p (the package registry cannot be reached?)" \
                "apt-cache policy $p (exit $policy_status):" "$policy" \
                "apt-get update (exit $update_rc), last lines:" "$(tail -n 5 "$T/log/apt.log")"
        fi
    done
    download_rc=0
    apt-get install -y -qq --download-only --no-install-recommends slurm-wlm munge >>"$T/log/apt.log" 2>&1 ||
        download_rc=$?
    if ((download_rc != 0)); then
        skip "apt cannot download slurm-wlm and munge" \
            "apt-get install --download-only slurm-wlm munge (exit $download_rc), last lines:" \
            "$(tail -n 5 "$T/log/apt.log")"
    fi
    # The packages must not start their own daemons (on a machine with an init system).
    if [[ ! -e /usr/sbin/policy-rc.d ]]; then
        policy_rc=/usr/sbin/policy-rc.d
        printf '#!/bin/sh\nexit 101\n' >"$policy_rc"
        chmod 755 "$policy_rc"
    fi
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >>"$T/log/apt.log" 2>&1 ||
        fail "apt-get install slurm-wlm munge (see above)"
    [[ -n $policy_rc ]] && rm -f "$policy_rc" && policy_rc=""
    have_slurm || fail "slurm-wlm installed, but slurmctld, slurmd, sbatch or munged is missing"
fi
pass "$(slurmctld -V) and $(munged --version | cut -d' ' -f1) installed"

# ---- sim, in the dev profile, exactly as `cargo test --workspace` builds it (the same build as
# `cargo build -p sim` since issue 19: .ci/run checks that the two share every dependency)
log "cargo test --workspace --no-run (the dev-profile sim binary)"
(cd "$repo" && cargo test --workspace --locked --no-run --quiet)
sim="${CARGO_TARGET_DIR:-$repo/target}/debug/sim"
[[ -x $sim ]] || fail "no sim binary at $sim"
log "built $sim"

# ---- the cluster
free_port() {
    local p
    for ((p = 20000 + RANDOM % 20000; ; p++)); do
        [[ -z $(ss -Hltn "sport = :$p or sport = :$((p + 1))") ]] && echo "$p" && return
    done
}
port=$(free_port)
host=$(hostname -s)
mkdir -p "$T/munge" "$T/run" "$T/state" "$T/spool"
chmod 700 "$T/munge"
chmod 755 "$T/run"
head -c 1024 /dev/urandom >"$T/munge/munge.key"
chmod 600 "$T/munge/munge.key"
sock="$T/run/munge.socket"
"${mark[@]}" munged -F --socket="$sock" --key-file="$T/munge/munge.key" --pid-file="$T/run/munged.pid" \
    --log-file="$T/log/munged.log" --seed-file="$T/munge/seed" >"$T/log/munged.out" 2>&1 &
munged_pid=$!
for ((n = 0; n < 100; n++)); do [[ -S $sock ]] && break; sleep 0.1; done
[[ -S $sock ]] || fail "munged did not start (log: $(tail -n 1 "$T/log/munged.log"))"
munge -n -S "$sock" | unmunge -S "$sock" >/dev/null || fail "munge credentials do not round-trip"

node=$(slurmd -C) # its first line (a pipe into head could SIGPIPE slurmd under pipefail)
node=${node%%$'\n'*}
mem=$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$node")
cpus=$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$node")
cat >"$conf" <<EOF
# A one-node cluster for scripts/slurm/test.sh, in $T.
ClusterName=isac-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/run/slurmctld.pid
SlurmdPidFile=$T/run/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=1000
ReturnToService=2
KillWait=5
MinJobAge=3600
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
"${mark[@]}" slurmctld -D -f "$conf" >"$T/log/slurmctld.out" 2>&1 &
ctld_pid=$!
"${mark[@]}" slurmd -D -f "$conf" >"$T/log/slurmd.out" 2>&1 &
slurmd_pid=$!
state=""
for ((n = 0; n < 300; n++)); do
    state=$(slurm sinfo -h -n "$host" -o %T 2>/dev/null || true)
    [[ $state == idle ]] && break
    if ! alive "$ctld_pid" || ! alive "$slurmd_pid"; then break; fi
    sleep 0.1
done
[[ $state == idle ]] || fail "the node did not come up (state '$state')"
pass "one-node cluster up in $T: node $host idle with $cpus CPUs and $mem MB, ports $port-$((port + 1))"

# ---- the study
scenario="$T/mc-slurm.toml"
cat >"$scenario" <<'EOF'
name = "mc-slurm"
description = "paper-default with four targets: a small Monte Carlo study for the Slurm test"
extends = "paper-default"
[targets]
count = 4
EOF

log "reference: the whole study in one process ($RUNS runs, --jobs $cpus)"
t=$SECONDS
TIMEFORMAT='%U %S'
{ time timeout "$WAIT_LIMIT" "$sim" monte-carlo --scenario-file "$scenario" --runs "$RUNS" \
    --seed "$REFERENCE_SEED" --jobs "$cpus" --out "$T/reference" >"$T/log/reference.out" 2>&1; } \
    2>"$T/log/reference.time" || fail "the one-process study failed: $(tail -n 3 "$T/log/reference.out")"
reference_s=$((SECONDS - t))
reference_cpu=$(awk '{ printf "%.0f", $1 + $2 }' "$T/log/reference.time")
indent "" <"$T/log/reference.out"
pass "one-process study: $RUNS runs in ${reference_s} s (${reference_cpu} s of CPU; load average $(cut -d' ' -f1 /proc/loadavg))"

study=("${mark[@]}" MC_SIM="$sim" MC_SCENARIO_FILE="$scenario"
    MC_RUNS="$RUNS" MC_SHARDS="$SHARDS" MC_SEED="$SEED" MC_CPUS=1 MC_MEM=1G MC_TIME=00:10:00
    MC_OUT="$T/study" bash "$repo/scripts/slurm/submit.sh")
# The job ids from submit.sh's last line, `submitted: array=ID merge=ID`.
submitted() { sed -n 's/^submitted: array=\([0-9]*\) merge=\([0-9]*\)$/\1 \2/p' <<<"$1"; }
# Waits until none of the jobs is queued or running.
wait_jobs() {
    local n
    for ((n = 0; n < WAIT_LIMIT * 5; n++)); do
        [[ -z $(slurm squeue -h -j "$1" -o %i 2>/dev/null) ]] && return 0
        sleep 0.2
    done
    slurm squeue
    fail "jobs $1 still queued or running after $WAIT_LIMIT s"
}
# `task state exit` of every task of job $1 (ended jobs stay known for MinJobAge).
job_states() {
    local line task st ex
    slurm scontrol -o show job "$1" | while read -r line; do
        task=$(grep -o 'ArrayTaskId=[0-9]*' <<<"$line" | cut -d= -f2)
        st=$(grep -o 'JobState=[A-Z_]*' <<<"$line" | cut -d= -f2)
        ex=$(grep -o ' ExitCode=[0-9:]*' <<<"$line" | cut -d= -f2)
        echo "${task:--} $st $ex"
    done | sort
}
rows() { if [[ -f $1 ]]; then wc -l <"$1"; else echo 0; fi; }

log "submit: $SHARDS shards of $((RUNS / SHARDS)) runs, 1 core each, and the merge"
t=$SECONDS
out=$("${study[@]}") || fail "submit.sh failed: $out"
indent "" <<<"$out"
read -r array merge <<<"$(submitted "$out")"
[[ -n $array && -n $merge ]] || fail "no job ids in submit.sh's output"

part="$T/study/shard-$KILLED/runs.csv.part"
for ((n = 0; n < WAIT_LIMIT * 20; n++)); do
    (($(rows "$part") >= 2)) && break
    [[ -f $T/study/shard-$KILLED/runs.csv ]] && fail "shard $KILLED finished before it could be cancelled"
    sleep 0.05
done
(($(rows "$part") >= 2)) || fail "shard $KILLED did not finish 2 runs in $WAIT_LIMIT s"
slurm scancel "${array}_$KILLED"
log "scancel ${array}_$KILLED with $(rows "$part") of $((RUNS / SHARDS)) runs done"
wait_jobs "$array,$merge"
first_s=$((SECONDS - t))
done_before=$(rows "$part")
states=$(job_states "$array")
indent "task " <<<"$states"
if [[ -f $T/study/shard-$KILLED/runs.csv ]] || ((done_before == 0 || done_before >= RUNS / SHARDS)); then
    fail "shard $KILLED was not stopped half-way ($done_before runs done)"
fi
grep -q "^$KILLED CANCELLED" <<<"$states" || fail "task $KILLED is not CANCELLED"
(($(grep -c ' COMPLETED 0:0$' <<<"$states") == SHARDS - 1)) || fail "the other tasks did not all complete"
pass "task $KILLED cancelled half-way ($done_before of $((RUNS / SHARDS)) runs), the other $((SHARDS - 1)) completed"

merge_log=$(cat "$T"/study/logs/merge-job"$merge".out)
indent "merge: " <<<"$merge_log"
[[ $(job_states "$merge") == "- FAILED 1:0" ]] || fail "the merge job did not fail with exit 1: $(job_states "$merge")"
grep -qF "$T/study/shard-$KILLED (shard $KILLED/$SHARDS): $done_before of $((RUNS / SHARDS)) runs" <<<"$merge_log" ||
    fail "the merge job does not name the unfinished shard"
[[ ! -e $T/study/merged ]] || fail "the merge wrote $T/study/merged from an incomplete study"
pass "the merge after them failed (exit 1), named shard $KILLED and wrote nothing"

log "submit.sh --resubmit"
t=$SECONDS
out=$("${study[@]}" --resubmit) || fail "submit.sh --resubmit failed: $out"
indent "" <<<"$out"
grep -qx "unfinished shards: $KILLED" <<<"$out" || fail "--resubmit did not pick shard $KILLED alone"
read -r array2 merge2 <<<"$(submitted "$out")"
wait_jobs "$array2,$merge2"
resubmit_s=$((SECONDS - t))
[[ $(job_states "$array2") == "$KILLED COMPLETED 0:0" ]] || fail "the resubmitted shard: $(job_states "$array2")"
[[ $(job_states "$merge2") == "- COMPLETED 0:0" ]] || fail "the second merge: $(job_states "$merge2")"
shard_log=$(cat "$T/study/logs/shard-$KILLED-job$array2.out")
indent "shard: " <<<"$shard_log"
grep -q "^per run (mean of $((RUNS / SHARDS - done_before))):" <<<"$shard_log" ||
    fail "the resumed shard did not run exactly its $((RUNS / SHARDS - done_before)) unfinished runs"
indent "merge: " <"$T/study/logs/merge-job$merge2.out"
pass "resubmitted shard $KILLED ran only its $((RUNS / SHARDS - done_before)) unfinished runs; the merge completed"

# ---- the merged study against the one-process study
cmp -s "$T/reference/runs.csv" "$T/study/merged/runs.csv" ||
    fail "merged runs.csv differs from the one-process one: $(diff "$T/reference/runs.csv" "$T/study/merged/runs.csv" | head -n 4)"
(($(rows "$T/study/merged/runs.csv") == RUNS + 1)) || fail "merged runs.csv has not $RUNS rows"
pass "merged runs.csv = one-process runs.csv ($RUNS rows, $(head -n 1 "$T/study/merged/runs.csv" | tr ',' '\n' | wc -l) columns)"
# summary.json and study.json: equal as JSON values, any wall-clock timing left out.
for f in summary.json study.json; do
    python3 - "$T/reference/$f" "$T/study/merged/$f" <<'EOF' || fail "merged $f differs from the one-process one"
import json, sys
def clean(v):
    if isinstance(v, dict):
        return {k: clean(x) for k, x in v.items() if "timing" not in k and not k.endswith("_ms")}
    if isinstance(v, list):
        return [clean(x) for x in v]
    return v
a, b = (clean(json.load(open(p))) for p in sys.argv[1:])
if a != b:
    for k in sorted(set(a) | set(b)) if isinstance(a, dict) and isinstance(b, dict) else []:
        if a.get(k) != b.get(k):
            print(f"    {k}: {a.get(k)} / {b.get(k)}")
    sys.exit(1)
EOF
done
summary=$(python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); print(s["planned_runs"], "planned runs, success rate", s["success_rate"])' "$T/study/merged/summary.json")
pass "merged summary.json and study.json = the one-process ones ($summary)"

log "figure: one process ${reference_s} s; on the cluster ${first_s} s ($SHARDS shards on $cpus cores, one cancelled) + ${resubmit_s} s (resubmission and merge); load average $(cut -d' ' -f1 /proc/loadavg)"
