#!/usr/bin/env bash
# Does a tuned set hold outside its training runs? Compares it with the paper's set on seeds the
# tuner never sees (11-14): gps-large-error with the radar bias fixed at +0.005, 0 and -0.005 m/s
# (every other uncertain number drawn per seed, as in training), and the closed-loop
# paper-flight. Prints the mean position RMS of each and says whether the tuned set is no worse
# than the paper's on gps-large-error and within 5 % (or better) on the flight's position and
# tracking RMS. Exit 0 when both hold, 1 when not.
#
#   scripts/transfer-check.sh [TUNED_PRESET]     (default build/tuned-paper/tuned.yaml, as the
#                                                 README's main job writes it)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$root/build/bin/decotune"
tuned=${1:-$root/build/tuned-paper/tuned.yaml}
seeds=(11 12 13 14)
biases=(0.005 0 -0.005)

[[ -x "$bin" ]] || { echo "transfer-check: $bin not built (scripts/build.sh)" >&2; exit 2; }
[[ -r "$tuned" ]] || { echo "transfer-check: $tuned: not a readable preset" >&2; exit 2; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The shipped scenario with its radar bias fixed: the one line of velocity_sensor.bias.
source_scenario="$root/presets/scenarios/gps-large-error.yaml"
for b in "${biases[@]}"; do
  sed -E "s/^  bias: \{uniform: [^#]*/  bias: $b   /" "$source_scenario" >"$tmp/gle_$b.yaml"
  if ! grep -Eq "^  bias: $b " "$tmp/gle_$b.yaml"; then
    echo "transfer-check: $source_scenario: velocity_sensor.bias is no longer a uniform line" >&2
    exit 2
  fi
done

# metric PRESET SCENARIO SEED KEY: the value of "KEY" in simulate's JSON.
metric() {
  "$bin" simulate --preset "$1" --scenario "$2" --seed "$3" --json |
    sed -nE "s/^ *\"$4\": ([-0-9.eE+]+),?$/\1/p" | head -n 1
}
mean() { awk '{ s += $1; n += 1 } END { printf "%.6g\n", s / n }'; }

declare -A result
for preset in paper "$tuned"; do
  all=()
  for b in "${biases[@]}"; do
    values=()
    for s in "${seeds[@]}"; do values+=("$(metric "$preset" "$tmp/gle_$b.yaml" "$s" position_error_rms)"); done
    result["$preset/gle/$b"]=$(printf '%s\n' "${values[@]}" | mean)
    all+=("${values[@]}")
  done
  result["$preset/gle"]=$(printf '%s\n' "${all[@]}" | mean)
  for key in position_error_rms tracking_error_rms; do
    values=()
    for s in "${seeds[@]}"; do values+=("$(metric "$preset" paper-flight "$s" "$key")"); done
    result["$preset/flight/$key"]=$(printf '%s\n' "${values[@]}" | mean)
  done
done

printf '%-44s %10s %10s\n' "mean over seeds ${seeds[*]}" paper tuned
for b in "${biases[@]}"; do
  printf '%-44s %10s %10s\n' "gps-large-error, radar bias $b m/s: position RMS (m)" \
    "${result[paper/gle/$b]}" "${result[$tuned/gle/$b]}"
done
printf '%-44s %10s %10s\n' "gps-large-error, all three biases (m)" "${result[paper/gle]}" \
  "${result[$tuned/gle]}"
printf '%-44s %10s %10s\n' "paper-flight: position RMS (m)" \
  "${result[paper/flight/position_error_rms]}" "${result[$tuned/flight/position_error_rms]}"
printf '%-44s %10s %10s\n' "paper-flight: tracking RMS (m)" \
  "${result[paper/flight/tracking_error_rms]}" "${result[$tuned/flight/tracking_error_rms]}"

holds=$(awk -v p="${result[paper/gle]}" -v t="${result[$tuned/gle]}" \
  -v pp="${result[paper/flight/position_error_rms]}" -v tp="${result[$tuned/flight/position_error_rms]}" \
  -v pt="${result[paper/flight/tracking_error_rms]}" -v tt="${result[$tuned/flight/tracking_error_rms]}" \
  'BEGIN { print (t <= p && tp <= 1.05 * pp && tt <= 1.05 * pt) ? 1 : 0 }')
if [[ "$holds" == 1 ]]; then
  echo "holds: no worse on gps-large-error, within 5 % or better on paper-flight"
  exit 0
fi
echo "does not hold: worse on gps-large-error, or more than 5 % worse on paper-flight"
exit 1
