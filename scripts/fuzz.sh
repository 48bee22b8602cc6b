#!/usr/bin/env bash
# Fuzzing of the scenario file format with libFuzzer (cargo fuzz): SECONDS on each of the two
# targets of fuzz/, then a summary of what libFuzzer reached.
#
#   scripts/fuzz.sh SECONDS
#
# Targets (fuzz/fuzz_targets/):
#   load  any text through scenarios::load_str: a Definition or a one-line LoadError, never a
#         panic;
#   plan  what loads, and is small (see the bounds in plan.rs), planned with planner::plan: a
#         Mission or a PlanError, never a panic, never more than 10 s (see Time limit).
# Seeds: the built-in scenario files (scenarios/data/*.toml) and fuzz/seeds/*.toml (positions,
# uniform layouts, planar and horizontal arrays, the truth, monte_carlo and planner tables), with
# the format's keys and edge values as a dictionary (fuzz/scenario.dict). What libFuzzer finds
# grows fuzz/corpus/<target>/ and is reused by the next run (FUZZ_FRESH=1 starts from the seeds
# alone). A failing input is written to fuzz/artifacts/<target>/ (crash-*, timeout-*, oom-*),
# and so is each new slowest input that took 2 s or more (slow-unit-*; the summary gives its
# wall time in the run and its CPU time run alone); libFuzzer's log of each target is
# fuzz/artifacts/<target>/fuzz.log.
#
# Time limit: libFuzzer's `-timeout=10` (FUZZ_TIMEOUT, in seconds, changes it): an input that
# runs over 10 s of wall-clock time is a failure (a hang). Both targets also abort, as a crash,
# an input that takes over 10 s of CPU time (fuzz/fuzz_targets/cpu_limit.rs), which does not
# depend on the machine's load: on a machine busy with work of a higher priority, where wall
# time runs far slower than CPU time (a `nice -n 15` run beside other builds), a larger
# FUZZ_TIMEOUT keeps the 10 s limit without reporting the wait for a core as a hang. The
# planner runs on one thread (RAYON_NUM_THREADS=1 unless set), so that a run takes one core.
#
# Builds: release with debug assertions and overflow checks, no sanitizer (the project's code is
# safe Rust, unsafe_code = deny, and AddressSanitizer would slow every input down; a panic
# aborts the process, which libFuzzer reports as a crash). The plan target
# without libFuzzer's comparison tracing and in its own target folder (fuzz/target/plan): the
# tracing of every comparison in the conic solver's loops took two thirds of a plan's time
# (wave-3: 17.4 s of CPU with it, 4.3 s without).
# Needs a nightly toolchain (`cargo +nightly`) and cargo-fuzz (`cargo install cargo-fuzz
# --locked`); neither is needed by the project's build or CI.
#
# Exit status: 0 no crash, hang or out-of-memory on either target; 1 one of them failed (the
# summary names the input); 2 bad usage or missing tools.
set -euo pipefail

usage() {
    echo "usage: scripts/fuzz.sh SECONDS   (each of the targets load and plan runs that long)" >&2
    exit 2
}
[[ $# -eq 1 && $1 =~ ^[1-9][0-9]*$ ]] || usage
seconds=$1

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$repo/fuzz"
cargo +nightly --version >/dev/null 2>&1 || { echo "fuzz.sh: no nightly toolchain (rustup toolchain install nightly)" >&2; exit 2; }
cargo +nightly fuzz --version >/dev/null 2>&1 || { echo "fuzz.sh: no cargo-fuzz (cargo install cargo-fuzz --locked)" >&2; exit 2; }

# The fuzz crate has its own target folder (fuzz/target), not the project's.
unset CARGO_TARGET_DIR
export RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-1}
timeout=${FUZZ_TIMEOUT:-10}
[[ $timeout =~ ^[1-9][0-9]*$ ]] || usage
# The cargo fuzz options of each target, the same for its build and its run.
options() {
    case $1 in
        load) echo "--sanitizer none" ;;
        plan) echo "--sanitizer none --no-trace-compares --target-dir target/plan" ;;
    esac
}

for target in load plan; do
    echo "== cargo fuzz build $(options $target) $target"
    # shellcheck disable=SC2046 # the options are words
    cargo +nightly fuzz build $(options $target) "$target"
done

# The value of libFuzzer's final statistic `stat::NAME:` in log $1.
stat() { awk -v k="stat::$2:" '$1 == k { print $2 }' "$1"; }
# The fuzz binary of target $1.
host=$(rustc +nightly -vV | sed -n 's/^host: //p')
binary() {
    case $1 in
        load) echo "target/$host/release/load" ;;
        plan) echo "target/plan/$host/release/plan" ;;
    esac
}
# CPU seconds (user + system) of target $1 on input file $2 alone: a slow input's wall time in
# the run includes the waits for a core on a busy machine.
cpu_of() {
    local TIMEFORMAT='%U %S' t
    t=$({ time "$(binary "$1")" "$2" >/dev/null 2>&1; } 2>&1) || true
    awk '{ printf "%.1f", $1 + $2 }' <<<"$t"
}

status=0
summary=()
for target in load plan; do
    corpus=corpus/$target
    artifacts=artifacts/$target
    if [[ -n ${FUZZ_FRESH:-} ]]; then rm -rf "$corpus"; fi
    mkdir -p "$corpus" "$artifacts"
    log=$artifacts/fuzz.log
    echo "== $target: $seconds s, -timeout=$timeout (corpus fuzz/$corpus: $(find "$corpus" -type f | wc -l) inputs, and the seeds)"
    rc=0
    # shellcheck disable=SC2046
    cargo +nightly fuzz run $(options $target) "$target" "$corpus" ../scenarios/data seeds -- \
        -max_total_time="$seconds" -timeout="$timeout" -report_slow_units=2 -dict=scenario.dict \
        -artifact_prefix="$artifacts/" -print_final_stats=1 >"$log" 2>&1 || rc=$?
    # Coverage from the last status line (`#N ... cov: C ft: F corp: ...`): C edges and F
    # features of the code reached.
    cov=$(awk '/^#[0-9]+.*cov: / { line = $0 } END {
        match(line, /cov: [0-9]+ ft: [0-9]+/); print substr(line, RSTART, RLENGTH) }' "$log")
    execs=$(stat "$log" number_of_executed_units)
    slowest=$(stat "$log" slowest_unit_time_sec)
    echo "${cov:-no coverage line}, corpus: $(find "$corpus" -type f | wc -l) inputs"
    echo "execs: ${execs:-?}, per second: $(stat "$log" average_exec_per_sec), new inputs: $(stat "$log" new_units_added), slowest input: ${slowest:-?} s, peak RSS: $(stat "$log" peak_rss_mb) MB"
    if ((rc != 0)); then
        status=1
        echo "FAILED (exit $rc), libFuzzer's last lines (all in fuzz/$log):"
        tail -n 25 "$log"
        failing=$(awk '/Test unit written to / && !/slow-unit-/ { f = $NF } END { print f }' "$log")
        summary+=("$target: FAILED (exit $rc) on fuzz/${failing:-? (see fuzz/$log)}; ${execs:-?} inputs, ${cov:-?}")
        if [[ $failing == */timeout-* && -f $failing ]]; then
            # Alone, the input runs under the targets' own 10 s CPU limit: under it, the run
            # waited for a core rather than hung.
            summary+=("$target: that input alone: $(cpu_of "$target" "$failing") s of CPU (over the wall-clock -timeout=$timeout; the CPU limit is 10 s)")
        fi
    else
        summary+=("$target: ok, ${execs:-?} inputs in $seconds s, ${cov:-?}, slowest input ${slowest:-?} s")
    fi
    # libFuzzer's `Slowest unit: N s:` lines, each followed by the file it wrote.
    while read -r wall f; do
        [[ -n $f && -f $f ]] || continue
        name=$(awk '/^name *= */ { sub(/^name *= */, ""); print; exit }' "$f")
        summary+=("$target: slow input: fuzz/$f (name = ${name:-?}): $wall s in the run, $(cpu_of "$target" "$f") s of CPU alone")
    done <<<"$(awk '/^Slowest unit: / { wall = $3 } /Test unit written to .*slow-unit-/ { print wall, $NF }' "$log")"
done

echo "== summary"
printf '%s\n' "${summary[@]}"
exit "$status"
