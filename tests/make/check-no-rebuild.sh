#!/usr/bin/env bash
# Checks that a build that is up to date stays so: `make` and a build of every
# target right after `make test` compile and link nothing. (A configure that
# changes compile flags between two makes would rebuild every library and test.)
#   usage: bash tests/make/check-no-rebuild.sh [SAN=1]
set -euo pipefail
cd "$(dirname "$0")/../.."
log=$(mktemp)
trap 'rm -f "$log"' EXIT
make --no-print-directory "$@" >"$log" 2>&1
make --no-print-directory "$@" build-tests >>"$log" 2>&1
if grep -E 'Building CXX|Linking CXX|Embedding' "$log"; then
  echo "check-no-rebuild: FAILED: a make with nothing changed built the lines above"
  exit 1
fi
echo "check-no-rebuild: ok (make and make build-tests built nothing)"
