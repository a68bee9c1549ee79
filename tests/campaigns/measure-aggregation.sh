#!/bin/bash
# The campaign's aggregation of N summaries (docs/campaigns.md "Figures"): a
# campaign of N runs (a grid over a stand mission) is expanded only, every run
# folder gets a copy of one real run's summary.json (so every run is complete),
# then `locoman campaign` is timed with nothing left to run: the completeness
# check, results.csv, report.md (and the plots, unless --no-plots is given).
# Usage: tests/campaigns/measure-aggregation.sh [BINARY] [N] [--no-plots]
# A measurement, not a test: it prints the wall time and asserts nothing.
set -euo pipefail
BIN=$(realpath "${1:-build/locoman}")
N=${2:-10000}
PLOTS=${3:-}
DIR=$(mktemp -d "${TMPDIR:-/tmp}/campaign-aggregation.XXXXXX")
trap 'rm -rf "$DIR"' EXIT
cat >"$DIR/c.yaml" <<YAML
name: aggregation_${N}
mission: tests/data/campaigns/stand_short.yaml
controllers: [baseline]
set: [mission_controller.run.post_mission_hold_s=0.2]
axes:
  - name: stand_timeout_s
    path: phases.0.timeout_s
    range: [1, ${N}]
    step: 1
YAML
"$BIN" run tests/data/campaigns/stand_short.yaml --controller baseline \
  --set mission_controller.run.post_mission_hold_s=0.2 --out "$DIR/one" >/dev/null
"$BIN" campaign "$DIR/c.yaml" --out "$DIR/c" --expand-only >/dev/null
i=0
while [ $i -lt "$N" ]; do
  r=$(printf 'r%05d' $i)
  mkdir -p "$DIR/c/runs/$r"
  cp "$DIR/one/summary.json" "$DIR/c/runs/$r/summary.json"
  i=$((i + 1))
done
TIMEFORMAT="aggregation of $N complete runs ${PLOTS:-with plots}: %R s wall"
time "$BIN" campaign "$DIR/c.yaml" --out "$DIR/c" $PLOTS >/dev/null
