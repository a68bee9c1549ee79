#!/usr/bin/env bash
# Runs every libFuzzer target of a fuzz build for a set time each.
#   tests/fuzz/run-fuzzers.sh BUILD_DIR SECONDS [REPORT]
# Seeds: tests/fuzz/corpus/<name>/ (read only); the growing corpus lives in
# BUILD_DIR/corpus/<name>/, crash/leak/timeout inputs in BUILD_DIR/findings/.
# Prints one line per target (executions, exec/s, corpus size) and appends
# them to REPORT if given; exits 1 if any target found something.
set -uo pipefail
cd "$(dirname "$0")/../.."
build=${1:?build dir}
seconds=${2:?seconds per target}
report=${3:-}
shopt -s nullglob
targets=("$build"/fuzz_*)
if [ ${#targets[@]} -eq 0 ]; then echo "run-fuzzers: no fuzz_* targets in $build" >&2; exit 1; fi
mkdir -p "$build/findings"
status=0
for t in "${targets[@]}"; do
  name=${t##*/fuzz_}
  seeds=tests/fuzz/corpus/$name
  work=$build/corpus/$name
  mkdir -p "$work"
  log=$build/findings/$name.log
  # -timeout: one input taking more than 10 s is a hang; -rss_limit_mb: a memory blow-up is a finding.
  "$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$build/findings/$name-" "$work" "$seeds" >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  corpus=$(ls "$work" | wc -l)
  if [ $rc -ne 0 ]; then
    status=1
    line="fuzz_$name: FINDING (exit $rc) after ${execs:-?} executions, see $log"
    grep -m3 -E "ERROR|finding|Sanitizer|uncaught|terminate" "$log" >&2
  else
    line="fuzz_$name: ${execs:-?} executions in ${seconds} s (${rate:-?} exec/s), corpus $corpus, no finding"
  fi
  echo "$line"
  [ -n "$report" ] && echo "$line" >>"$report"
done
exit $status
