#!/usr/bin/env bash
# Times the README's two commands as on a fresh machine of the project's kind:
# a Debian bookworm made with debootstrap in a folder, holding only what a new
# machine has before the project installs anything (g++, cmake, make, git,
# GoogleTest/GoogleMock, Google Benchmark, python3), a fresh clone of a
# commit, no compiler cache. Then `make run` (which installs the run's
# packages with apt-get inside the folder), then `make test`, each timed
# (wall, and user+sys CPU of everything it ran). Figures: docs/performance.md.
#
#   usage (root): bash tests/make/fresh-machine-timing.sh ROOT [REPO [COMMIT]] [-- STEP...]
#     ROOT    folder for the new system (made if missing; reused if it holds one)
#     REPO    repository to clone (default: this one), COMMIT (default: its HEAD)
#     STEP    what to time, in order (default: run noop touch test): run, test,
#             noop (`make` with nothing changed), touch (`make` after one
#             changed .cpp in src/runtime/), ci (`.ci/run` in a second fresh
#             clone; time it in a ROOT of its own: run/test install packages),
#             rerun (`make run` again in the step run's clone)
#   Environment: MIRROR (default http://deb.debian.org/debian).
#
# What a chroot cannot give: a kernel of its own. The vcan tests boot
# user-mode Linux, which needs /dev/shm with exec and ptrace; they run if the
# host allows it and are reported by `make test` as they went. The machine's
# load from other processes is printed before each step (uptime): wall times
# on a shared host are not an idle machine's; CPU times are comparable.
set -euo pipefail
root=${1:?usage: fresh-machine-timing.sh ROOT [REPO [COMMIT]] [-- STEP...]}
shift
here=$(cd "$(dirname "$0")/../.." && pwd)
repo=$here; commit=""
if [ $# -gt 0 ] && [ "$1" != "--" ]; then repo=$1; shift; fi
if [ $# -gt 0 ] && [ "$1" != "--" ]; then commit=$1; shift; fi
[ "${1:-}" = "--" ] && shift
steps=("$@"); [ ${#steps[@]} -gt 0 ] || steps=(run noop touch test)
mirror=${MIRROR:-http://deb.debian.org/debian}
[ -n "$commit" ] || commit=$(git -C "$repo" rev-parse HEAD)
[ "$(id -u)" = 0 ] || { echo "fresh-machine-timing: needs root (debootstrap, chroot, mount)"; exit 2; }

# What a new machine of this kind has (/work/.library/env/machines/cpp.md,
# "On a new machine"), as far as the project's commands can see it.
preinstalled=g++,cmake,make,git,libgtest-dev,libgmock-dev,libbenchmark-dev,python3,ca-certificates,procps

if [ ! -x "$root/usr/bin/g++" ]; then
  command -v debootstrap >/dev/null || apt-get install -y -qq debootstrap >/dev/null
  echo "== debootstrap bookworm into $root ($(date -u +%T))"
  debootstrap --variant=minbase --include="$preinstalled" bookworm "$root" "$mirror" >"$root.debootstrap.log" 2>&1 \
    || { tail -20 "$root.debootstrap.log"; exit 1; }
fi
# The same package lists a new machine has (bookworm, updates, security).
cat >"$root/etc/apt/sources.list" <<EOF
deb $mirror bookworm main
deb $mirror bookworm-updates main
deb ${mirror%/debian}/debian-security bookworm-security main
EOF
cp /etc/resolv.conf "$root/etc/resolv.conf"
# The certificate authorities a machine of this kind adds for its network (an
# egress proxy signs TLS with its own CA): without them npm (the MCAP test's
# reader) is refused with SELF_SIGNED_CERT_IN_CHAIN inside the folder.
if [ -n "$(ls /usr/local/share/ca-certificates 2>/dev/null)" ]; then
  mkdir -p "$root/usr/local/share/ca-certificates"
  cp /usr/local/share/ca-certificates/* "$root/usr/local/share/ca-certificates/"
  chroot "$root" update-ca-certificates >/dev/null 2>&1 || true
fi

mounted=()
mountin() { # mountin WHAT WHERE [OPTIONS...]
  local what=$1 where=$root$2; shift 2
  mkdir -p "$where"
  mountpoint -q "$where" || { mount "$@" "$what" "$where"; mounted=("$where" "${mounted[@]}"); }
}
cleanup() { for m in "${mounted[@]}"; do umount -l "$m" 2>/dev/null || true; done; }
trap cleanup EXIT
mountin proc /proc -t proc
mountin /sys /sys --rbind
mountin /dev /dev --rbind
mountin tmpfs /dev/shm -t tmpfs -o exec,mode=1777
mountin tmpfs /tmp -t tmpfs -o exec,mode=1777

inside() { chroot "$root" /usr/bin/env -i HOME=/root PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
  LANG=C.UTF-8 CCACHE_DISABLE=1 CCACHE_DIR=/nonexistent \
  ${NODE_EXTRA_CA_CERTS:+NODE_EXTRA_CA_CERTS=$NODE_EXTRA_CA_CERTS} ${SSL_CERT_FILE:+SSL_CERT_FILE=$SSL_CERT_FILE} \
  /bin/bash -c "$1"; }  # the machine's CA variables (its egress proxy's CA, above) and nothing else

# A fresh clone for each step that needs one: from the host repository
# through a bundle (the chroot cannot see the host's folders).
clone() { # clone NAME
  git -C "$repo" bundle create "$root/root/locoman.bundle" "$commit" HEAD >/dev/null 2>&1 \
    || git -C "$repo" bundle create "$root/root/locoman.bundle" HEAD >/dev/null
  rm -rf "$root/root/$1"
  inside "git clone -q /root/locoman.bundle /root/$1 && cd /root/$1 && git -c advice.detachedHead=false checkout -q $commit"
}

timed() { # timed LABEL DIR COMMAND
  local label=$1 dir=$2 cmd=$3 rc=0
  echo "== $label: $cmd in $dir ($(date -u +%FT%TZ); load:$(uptime | sed 's/.*load average://'))"
  # bash's time gives wall and the CPU of every child (the compilers, apt-get, the tests).
  # (the command's own output is redirected inside the timed subshell: a redirection on the timed
  # command itself would take time's report with it).
  inside "cd $dir && TIMEFORMAT='%R %U %S' && { time ( { $cmd ; } >/root/$label.out 2>&1 ) ; } 2>/root/$label.time" || rc=$?
  read -r wall user sys < <(tail -1 "$root/root/$label.time") || true
  wall=${wall:-0}; user=${user:-0}; sys=${sys:-0}
  printf '== %s: exit %s, wall %.0f s (%d min %02d s), CPU user %.0f s + sys %.0f s; load after:%s\n' \
    "$label" "$rc" "$wall" "$(( ${wall%.*} / 60 ))" "$(( ${wall%.*} % 60 ))" "$user" "$sys" \
    "$(uptime | sed 's/.*load average://')" | tee -a "$root/root/timing.txt"
  echo "   compile lines: $(grep -c 'Building CXX' "$root/root/$label.out" || true), link lines: $(grep -c 'Linking' "$root/root/$label.out" || true)" | tee -a "$root/root/timing.txt"
  tail -3 "$root/root/$label.out"
  return 0
}

echo "== commit $commit; host $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)" | tee -a "$root/root/timing.txt"
for step in "${steps[@]}"; do
  case $step in
    run)  clone locoman; timed make-run /root/locoman "make run" ;;
    test) timed make-test /root/locoman "make test" ;;
    rerun) timed make-rerun /root/locoman "make run" ;;  # `make run` again in the same clone (no new clone)
    noop) timed make-noop /root/locoman "make" ;;
    touch) timed make-touch /root/locoman "echo '// changed' >>src/runtime/planning_pipeline.cpp && make"
           inside "cd /root/locoman && git checkout -q src/runtime/planning_pipeline.cpp && make >/dev/null" ;;
    ci)   clone locoman-ci; timed ci-run /root/locoman-ci "CI=true bash .ci/run" ;;
    *) echo "fresh-machine-timing: unknown step $step (run, test, ci)"; exit 2 ;;
  esac
done
