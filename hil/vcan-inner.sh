#!/bin/sh
# The vcan test session. Run by hil/run-vcan-tests.sh either as PID 1 of a
# user-mode-linux guest (MODE=uml: this script sets up the guest, loads the CAN
# modules and powers off at the end) or directly on a host kernel that has vcan
# (MODE=host). Results go to $WORK on the host file system:
#   $WORK/started      written first: the session (UML: our init) started
#   $WORK/results      one line per step: "<step> <exit code>"
#   $WORK/<step>.out   the step's output
# Settings come from the file named by LOCOMAN_VCAN_ENV (kernel command line
# variable in UML mode) or from the environment.

export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
if [ -n "${LOCOMAN_VCAN_ENV:-}" ]; then . "$LOCOMAN_VCAN_ENV"; fi

: "${MODE:?MODE not set}" "${WORK:?WORK not set}" "${BUILD:?BUILD not set}" "${REPO:?REPO not set}"
: "${IF_UP:=vcan0}" "${IF_DOWN:=vcan1}" "${IF_TOGGLE:=vcan2}"

RESULTS="$WORK/results"
# Tells the harness that the session (our init, in UML) did start.
echo "inner started $(uname -r)" > "$WORK/started"

result() { echo "$1 $2" >> "$RESULTS"; }

finish() {
  echo "session-done 0" >> "$RESULTS"
  sync
  if [ "$MODE" = uml ]; then
    poweroff -f 2>/dev/null
    echo o > /proc/sysrq-trigger 2>/dev/null
    # PID 1 must never exit (kernel panic); the host's timeout ends us.
    while :; do sleep 60; done
  fi
  exit 0
}

if [ "$MODE" = uml ]; then
  mount -t proc proc /proc
  mount -t sysfs sysfs /sys
  # The root is the host's file system: keep scratch files inside the guest,
  # unless the checkout itself lives under /tmp (a tmpfs there would hide it).
  case "$REPO/ $WORK/ $BUILD/" in
    /tmp/*|*" /tmp/"*) ;;
    *) mount -t tmpfs tmpfs /tmp 2>/dev/null || true ;;
  esac
  hostname locoman-uml 2>/dev/null
  ip link set lo up 2>/dev/null
  MODDIR="/usr/lib/uml/modules/$(uname -r)"
  echo "kernel $(uname -r), modules $MODDIR" > "$WORK/modules.out"
  rc=0
  for m in net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko; do
    if [ ! -f "$MODDIR/kernel/$m" ]; then
      echo "missing module $MODDIR/kernel/$m" >> "$WORK/modules.out"; rc=1; break
    fi
    insmod "$MODDIR/kernel/$m" >> "$WORK/modules.out" 2>&1 || { echo "insmod $m failed" >> "$WORK/modules.out"; rc=1; break; }
  done
  result modules $rc
  [ $rc = 0 ] || finish
fi

# Interfaces: one up for traffic, one left down, one the tests may toggle.
rc=0
{
  for i in "$IF_UP" "$IF_DOWN" "$IF_TOGGLE"; do
    ip link show "$i" >/dev/null 2>&1 || ip link add dev "$i" type vcan || rc=1
  done
  ip link set up "$IF_UP" && ip link set down "$IF_DOWN" && ip link set up "$IF_TOGGLE" || rc=1
  ip -details link show "$IF_UP"
} > "$WORK/interfaces.out" 2>&1
result interfaces $rc
[ $rc = 0 ] || finish

export TEST_TMPDIR="$WORK/tmp/"
mkdir -p "$TEST_TMPDIR"
cd "$REPO" || finish

# 1. The SocketCAN bus tests.
LOCOMAN_VCAN="$IF_UP" LOCOMAN_VCAN_DOWN="$IF_DOWN" LOCOMAN_VCAN_TOGGLE="$IF_TOGGLE" LOCOMAN_VCAN_REQUIRED=1 \
  timeout -k 5 120 "$BUILD/socketcan_test" --gtest_color=no > "$WORK/socketcan_test.out" 2>&1
result socketcan_test $?

# 2. canplayer replays a candump log onto the interface and candump sees the
#    same frames (ID, flags, data; timestamps differ by nature).
# Receiver entries the kernel lists on $IF_UP in all its receive lists
# (more once a new socket, e.g. candump's, has bound).
receivers() { n=$(cat /proc/net/can/rcvlist_* 2>/dev/null | grep -c "^ *$IF_UP "); echo "${n:-0}"; }

replay_check() {  # $1 = log file, $2 = step name, $3 = "fast": ignore the log's timestamps
  log="$1"; name="$2"; play_opts=""
  # Fast replay sends back to back; candump gets a 32 MB receive buffer (root: forced) to keep up.
  [ "${3:-}" = fast ] && play_opts="-t -g 0"
  src_if=$(awk '/^\(/ { print $2; exit }' "$log")
  [ -n "$src_if" ] || { echo "no frame lines in $log"; return 1; }
  seen="$WORK/$name.seen.log"
  awk '/^\(/ { print $3 }' "$log" > "$WORK/$name.expected"
  n_exp=$(wc -l < "$WORK/$name.expected")
  before=$(receivers)
  # candump ends by itself after the expected count (or 10 s of silence), so it
  # is never killed with frames still queued in its socket.
  timeout -k 2 120 candump -L -r 33554432 -n "$n_exp" -T 10000 "$IF_UP,0:0,#FFFFFFFF" > "$seen" 2>"$WORK/$name.candump.err" &
  cd_pid=$!
  # Wait (at most 10 s) until candump's socket is bound, or frames are missed.
  i=0
  while [ "$(receivers)" -le "$before" ] && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  [ $i -lt 100 ] || { echo "candump did not bind to $IF_UP within 10 s"; kill $cd_pid; return 1; }
  # shellcheck disable=SC2086
  timeout -k 2 60 canplayer $play_opts -I "$log" "$IF_UP=$src_if"
  play_rc=$?
  wait $cd_pid
  dump_rc=$?
  [ $play_rc = 0 ] || { echo "canplayer exited $play_rc"; return 1; }
  [ $dump_rc = 0 ] || echo "candump exited $dump_rc: $(cat "$WORK/$name.candump.err")"
  awk '/^\(/ { print $3 }' "$seen" > "$WORK/$name.got"
  n_got=$(wc -l < "$WORK/$name.got")
  echo "replayed $n_exp frames from $log (interface $src_if -> $IF_UP${play_opts:+, canplayer $play_opts}), candump saw $n_got"
  if ! cmp -s "$WORK/$name.expected" "$WORK/$name.got"; then
    echo "MISMATCH between the replayed log and candump's view:"
    diff "$WORK/$name.expected" "$WORK/$name.got" | head -20
    return 1
  fi
  return 0
}
replay_check "$REPO/tests/data/can/candump_vcan0.log" canplayer_fixture > "$WORK/canplayer_fixture.out" 2>&1
result canplayer_fixture $?

# 3. The two-process arm bench (sim-motor + arm), when the program has both.
LOCOMAN="$BUILD/locoman"
if [ -x "$LOCOMAN" ] && "$LOCOMAN" --help 2>/dev/null | grep -qw sim-motor && "$LOCOMAN" --help 2>/dev/null | grep -qw arm; then
  out="$WORK/arm_bench"
  mkdir -p "$out"
  before=$(receivers)
  timeout -k 5 150 "$LOCOMAN" sim-motor --can "$IF_UP" > "$WORK/sim_motor.out" 2>&1 &
  motor_pid=$!
  # Start the bench once the motor's socket is bound (at most 20 s: ODE set-up under UML).
  i=0
  while [ "$(receivers)" -le "$before" ] && [ $i -lt 200 ]; do sleep 0.1; i=$((i + 1)); done
  # Pass criteria of issue 4: zero missed replies, tracking RMS below 0.02 rad.
  # UML traps every system call (no vDSO, one virtual CPU) and cannot hold
  # 1 kHz: there the bench waits up to 20 ms for each reply, stretching slow
  # cycles instead of missing replies (docs/performance.md, arm section), and
  # a guest stall longer than that (seen: 60 ms under host load) still misses
  # one; so under UML up to 10 missed replies (0.1 % of the run) are allowed
  # and reported. On a kernel with vcan or a real bus the criterion is zero.
  if [ "$MODE" = uml ]; then
    : "${ARM_REPLY_WAIT_US:=20000}" "${ARM_FAIL_MISSED_ABOVE:=10}"
  else
    : "${ARM_REPLY_WAIT_US:=900}" "${ARM_FAIL_MISSED_ABOVE:=0}"
  fi
  echo "arm bench ($MODE): --reply-wait-us $ARM_REPLY_WAIT_US --fail-missed-above $ARM_FAIL_MISSED_ABOVE" \
    "--fail-rms-above ${ARM_FAIL_RMS_ABOVE:-0.02}" > "$WORK/arm_bench.out"
  timeout -k 5 90 "$LOCOMAN" arm --can "$IF_UP" --out "$out" --can-log --reply-wait-us "$ARM_REPLY_WAIT_US" \
    --fail-missed-above "$ARM_FAIL_MISSED_ABOVE" --fail-rms-above "${ARM_FAIL_RMS_ABOVE:-0.02}" \
    >> "$WORK/arm_bench.out" 2>&1
  arm_rc=$?
  kill -INT $motor_pid 2>/dev/null
  wait $motor_pid 2>/dev/null
  result arm_bench $arm_rc
  if [ -f "$out/can.log" ]; then
    replay_check "$out/can.log" canplayer_arm_log fast > "$WORK/canplayer_arm_log.out" 2>&1
    result canplayer_arm_log $?
  fi
  # 4. The bench on real vcan is not repeatable live (kernel timing), but its
  #    run log is: the frames that arrived each cycle are logged inputs, so the
  #    rebuilt bench controller reproduces every output bit for bit.
  if [ -f "$out/run.lmlog" ]; then
    timeout -k 5 120 "$LOCOMAN" replay "$out/run.lmlog" --verify > "$WORK/replay_arm_log.out" 2>&1
    result replay_arm_log $?
  else
    echo "no $out/run.lmlog" > "$WORK/replay_arm_log.out"
    result replay_arm_log 1
  fi
else
  echo "build/locoman does not list both sim-motor and arm: arm bench not run" > "$WORK/arm_bench.out"
  result arm_bench_skipped 0
fi

# 5. The default mission with its arm motor on the bus (`locoman sim-motor`,
#    started at the mission's arm angle): the simulated arm joint follows the
#    motor's reported state; the mission must succeed as it does in simulation.
#    $1 = step name; the motor's pid goes to $motor_pid.
start_motor() {
  before=$(receivers)
  timeout -k 5 300 "$LOCOMAN" sim-motor --can "$IF_UP" --initial-angle-rad 0 > "$WORK/$1.motor.out" 2>&1 &
  motor_pid=$!
  i=0
  while [ "$(receivers)" -le "$before" ] && [ $i -lt 200 ]; do sleep 0.1; i=$((i + 1)); done
}
if [ -x "$LOCOMAN" ] && "$LOCOMAN" run --help 2>/dev/null | grep -q "socketcan:IFACE"; then
  : "${MISSION_REPLY_WAIT_US:=${ARM_REPLY_WAIT_US:-900}}"
  start_motor mission_vcan
  timeout -k 5 200 "$LOCOMAN" run config/missions/default.yaml --arm-bus "socketcan:$IF_UP" \
    --reply-wait-us "$MISSION_REPLY_WAIT_US" --out "$WORK/mission_vcan" > "$WORK/mission_vcan.out" 2>&1
  rc=$?
  kill -INT $motor_pid 2>/dev/null
  wait $motor_pid 2>/dev/null
  result mission_vcan $rc
  # The mission on real vcan is not repeatable live, but its log is: the
  # frames that arrived each cycle are logged inputs.
  timeout -k 5 200 "$LOCOMAN" replay "$WORK/mission_vcan/run.lmlog" --verify > "$WORK/replay_mission_vcan.out" 2>&1
  result replay_mission_vcan $?

  # 6. Ctrl-C during that mission: an operator abort. The run must exit 1 with
  #    its summary marked aborted, and the last frame the motor got must be
  #    exit-motor-mode (after the zero command): the motor is left disabled.
  start_motor mission_sigint
  dump="$WORK/mission_sigint.candump.log"
  timeout -k 2 200 candump -L -r 33554432 "$IF_UP,001:7FF" > "$dump" 2>"$WORK/mission_sigint.candump.err" &
  dump_pid=$!
  sleep 1
  # run_pid is timeout's: it passes the SIGINT on and, with -k, kills the run that long after it.
  # The run's safe stop (arm disabled after abort_arm_disable_s) takes a few times longer under
  # UML than in real time: leave it 30 s.
  timeout -k 30 200 "$LOCOMAN" run config/missions/default.yaml --arm-bus "socketcan:$IF_UP" \
    --reply-wait-us "$MISSION_REPLY_WAIT_US" --out "$WORK/mission_sigint" > "$WORK/mission_sigint.out" 2>&1 &
  run_pid=$!
  sleep "${MISSION_SIGINT_AFTER_S:-8}"
  kill -INT $run_pid
  wait $run_pid
  run_rc=$?
  sleep 0.5
  kill -INT $dump_pid 2>/dev/null
  wait $dump_pid 2>/dev/null
  kill -INT $motor_pid 2>/dev/null
  wait $motor_pid 2>/dev/null
  {
    echo "run exit code $run_rc (expected 1)"
    last=$(awk '/^\(/ { f = $3 } END { print f }' "$dump")
    echo "last frame to the motor: $last (expected 001#FFFFFFFFFFFFFFFD)"
    before_last=$(awk '/^\(/ { p = q; q = $3 } END { print p }' "$dump")
    echo "frame before it: $before_last (expected the zero command 001#7FFF7FF0000007FF)"
    grep -o '"aborted": [a-z]*' "$WORK/mission_sigint/summary.json"
  } > "$WORK/mission_sigint.check" 2>&1
  cat "$WORK/mission_sigint.check" >> "$WORK/mission_sigint.out"
  rc=0
  [ "$run_rc" = 1 ] || rc=1
  [ "$last" = "001#FFFFFFFFFFFFFFFD" ] || rc=1
  [ "$before_last" = "001#7FFF7FF0000007FF" ] || rc=1
  grep -q '"aborted": true' "$WORK/mission_sigint/summary.json" 2>/dev/null || rc=1
  result mission_sigint $rc
else
  echo "build/locoman run has no --arm-bus socketcan: mission steps not run" > "$WORK/mission_vcan.out"
  result mission_vcan_skipped 0
fi

finish
