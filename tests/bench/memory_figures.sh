#!/usr/bin/env bash
# The README's "Realistic perception" table: goals reached with no help
# (operator none), 5000 training steps, 50 goals, mean over seeds.
#   tests/bench/memory_figures.sh [BUILD_DIR] [SEEDS] [WORLDS] [TABLE]
# e.g. tests/bench/memory_figures.sh build "1 2 3" "default corridors photos"
# TABLE "losses" prints the README's second table instead: what the labelled
# memory (a perfect clusterer) loses to the chain learned from its percepts
# and to the goal image (diagnose.true_chain, diagnose.true_goal). TABLE
# "held_out" prints the defaults with and without the whitening, and the
# oracle memory; with WORLDS "gallery maze" it runs the held-out worlds of
# tests/bench/worlds/ (a world not in config/worlds/ is looked up there).
# Prints one markdown row per world: realistic, realistic with the chain
# consolidated after training, no pose jitter, labelled memory (perfect
# clusterer, same features) without and with consolidation, oracle memory
# (perfect perception), ideal profile. Each cell: mean goals reached, mean steps /
# optimal over the reached goals. Runs two evaluations at a time.
set -euo pipefail
SRC=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${1:-$SRC/build}
SEEDS=${2:-1 2 3}
WORLDS=${3:-default corridors photos}
TABLE=${4:-memory}
EVAL=$BUILD/bin/engram-eval
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
declare -A SETS=(
  [realistic]=""
  [nojitter]="--set kinematics.position_jitter=0 --set kinematics.heading_jitter_deg=0"
  [labelled]="--set labelled_memory=true"
  [labcons]="--set labelled_memory=true --set consolidation.history=8192"
  [cons]="--set consolidation.history=8192"
  [oracle]="--set oracle_memory=true"
  [ideal]="--set sim.profile=ideal"
  [nowhiten]="--set memory.whiten_pairs=0"
  [labfixed]="--set labelled_memory=true --set learn_in_episodes=false"
  [truechain]="--set labelled_memory=true --set learn_in_episodes=false --set diagnose.true_chain=true"
  [truegoal]="--set labelled_memory=true --set diagnose.true_goal=true"
  [trueboth]="--set labelled_memory=true --set learn_in_episodes=false --set diagnose.true_chain=true --set diagnose.true_goal=true"
)
COLS="realistic cons nojitter labelled labcons oracle ideal"
HEADER="| world | realistic | realistic, consolidated | no jitter | labelled memory | labelled, consolidated | oracle memory | ideal |"
if [ "$TABLE" = losses ]; then
  COLS="labelled labfixed truechain truegoal trueboth oracle"
  HEADER="| world | labelled memory | labelled, not learning in episodes | that, true chain | labelled, true goal | true chain and goal | oracle memory |"
fi
if [ "$TABLE" = held_out ]; then
  COLS="realistic nowhiten oracle"
  HEADER="| world | realistic (whitened, the default) | not whitened (memory.whiten_pairs=0) | oracle memory |"
fi
world_file() { if [ -f "$SRC/config/worlds/$1.yaml" ]; then echo "$SRC/config/worlds/$1.yaml"; else echo "$SRC/tests/bench/worlds/$1.yaml"; fi; }
jobs=()
for w in $WORLDS; do
  for c in $COLS; do
    for s in $SEEDS; do
      # shellcheck disable=SC2086
      ( "$EVAL" --world "$(world_file "$w")" --goals 50 --seed "$s" --json ${SETS[$c]} 2>/dev/null | tail -1 > "$OUT/$w.$c.$s.json" ) &
      jobs+=($!)
      if [ "${#jobs[@]}" -ge 2 ]; then wait "${jobs[0]}"; jobs=("${jobs[@]:1}"); fi
    done
  done
done
wait
echo "$HEADER"
echo "$HEADER" | sed 's/[^|]\+/---/g'
for w in $WORLDS; do
  row="| $w |"
  for c in $COLS; do
    row="$row $(python3 - "$OUT" "$w" "$c" $SEEDS <<'PY'
import json, sys, statistics as st
out, w, c, seeds = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
rs, ratios = [], []
for s in seeds:
    d = json.load(open(f"{out}/{w}.{c}.{s}.json"))
    rs.append(d["success_rate"])
    if d["steps_ratio_mean"] is not None: ratios.append(d["steps_ratio_mean"])
lo, hi = min(rs), max(rs)
ratio = f", {st.mean(ratios):.2f}x" if ratios else ""
print(f"{100*st.mean(rs):.0f}% ({100*lo:.0f}–{100*hi:.0f}){ratio}", end="")
PY
) |"
  done
  echo "$row"
done
