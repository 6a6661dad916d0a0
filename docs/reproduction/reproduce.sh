#!/usr/bin/env bash
# Re-makes the numbers and plots of docs/paper-reproduction.md from the program itself:
# `decotune simulate` on the built-in paper-flight at its nominal values (paper-flight-nominal.yaml:
# the paper's experiment, not each seed's draw of its uncertain numbers) and on paper-uncertainty
# over seeds 1-5, at 120 s and 1000 s, plus the variants the report discusses. Prints Markdown tables on
# stdout and writes the plots into docs/img/. Needs a build (scripts/build.sh) and python3.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=build/bin/decotune
variants=docs/reproduction
seeds="1 2 3 4 5"

run() {  # preset scenario duration seed; an empty scenario runs the preset's own
  "$bin" simulate --preset "$1" ${2:+--scenario "$2"} --duration "$3" --seed "$4" --json
}

table() {  # title preset scenario duration
  echo
  echo "#### $1"
  echo
  for seed in $seeds; do run "$2" "$3" "$4" "$seed"; done | python3 "$variants/table.py"
}

table "paper-flight, 120 s" paper "$variants/paper-flight-nominal.yaml" 120
table "paper-flight, 1000 s" paper "$variants/paper-flight-nominal.yaml" 1000
table "paper-uncertainty, 120 s" paper paper-uncertainty 120
table "paper-uncertainty, 120 s, noise-free radar" "$variants/quiet-radar.yaml" "" 120
table "paper-flight, 1000 s, radar bias 0.005 m/s" "$variants/radar-bias.yaml" "" 1000

# Plots: one flight of each scenario, seed 1, written by `simulate --out`.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" simulate --preset paper --scenario "$variants/paper-flight-nominal.yaml" --duration 1000 --seed 1 \
  --out "$tmp/flight" >/dev/null
"$bin" simulate --preset paper --scenario paper-uncertainty --seed 1 --out "$tmp/uncertainty" >/dev/null
mkdir -p docs/img
cp "$tmp/flight/position_error.svg" docs/img/paper-flight-position-error.svg
cp "$tmp/uncertainty/uncertainty_x.svg" docs/img/paper-uncertainty-delta-x.svg
