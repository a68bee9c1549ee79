#!/usr/bin/env bash
# A real single-node Slurm for the campaign engine's test (docs/campaigns.md):
# writes a minimal slurm.conf and a munge key into <build>/slurm-run, starts
# munged, slurmctld and slurmd with them (as root, on ports of their own),
# runs the 4-run test campaign with `--engine slurm` (a job array through
# sbatch --wait), checks that its results.csv is the local engine's, stops one
# with SIGINT and resumes it (the same results.csv), and stops
# the daemons it started (by their pid files). Where Slurm cannot start here
# (not root, packages missing, a daemon that does not come up) it prints
# SKIPPED and exits 0, unless LOCOMAN_SLURM_REQUIRED=1 (then it exits 1).
#
#   usage: bash tests/campaigns/run-slurm-test.sh <build dir>
set -u

REPO="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$(cd "${1:-}" 2>/dev/null && pwd)" || { echo "usage: bash tests/campaigns/run-slurm-test.sh <build dir>" >&2; exit 1; }
LOCOMAN="$BUILD/locoman"
WORK="$BUILD/slurm-run"

skip() {
  echo "run-slurm-test: SKIPPED: $*"
  [ "${LOCOMAN_SLURM_REQUIRED:-0}" = 1 ] && exit 1
  exit 0
}
fail() { echo "run-slurm-test: FAILED: $*" >&2; exit 1; }

[ -x "$LOCOMAN" ] || fail "$LOCOMAN not built"
[ "$(id -u)" = 0 ] || skip "needs root (the daemons run as root here)"
for p in munged slurmctld slurmd sbatch scancel sinfo; do
  command -v "$p" >/dev/null || skip "$p not installed (make deps: slurm-wlm, munge)"
done

stop_daemons() {
  for f in "$WORK/slurmd.pid" "$WORK/slurmctld.pid" "$WORK/munged.pid"; do
    [ -s "$f" ] || continue
    pid="$(cat "$f")"
    kill "$pid" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
    rm -f "$f"
  done
}
trap stop_daemons EXIT

rm -rf "$WORK"
mkdir -p "$WORK/state" "$WORK/spool" "$WORK/munge" || fail "cannot create $WORK"
chmod 700 "$WORK/munge"
HOST="$(hostname -s)"
CPUS="$(nproc)"
# Ports of their own, so that a Slurm already on this host is not disturbed.
PORT_CTLD=16817
PORT_D=16818

dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$WORK/munge/munge.key"
munged --force --key-file="$WORK/munge/munge.key" --socket="$WORK/munge/munge.sock" \
  --pid-file="$WORK/munged.pid" --log-file="$WORK/munged.log" --seed-file="$WORK/munge/seed" \
  || skip "munged does not start (see $WORK/munged.log)"

cat > "$WORK/slurm.conf" <<CONF
# Written by tests/campaigns/run-slurm-test.sh: one node, this host, no cgroups, no accounting.
ClusterName=locoman-test
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$PORT_CTLD
SlurmdPort=$PORT_D
AuthType=auth/munge
AuthInfo=socket=$WORK/munge/munge.sock
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
NodeName=$HOST CPUs=$CPUS State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$WORK/slurm.conf"
slurmctld -f "$SLURM_CONF" || skip "slurmctld does not start (see $WORK/slurmctld.log)"
slurmd -f "$SLURM_CONF" || skip "slurmd does not start (see $WORK/slurmd.log)"
up=0
for _ in $(seq 100); do
  if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then up=1; break; fi
  sleep 0.2
done
[ "$up" = 1 ] || skip "the node did not become idle in 20 s (sinfo: $(sinfo -h 2>&1 | head -1); see $WORK/*.log)"

cd "$REPO" || fail "no $REPO"
CAMPAIGN=tests/data/campaigns/tiny.yaml
timeout 300 "$LOCOMAN" campaign "$CAMPAIGN" --out "$WORK/slurm" --engine slurm -j 2 --chunk 2 --no-plots \
  || fail "the slurm engine's campaign failed (see $WORK/slurm/engine.log, $WORK/slurm/slurm/)"
timeout 300 "$LOCOMAN" campaign "$CAMPAIGN" --out "$WORK/local" -j 2 --no-plots >/dev/null \
  || fail "the local engine's campaign failed"
cmp "$WORK/slurm/results.csv" "$WORK/local/results.csv" || fail "results.csv differ between slurm and local"
[ "$(ls "$WORK"/slurm/slurm/task-*.out 2>/dev/null | wc -l)" = 2 ] || fail "expected 2 array tasks' outputs"
# A stop (SIGINT, as Ctrl-C) while the array runs: pending tasks cancelled, the running run
# aborted cleanly (scancel --signal=INT --full); the same command resumes. With one task at a
# time the scheduler's gap between tasks leaves runs to stop.
STOP_OUT="$WORK/stopped"
"$LOCOMAN" campaign "$CAMPAIGN" --out "$STOP_OUT" --engine slurm -j 1 --no-plots > "$WORK/stopped.log" 2>&1 &
CPID=$!
for _ in $(seq 300); do grep -qs '"success"' "$STOP_OUT/runs/r00000/summary.json" && break; sleep 0.1; done
grep -qs '"success"' "$STOP_OUT/runs/r00000/summary.json" || { kill -INT "$CPID"; fail "the first run did not end in 30 s"; }
sleep 0.5
kill -INT "$CPID"
wait "$CPID"
rc=$?
[ "$rc" = 1 ] || fail "a stopped campaign exits 1, not $rc ($(cat "$WORK/stopped.log"))"
grep -q "stopped by signal SIGINT" "$WORK/stopped.log" || fail "no stop message: $(cat "$WORK/stopped.log")"
[ -e "$STOP_OUT/results.csv" ] && fail "a stopped campaign wrote results.csv"
timeout 300 "$LOCOMAN" campaign "$CAMPAIGN" --out "$STOP_OUT" --engine slurm -j 2 --no-plots > "$WORK/resumed.log" 2>&1 \
  || fail "the resumed campaign failed: $(cat "$WORK/resumed.log")"
grep -qE "4 runs \([1-3] complete in" "$WORK/resumed.log" || fail "the resume ran every run again: $(head -1 "$WORK/resumed.log")"
cmp "$STOP_OUT/results.csv" "$WORK/local/results.csv" || fail "the resumed campaign's results.csv differs"
echo "run-slurm-test: ok (4 runs as a 2-task job array, results.csv the local engine's; stopped and resumed)"
