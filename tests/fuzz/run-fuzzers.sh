#!/usr/bin/env bash
# Runs every libFuzzer target of a fuzz build.
#   tests/fuzz/run-fuzzers.sh BUILD_DIR SECONDS [REPORT]
# Each target runs until it has executed FUZZ_RUNS inputs (environment;
# 0 or unset: no count limit) or for SECONDS, whichever comes first;
# FUZZ_JOBS targets (default 1) run at the same time, one process each.
# Seeds: tests/fuzz/corpus/<name>/ (read only); the growing corpus lives in
# FUZZ_CORPUS/<name>/ (default BUILD_DIR/corpus; two builds of the targets
# can share one), crash/leak/timeout inputs and logs in BUILD_DIR/findings/.
# A target first runs every input of its corpus, so a corpus grown by one
# build is checked by the other's sanitizers.
# Prints one line per target (executions, exec/s, corpus size, time) in
# target order and appends them to REPORT if given; exits 1 if any target
# found something.
set -uo pipefail
cd "$(dirname "$0")/../.."
build=${1:?build dir}
seconds=${2:?seconds per target}
report=${3:-}
runs=${FUZZ_RUNS:-0}
corpus_root=${FUZZ_CORPUS:-$build/corpus}
jobs=${FUZZ_JOBS:-1}
case "$runs$jobs" in *[!0-9]*) echo "run-fuzzers: FUZZ_RUNS and FUZZ_JOBS must be whole numbers" >&2; exit 2 ;; esac
[ "$jobs" -ge 1 ] || jobs=1
shopt -s nullglob
targets=("$build"/fuzz_*)
if [ ${#targets[@]} -eq 0 ]; then echo "run-fuzzers: no fuzz_* targets in $build" >&2; exit 1; fi
mkdir -p "$build/findings"

# One target; its report line goes to findings/<name>.line (the report below
# decides the exit status from those lines).
run_one() {
  local t=$1 name=${1##*/fuzz_}
  local seeds=tests/fuzz/corpus/$name work=$corpus_root/$name log=$build/findings/$name.log
  mkdir -p "$work"
  local start=$SECONDS
  # -timeout: one input taking more than 10 s is a hang; -rss_limit_mb: a memory blow-up is a finding.
  "$t" -runs="$( [ "$runs" -gt 0 ] && echo "$runs" || echo -1 )" -max_total_time="$seconds" \
       -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$build/findings/$name-" "$work" "$seeds" >"$log" 2>&1
  local rc=$? took=$((SECONDS - start))
  local execs rate corpus
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  corpus=$(ls "$work" | wc -l)
  if [ $rc -ne 0 ]; then
    echo "fuzz_$name: FINDING (exit $rc) after ${execs:-?} executions, see $log" >"$build/findings/$name.line"
    grep -m3 -E "ERROR|finding|Sanitizer|uncaught|terminate" "$log" >&2
    return
  fi
  echo "fuzz_$name: ${execs:-?} executions in ${took} s (${rate:-?} exec/s), corpus $corpus, no finding" \
    >"$build/findings/$name.line"
}

running=0
for t in "${targets[@]}"; do
  rm -f "$build/findings/${t##*/fuzz_}.line"
  if [ "$running" -ge "$jobs" ]; then
    wait -n
    running=$((running - 1))
  fi
  run_one "$t" &
  running=$((running + 1))
done
wait

status=0

for t in "${targets[@]}"; do
  name=${t##*/fuzz_}
  line=$(cat "$build/findings/$name.line" 2>/dev/null || echo "fuzz_$name: did not report (see $build/findings/$name.log)")
  case "$line" in *"no finding") ;; *) status=1 ;; esac
  echo "$line"
  [ -n "$report" ] && echo "$line" >>"$report"
done
exit $status
