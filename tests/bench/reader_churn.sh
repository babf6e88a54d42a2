#!/usr/bin/env bash
# Readers joining and leaving a running pipeline, with both cores loaded:
# the four robot components on the sim camera (deploy/sim-fast.yaml,
# exploring, normal scheduler), and every ROUND an engram-record that
# subscribes to every topic for 2 s (with --kill, every third one is killed
# with SIGKILL instead of stopping). After each round the planner's count of
# learned transitions must have grown: a round where it did not is a stall
# (the pipeline stopped carrying frames or percepts). Prints one line per
# round and a summary; exits 1 if any round stalled.
#
# With Fast DDS's automatic data sharing (before f28d031 turned it off in
# rt::writer_qos/reader_qos and engram-record), `--kill` runs of 30 rounds
# under stress-ng stalled for good in 2 of 2 (from round 16 and 17), and
# unloaded runs of 6-40 rounds in 6 of 8: the clustering no longer received
# camera/frame. That is what record_mcap saw in CI (memory/percept: 8, then
# 0 messages). With it off: 0 stalls in 2 loaded runs and 4 unloaded ones.
# Usage: tests/bench/reader_churn.sh [--rounds N] [--load none|cpu2] [--kill] [--build DIR]
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
ROUNDS=40; LOAD=cpu2; KILL=false; BUILD=$ROOT/build
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) ROUNDS=$2; shift 2 ;;
    --load) LOAD=$2; shift 2 ;;
    --kill) KILL=true; shift ;;
    --build) BUILD=$2; shift 2 ;;
    *) echo "usage: $0 [--rounds N] [--load none|cpu2] [--kill] [--build DIR]" >&2; exit 2 ;;
  esac
done
case "$LOAD" in none|cpu2) ;; *) echo "reader_churn: --load takes none or cpu2" >&2; exit 2 ;; esac
[ "$LOAD" = cpu2 ] && { command -v stress-ng > /dev/null || { echo "reader_churn: stress-ng is missing (ENGRAM_BENCH_TOOLS=1 deploy/setup.sh)" >&2; exit 1; }; }
B=$BUILD/bin
T=$(mktemp -d /tmp/engram-churn.XXXXXX)
export ENGRAM_DOMAIN=$(( 140 + $$ % 9 )) ENGRAM_STATE_DIR=$T ENGRAM_FIFO=0 ENGRAM_SIM_PROFILE=ideal
export ENGRAM_WORLD=$ROOT/config/worlds/default.yaml
LAUNCH="" STRESS=""
cleanup() {
  [ -n "$LAUNCH" ] && { kill -TERM "$LAUNCH" 2> /dev/null; wait "$LAUNCH" 2> /dev/null; }
  [ -n "$STRESS" ] && kill "$STRESS" 2> /dev/null
  command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1
  rm -rf "$T"
}
trap cleanup EXIT
command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1
"$B/engram-launch" "$ROOT/deploy/sim-fast.yaml" > "$T/launch.log" 2>&1 &
LAUNCH=$!
for _ in $(seq 1 30); do "$B/engram-console" status --timeout 1 > /dev/null 2>&1 && break; done
"$B/engram-console" mode explore > /dev/null || { echo "reader_churn: the pipeline did not come up" >&2; exit 1; }
if [ "$LOAD" = cpu2 ]; then stress-ng --cpu 2 --timeout $((ROUNDS * 5 + 60))s > /dev/null 2>&1 & STRESS=$!; fi
learned() { "$B/engram-console" status --timeout 2 2> /dev/null | grep '^planner' | grep -oE '[0-9]+ learned' | grep -oE '[0-9]+'; }
sleep 2
prev=$(learned); prev=${prev:-0}; stalls=0
for i in $(seq 1 "$ROUNDS"); do
  "$B/engram-record" --out "$T/r.mcap" --seconds 2 > "$T/rec.txt" 2>&1 &
  R=$!
  sleep 1.$((RANDOM % 10))
  $KILL && [ $((i % 3)) = 0 ] && kill -KILL $R
  wait $R 2> /dev/null
  n=$(learned); n=${n:-$prev}
  if [ "$n" -le "$prev" ]; then
    stalls=$((stalls + 1))
    echo "round $i: STALL, learned $n"
    "$B/engram-console" status --timeout 2 2>&1 | head -n 5 | sed 's/^/   /'
  else
    echo "round $i: learned $n (+$((n - prev)))"
  fi
  prev=$n
done
echo "reader_churn: $ROUNDS rounds, load ${LOAD}, kill $KILL: $stalls stalled"
[ "$stalls" = 0 ]
