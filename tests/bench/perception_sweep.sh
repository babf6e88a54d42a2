#!/usr/bin/env bash
# The README's "success against perception" table: goals reached with no
# help (operator none) by the default memory (BSOC, the shipped features),
# 5000 training steps, 50 goals, as one perception setting at a time moves
# away from the realistic defaults (noise 4, drift 0.2, slip 0.05, jitter
# 0.1) while the others stay at them. Each cell is the mean over the seeds
# (range in brackets) and the mean steps / optimal of the goals reached.
#   tests/bench/perception_sweep.sh [BUILD_DIR] [SEEDS] [WORLD]
# e.g. tests/bench/perception_sweep.sh build "1 2 3 4 5 6" default
# Runs `engram-eval sweep` once per setting (two evaluations at a time).
set -euo pipefail
SRC=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$SRC/build}
SEEDS=${2:-1 2 3}
WORLD=${3:-default}
EVAL=$BUILD/bin/engram-eval
[ -x "$EVAL" ] || { echo "perception_sweep: $EVAL not found (build first)" >&2; exit 2; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
seeds=$(echo $SEEDS | tr ' ' ',')
declare -A LISTS=([noise]="0,2,4,8" [drift]="0,0.2,0.4" [slip]="0,0.05,0.1" [jitter]="0,0.1,0.2")
for axis in noise drift slip jitter; do
  "$EVAL" sweep --world "$SRC/config/worlds/$WORLD.yaml" --clusterers bsoc --nodes 1024 --train-steps 5000 \
    --operators none --set goals=50 --seeds "$seeds" --"$axis" "${LISTS[$axis]}" --csv "$OUT/$axis.csv" \
    > /dev/null 2> "$OUT/$axis.log" || { cat "$OUT/$axis.log" >&2; exit 1; }
done
echo "| setting (others at the realistic defaults) | goals reached, mean (range) | steps / optimal |"
echo "|---|---|---|"
for axis in noise drift slip jitter; do
  # CSV columns: 6 noise, 7 drift, 8 slip, 9 jitter, 12 success_rate, 14 steps_ratio_mean.
  col=$(( $(echo "noise drift slip jitter" | tr ' ' '\n' | grep -n "^$axis$" | cut -d: -f1) + 5 ))
  for v in $(echo "${LISTS[$axis]}" | tr ',' ' '); do
    awk -F, -v c="$col" -v v="$v" -v axis="$axis" 'NR > 1 && ($c + 0) == (v + 0) {
        s += $12; n++; if (n == 1 || $12 < lo) lo = $12; if (n == 1 || $12 > hi) hi = $12
        if ($14 == $14 + 0) { r += $14; nr++ } }
      END {
        if (n == 0) { printf "| %s %s | no runs | |\n", axis, v; exit }
        printf "| %s %s | %.0f%% (%.0f–%.0f) | %s |\n", axis, v, 100 * s / n, 100 * lo, 100 * hi, nr ? sprintf("%.2fx", r / nr) : "–" }' \
      "$OUT/$axis.csv"
  done
done
