#!/usr/bin/env bash
# Secure starts in a row: the sim pipeline (deploy/sim-fast.yaml, the
# planner exploring from its start) with DDS Security, started N times
# afresh. A start delivers when the actuator has applied a moving command
# and the planner has learned a transition (every robot link carried data:
# frames, percepts, commands, actuator states), as an `engram-console watch`
# begun before the robot sees it (else, at 30 s, `engram-console status`). Fast DDS
# 2.9.1 leaves about one secure start in ten with a link matched but silent;
# the components heal them (engram/runtime/link_health.hpp). For each start
# it prints the seconds until the pipeline delivered and the heals the
# launch log shows; the last line is one JSON object: starts, delivered,
# delivered_within_10s (of those the watch timed), needed_healing,
# heal_restarts, watch_silent (the watch's own link heard nothing while the
# robot delivered), seconds {p50, max}.
# Usage: tests/bench/secure_starts.sh [--starts N] [--build DIR] [--load none|cpu2]
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
N=20 BUILD=$ROOT/build LOAD=none
while [ $# -gt 0 ]; do
  case "$1" in
    --starts) N=$2; shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    --load) LOAD=$2; shift 2 ;;
    *) echo "usage: $0 [--starts N] [--build DIR] [--load none|cpu2]" >&2; exit 2 ;;
  esac
done
B=$BUILD/bin
for b in engram-launch engram-console; do [ -x "$B/$b" ] || { echo "secure_starts: $B/$b is missing (build first)" >&2; exit 1; }; done
command -v openssl > /dev/null || { echo "secure_starts: openssl is missing" >&2; exit 1; }
[ "$LOAD" = none ] || [ "$LOAD" = cpu2 ] || { echo "secure_starts: --load is none or cpu2" >&2; exit 2; }
[ "$LOAD" = cpu2 ] && ! command -v stress-ng > /dev/null && { echo "secure_starts: --load cpu2 needs stress-ng (ENGRAM_BENCH_TOOLS=1 deploy/setup.sh)" >&2; exit 1; }
W=$(mktemp -d /tmp/engram-secure-starts.XXXXXX)
export ENGRAM_DOMAIN=${ENGRAM_DOMAIN:-$(( 160 + $$ % 9 ))} ENGRAM_STATE_DIR=$W/state ENGRAM_SECURITY_DIR=$W/certs
mkdir -p "$ENGRAM_STATE_DIR"
LAUNCH="" STRESS="" WATCH=""
cleanup() {
  [ -n "$WATCH" ] && kill "$WATCH" 2> /dev/null
  [ -n "$LAUNCH" ] && kill -TERM "$LAUNCH" 2> /dev/null && wait "$LAUNCH" 2> /dev/null
  [ -n "$STRESS" ] && kill "$STRESS" 2> /dev/null
  rm -rf "$W"
}
trap cleanup EXIT
"$ROOT/deploy/make-certs.sh" "$W/certs" > /dev/null || { echo "secure_starts: make-certs.sh failed" >&2; exit 1; }
[ "$LOAD" = cpu2 ] && { stress-ng --cpu 2 --quiet > /dev/null 2>&1 & STRESS=$!; }
now() { date +%s.%N; }
: > "$W/times.txt"
delivered=0 within=0 healed=0 restarts=0 watch_silent=0
for i in $(seq 1 "$N"); do
  fastdds shm clean > /dev/null 2>&1
  rm -f "$ENGRAM_STATE_DIR"/*
  # One watch for the whole start (stamped as its lines arrive), begun
  # before the robot; the planner starts exploring by itself.
  "$B/engram-console" watch --json --seconds 40 2> /dev/null | while IFS= read -r l; do echo "$(now) $l"; done > "$W/watch.txt" &
  WATCH=$!
  sleep 0.5
  t0=$(now)
  "$B/engram-launch" "$ROOT/deploy/sim-fast.yaml" --set planner:planner.mode=explore > "$W/launch.log" 2>&1 &
  LAUNCH=$!
  t="" how=""
  while awk -v a="$t0" -v b="$(now)" 'BEGIN { exit !(b - a < 30) }'; do
    # Delivered: a moving command applied by the actuator, and a planner that learned.
    ta=$(grep -m1 '"event": "applied"' "$W/watch.txt" | grep -v '"action": "stop"' | awk '{print $1}')
    tl=$(grep '"component": "planner"' "$W/watch.txt" | grep -E '[1-9][0-9]* learned' | head -1 | awk '{print $1}')
    if [ -n "$ta" ] && [ -n "$tl" ]; then
      t=$(awk -v a="$t0" -v x="$ta" -v y="$tl" 'BEGIN { m = x > y ? x : y; printf "%.1f", m - a }'); how=watch; break
    fi
    sleep 0.2
  done
  if [ -z "$t" ] && "$B/engram-console" status --timeout 3 > "$W/status.txt" 2>&1; then
    # The watch's own link may be what stayed silent: ask the robot.
    applied=$(grep -oE "[0-9]+ commands applied" "$W/status.txt" | awk '{print $1}')
    learned=$(grep -oE "[0-9]+ learned" "$W/status.txt" | head -1 | awk '{print $1}')
    [ "${applied:-0}" -gt 0 ] && [ "${learned:-0}" -gt 0 ] && { t=late; how="status: the robot delivered, the watch heard nothing"; }
  fi
  kill "$WATCH" 2> /dev/null; pkill -f "engram-console watch" 2> /dev/null; WATCH=""
  heals=$(grep -c "recreating the reader" "$W/launch.log") restarted=$(grep -c "exited with code 4" "$W/launch.log")
  [ "$heals" -gt 0 ] && healed=$((healed + 1))
  restarts=$((restarts + restarted))
  if [ "$t" = late ]; then
    delivered=$((delivered + 1)) watch_silent=$((watch_silent + 1))  # when, the watch cannot say
  elif [ -n "$t" ]; then
    delivered=$((delivered + 1)); echo "$t" >> "$W/times.txt"
    awk -v t="$t" 'BEGIN { exit !(t <= 10) }' && within=$((within + 1))
  fi
  echo "start $i: $([ -n "$t" ] && echo "delivered ($how, $t s)" || echo "NOT delivered within 30 s"), $heals reader(s) recreated, $restarted restart(s)"
  grep -h "link \|exited with code 4" "$W/launch.log" | sed 's/^/   /' | head -6
  kill -TERM "$LAUNCH" 2> /dev/null; wait "$LAUNCH" 2> /dev/null; LAUNCH=""
done
P50=$(sort -n "$W/times.txt" | awk '{v[NR]=$1} END { if (NR == 0) print "null"; else print v[int((NR + 1) / 2)] }')
MAX=$(sort -n "$W/times.txt" | tail -1); MAX=${MAX:-null}
echo "{\"starts\": $N, \"load\": \"$LOAD\", \"delivered\": $delivered, \"delivered_within_10s\": $within, \"needed_healing\": $healed, \"watch_silent\": $watch_silent, \"heal_restarts\": $restarts, \"seconds\": {\"p50\": $P50, \"max\": $MAX}}"
