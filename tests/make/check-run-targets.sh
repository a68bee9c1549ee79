#!/usr/bin/env bash
# Checks that a build folder holds only what `make run` needs: the program
# build/locoman and the static libraries it links; no test program, no
# benchmark, no UML shim. Run on a folder that only `make run` has built
# (.ci/run does it on its fresh clone before `make test`).
#   usage: bash tests/make/check-run-targets.sh BUILD_DIR
set -euo pipefail
build=${1:?usage: check-run-targets.sh BUILD_DIR}
[ -x "$build/locoman" ] || { echo "check-run-targets: $build/locoman was not built"; exit 1; }
built=$(find "$build" -maxdepth 1 -type f \( -perm -u+x -o -name '*.a' -o -name '*.so' \) -printf '%f\n' | sort)
unexpected=$(echo "$built" | grep -v -x -e locoman -e 'liblocoman_[a-z]*\.a' || true)
echo "check-run-targets: make run built:" $built
if [ -n "$unexpected" ]; then
  echo "check-run-targets: FAILED: make run also built:" $unexpected
  exit 1
fi
echo "check-run-targets: ok (only locoman and its libraries)"
