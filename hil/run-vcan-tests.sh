#!/usr/bin/env bash
# Runs the SocketCAN tests, a canplayer/candump check and (when built) the
# two-process arm bench on a real kernel vcan interface.
#
#   usage: bash hil/run-vcan-tests.sh <build dir>
#
# Where the host kernel has vcan (and we are root), the session runs directly
# on it. Otherwise (this machine kind: CONFIG_CAN is not set) it boots
# Debian's user-mode-linux with the host's root file system, loads can,
# can-raw, can-dev and vcan inside, and runs the same session there
# (hil/vcan-inner.sh). Every step is bounded by `timeout`; the script exits
# non-zero when a step fails or the session did not complete.
#
# linux.uml is started with LD_PRELOAD=<build>/libuml_xstate_shim.so
# (hil/uml/xstate_shim.cpp): without it UML 6.1 panics before init on hosts
# whose XSAVE area is larger than it expects (Intel AMX). LOCOMAN_UML_XSTATE_SHIM=0
# boots without it. If UML still cannot boot for that reason (the guest never
# started the session and the console shows the panic), the script prints
# SKIPPED and exits 0, unless LOCOMAN_VCAN_REQUIRED=1 (then it exits 1).
set -u

die() { echo "run-vcan-tests: $*" >&2; exit 1; }

[ $# -eq 1 ] || die "usage: bash hil/run-vcan-tests.sh <build dir>"
REPO="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$(cd "$1" 2>/dev/null && pwd)" || die "build dir '$1' does not exist (build first: make)"
[ -x "$BUILD/socketcan_test" ] || die "$BUILD/socketcan_test not built (cmake --build $1 --target socketcan_test)"
command -v candump >/dev/null && command -v canplayer >/dev/null || die "can-utils not installed (make deps)"

WORK="$BUILD/vcan-run"
rm -rf "$WORK"
mkdir -p "$WORK" || die "cannot create $WORK"
ENV_FILE="$WORK/env.sh"
UML_TIMEOUT_S="${LOCOMAN_UML_TIMEOUT_S:-480}"

host_has_vcan() {
  [ "$(id -u)" = 0 ] || return 1
  local probe=lmvcanprobe
  modprobe vcan 2>/dev/null
  ip link add dev "$probe" type vcan 2>/dev/null || return 1
  ip link del dev "$probe" 2>/dev/null
  return 0
}

if host_has_vcan; then
  MODE=host
  # Names of our own, so nothing else on the host is touched.
  cat > "$ENV_FILE" <<EOF
MODE=host
WORK='$WORK'
BUILD='$BUILD'
REPO='$REPO'
IF_UP=lmvcan0
IF_DOWN=lmvcan1
IF_TOGGLE=lmvcan2
EOF
  echo "run-vcan-tests: host kernel has vcan; running on it"
  LOCOMAN_VCAN_ENV="$ENV_FILE" timeout -k 10 "$UML_TIMEOUT_S" sh "$REPO/hil/vcan-inner.sh" > "$WORK/session.out" 2>&1
  for i in lmvcan0 lmvcan1 lmvcan2; do ip link del dev "$i" 2>/dev/null; done
else
  MODE=uml
  UML="$(command -v linux.uml || command -v linux || true)"
  [ -n "$UML" ] || die "host kernel has no vcan and user-mode-linux is not installed (apt-get install user-mode-linux)"
  command -v insmod >/dev/null || die "kmod (insmod) not installed"
  MODDIR=""
  for d in /usr/lib/uml/modules/*/; do
    [ -f "$d/kernel/drivers/net/can/vcan.ko" ] && MODDIR="$d"
  done
  [ -n "$MODDIR" ] || die "no UML module directory with vcan.ko under /usr/lib/uml/modules/"
  cat > "$ENV_FILE" <<EOF
MODE=uml
WORK='$WORK'
BUILD='$BUILD'
REPO='$REPO'
EOF
  # ASan cannot run inside UML: its shadow memory does not fit the guest's
  # user address space ("Shadow memory range interleaves..."). Run the
  # unsanitized build's binaries instead when there is one, and say so.
  is_asan() { readelf -d "$1" 2>/dev/null | grep -q 'libasan'; }
  RUN_BUILD="$BUILD"
  if is_asan "$BUILD/socketcan_test"; then
    ALT="$REPO/build"
    if [ -x "$ALT/socketcan_test" ] && ! is_asan "$ALT/socketcan_test"; then
      echo "run-vcan-tests: NOTE $BUILD is an ASan build, which cannot run under user-mode-linux;"
      echo "run-vcan-tests: NOTE running the vcan session with the unsanitized binaries of $ALT"
      sed -i "s|^BUILD=.*|BUILD='$ALT'|" "$ENV_FILE"
      RUN_BUILD="$ALT"
    else
      echo "run-vcan-tests: SKIPPED: $BUILD is an ASan build, which cannot run under user-mode-linux"
      echo "run-vcan-tests: SKIPPED: build the unsanitized tree (make) and run make test-vcan for the vcan tests"
      exit 0
    fi
  fi
  # The guest starts with an empty environment: pass the arm bench overrides on.
  for v in ARM_REPLY_WAIT_US ARM_FAIL_MISSED_ABOVE ARM_FAIL_RMS_ABOVE; do
    eval "val=\${$v:-}"
    [ -n "$val" ] && echo "$v='$val'" >> "$ENV_FILE"
  done
  # UML 6.1 hands the host kernel a 2696-byte XSAVE buffer (AVX-512 size); a host
  # with AMX wants exactly its full size (11008) and UML panics at init with
  # "ptrace set fp regs failed, errno = 14". The shim bounces those calls.
  PRELOAD=()
  if [ "${LOCOMAN_UML_XSTATE_SHIM:-1}" != 0 ]; then
    SHIM="$RUN_BUILD/libuml_xstate_shim.so"
    [ -f "$SHIM" ] || die "$SHIM not built (cmake --build $RUN_BUILD --target uml_xstate_shim)"
    PRELOAD=(env "LD_PRELOAD=$SHIM")
  fi
  mkdir -p "$WORK/uml"
  echo "run-vcan-tests: host kernel has no vcan; booting $UML (modules found in $MODDIR${PRELOAD[*]:+; ${PRELOAD[*]:1}})"
  # The guest's 1 kHz loops suffer most from host load (other builds); as root,
  # give it a slightly higher priority (LOCOMAN_UML_NICE, default -5; 0 = off).
  NICE=()
  UML_NICE="${LOCOMAN_UML_NICE:--5}"
  if [ "$UML_NICE" != 0 ] && [ "$(id -u)" = 0 ]; then NICE=(nice -n "$UML_NICE"); fi
  timeout -k 10 "$UML_TIMEOUT_S" "${NICE[@]}" "${PRELOAD[@]}" "$UML" mem=256M rootfstype=hostfs rw uml_dir="$WORK/uml" \
    init="$REPO/hil/vcan-inner.sh" LOCOMAN_VCAN_ENV="$ENV_FILE" con=null con0=fd:0,fd:1 \
    < /dev/null > "$WORK/console.out" 2>&1
  uml_rc=$?
  [ $uml_rc = 124 ] && echo "run-vcan-tests: UML timed out after ${UML_TIMEOUT_S}s"
fi

RESULTS="$WORK/results"
show() { [ -f "$WORK/$1.out" ] && { echo "---- $1"; tail -n "${2:-40}" "$WORK/$1.out"; }; }
fail=0
if [ ! -f "$WORK/started" ] && [ "$MODE" = uml ] && grep -q 'ptrace set fp regs failed' "$WORK/console.out" &&
   grep -q 'Kernel panic' "$WORK/console.out"; then
  # The guest kernel died before running our init: the host, not the code under test.
  grep -E 'ptrace set fp regs|Kernel panic' "$WORK/console.out" | head -n 4 | sed 's/^/run-vcan-tests: guest console: /'
  panic_errno=$(sed -n 's/.*ptrace set fp regs failed, errno = \([0-9]*\).*/\1/p' "$WORK/console.out" | head -n 1)
  msg="user-mode Linux cannot boot on this host (kernel panic: ptrace set fp regs failed, errno ${panic_errno:-?}); the real-vcan tests did not run"
  echo "run-vcan-tests: ********************************************************************"
  if [ "${LOCOMAN_VCAN_REQUIRED:-0}" = 1 ]; then
    echo "run-vcan-tests: FAILED: $msg (LOCOMAN_VCAN_REQUIRED=1)"
    echo "run-vcan-tests: ********************************************************************"
    exit 1
  fi
  echo "run-vcan-tests: SKIPPED: $msg"
  echo "run-vcan-tests: (LOCOMAN_VCAN_REQUIRED=1 makes this a failure; console log: $WORK/console.out)"
  echo "run-vcan-tests: ********************************************************************"
  exit 0
fi
if [ ! -f "$RESULTS" ]; then
  if [ -f "$WORK/started" ]; then
    echo "run-vcan-tests: no results: the $MODE session started but recorded no step"
  else
    echo "run-vcan-tests: no results: the $MODE session did not start"
  fi
  [ "$MODE" = uml ] && tail -n 30 "$WORK/console.out"
  exit 1
fi
grep -q '^session-done ' "$RESULTS" || { echo "run-vcan-tests: the $MODE session did not complete"; fail=1; }
while read -r step rc; do
  [ "$step" = session-done ] && continue
  if [ "$rc" = 0 ]; then
    echo "run-vcan-tests: PASS $step"
  else
    echo "run-vcan-tests: FAIL $step (exit $rc)"
    fail=1
  fi
done < "$RESULTS"
# The tests' own summaries, and the full output of anything that failed.
[ -f "$WORK/socketcan_test.out" ] && grep -E '^\[ *(PASSED|FAILED|SKIPPED) *\]|tests? ran' "$WORK/socketcan_test.out"
for s in canplayer_fixture canplayer_arm_log; do [ -f "$WORK/$s.out" ] && grep -h '^replayed' "$WORK/$s.out"; done
[ -f "$WORK/replay_arm_log.out" ] && sed 's/^/replay --verify (vcan arm bench log): /' "$WORK/replay_arm_log.out"
[ -f "$WORK/arm_bench.out" ] && tail -n 15 "$WORK/arm_bench.out"
if [ $fail != 0 ]; then
  for s in modules interfaces socketcan_test canplayer_fixture sim_motor arm_bench canplayer_arm_log replay_arm_log; do show $s 60; done
  echo "run-vcan-tests: FAILED ($MODE; logs in $WORK)"
  exit 1
fi
echo "run-vcan-tests: all passed ($MODE; logs in $WORK)"
exit 0
