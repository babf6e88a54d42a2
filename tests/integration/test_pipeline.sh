#!/usr/bin/env bash
# Integration test: the five processes with the fast profile, driven by
# engram-console. Checks that goals are reached over DDS, that an override
# shows up as exactly one command with source operator, that an unreachable
# goal (an image from a closed-off place) brings a help request, and that a
# planner killed with SIGKILL leaves the robot stopped by the actuator's
# watchdog and is restarted by the launcher, reloading its chain.
set -uo pipefail
BIN=${1:?usage: test_pipeline.sh BIN_DIR SOURCE_DIR}
SRC=${2:?}
# A domain no other test uses (test_dds 40-139, components 150-205).
export ENGRAM_DOMAIN=$(( 210 + $$ % 20 ))
export ENGRAM_STATE_DIR=$(mktemp -d)
export ENGRAM_WORLD=$SRC/tests/integration/worlds/closed.yaml
# HOG features are unit vectors: a view seen before (exact repeats) lies
# within about 0.1 of its node, the sealed cell's view about 0.75 from any.
export ENGRAM_GOAL_MATCH_MAX=0.4
# Exact repeats: this test checks the plumbing (goals, overrides, help,
# restarts), not perception; engram-eval measures the realistic profile.
export ENGRAM_SIM_PROFILE=ideal
LOG=$ENGRAM_STATE_DIR/launch.log
FAILS=0; PASSES=0
pass() { echo "PASS: $*"; PASSES=$((PASSES+1)); }
fail() { echo "FAIL: $*"; FAILS=$((FAILS+1)); }
con() { "$BIN/engram-console" "$@"; }
cleanup() {
  [ -n "${LAUNCH:-}" ] && kill -TERM "$LAUNCH" 2>/dev/null && wait "$LAUNCH" 2>/dev/null
  echo "---- launch log (tail) ----"; tail -n 30 "$LOG"
  rm -rf "$ENGRAM_STATE_DIR"
}
# Shared-memory segments left by processes killed with SIGKILL (this test
# and earlier ones kill components on purpose) can make Fast DDS 2.9's SHM
# listener in a later process spin at 100% CPU (eProsima/Fast-DDS#2398); at
# SCHED_FIFO that starves the rest of the machine. Remove the dead ones
# (segments in use are kept) before starting and after stopping.
shm_clean() { command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1; true; }
shm_clean
trap 'cleanup; shm_clean' EXIT
START=$(date +%s)

"$BIN/engram-launch" "$SRC/deploy/sim-fast.yaml" > "$LOG" 2>&1 &
LAUNCH=$!
for i in $(seq 1 50); do con status --timeout 1 > /dev/null 2>&1 && break; sleep 0.2; done
con status --timeout 2 && pass "all components report health" || fail "a component is missing"

# Train: explore the small room.
con mode explore > /dev/null || fail "mode explore"
sleep 15

# A goal the robot has seen: reached over DDS.
"$BIN/engram-eval" view --set sim.profile=ideal --world "$ENGRAM_WORLD" --pose 3,2,4 --out "$ENGRAM_STATE_DIR/goal.png"
con mode seek > /dev/null || fail "mode seek"
con watch --json --seconds 20 > "$ENGRAM_STATE_DIR/watch1.json" &
W=$!
sleep 0.5
con goal --image "$ENGRAM_STATE_DIR/goal.png" | tee -a "$ENGRAM_STATE_DIR/goals_sent.txt" || fail "goal --image"
# As a person would: if the robot asks for help, show the goal again (a fresh
# step budget), at most three times.
ASKED=0
for i in $(seq 1 100); do
  grep -q '"goal_reached"' "$ENGRAM_STATE_DIR/watch1.json" && break
  H=$(grep -c '"event": "help"' "$ENGRAM_STATE_DIR/watch1.json")
  if [ "$H" -gt "$ASKED" ] && [ "$ASKED" -lt 3 ]; then
    ASKED=$H
    con goal --image "$ENGRAM_STATE_DIR/goal.png" >> "$ENGRAM_STATE_DIR/goals_sent.txt"
  fi
  sleep 0.2
done
kill $W 2>/dev/null; wait $W 2>/dev/null
grep -q '"goal_reached"' "$ENGRAM_STATE_DIR/watch1.json" && pass "goal reached over DDS" ||
  { fail "goal not reached"; grep -E '"event": "(help|goal|mode)' "$ENGRAM_STATE_DIR/watch1.json" | head -20
    grep -c '"event": "command"' "$ENGRAM_STATE_DIR/watch1.json"; grep -v '"health"' "$ENGRAM_STATE_DIR/watch1.json" | tail -12; }
# The goal reached names the goal it was for: one of the goals this test
# sent (a console, the web page or the demo's operator tells a late "goal
# reached" for the goal before from this one's by it).
REACHED_SEQ=$(grep '"goal_reached"' "$ENGRAM_STATE_DIR/watch1.json" | head -1 | sed -n 's/.*"goal_seq": \([0-9]*\).*/\1/p')
SENT_SEQS=$(sed -n 's/^goal set: node .*, goal \([0-9]*\)$/\1/p' "$ENGRAM_STATE_DIR/goals_sent.txt")
if [ -n "$REACHED_SEQ" ] && [ "$REACHED_SEQ" != 0 ] && printf '%s\n' $SENT_SEQS | grep -qx "$REACHED_SEQ"; then
  pass "the goal reached carries the goal_seq of a goal sent ($REACHED_SEQ)"
else
  fail "the goal reached carries goal_seq '$REACHED_SEQ', not one of the goals sent: $(echo $SENT_SEQS)"
fi

# Override: exactly one command with source operator.
con mode teleop > /dev/null || fail "mode teleop"
sleep 0.3
con watch --json --seconds 3 > "$ENGRAM_STATE_DIR/watch2.json" &
W=$!
sleep 0.8
con override spin_left > /dev/null || fail "override"
wait $W
N=$(grep -c '"source": "operator"' "$ENGRAM_STATE_DIR/watch2.json")
A=$(grep '"source": "operator"' "$ENGRAM_STATE_DIR/watch2.json" | grep -c '"action": "spin_left"')
[ "$N" = 1 ] && [ "$A" = 1 ] && pass "override = exactly one operator command" || fail "override gave $N operator commands ($A spin_left)"

# Unreachable goal: an image from inside the sealed cell.
"$BIN/engram-eval" view --set sim.profile=ideal --world "$ENGRAM_WORLD" --pose 7,2,0 --out "$ENGRAM_STATE_DIR/closed.png"
con mode seek > /dev/null || fail "mode seek (2)"
con watch --json --seconds 5 > "$ENGRAM_STATE_DIR/watch3.json" &
W=$!
sleep 0.5
con goal --image "$ENGRAM_STATE_DIR/closed.png"
wait $W
grep -q '"event": "help"' "$ENGRAM_STATE_DIR/watch3.json" && pass "help requested for an unreachable goal" || fail "no help request for an unreachable goal"

# SIGSTOP the planner: its commands stop, so the actuator's watchdog stops
# the robot (a killed planner is restarted within the watchdog's 0.5 s on a
# fast machine, so freezing it is what shows the watchdog).
con mode explore > /dev/null || fail "mode explore (2)"
sleep 1
PLANNER=$(grep -o 'started planner pid [0-9]*' "$LOG" | tail -1 | awk '{print $4}')
kill -STOP "$PLANNER"
sleep 1.2   # watchdog 0.5 s
con status --timeout 2 > "$ENGRAM_STATE_DIR/status.txt" 2>&1
kill -CONT "$PLANNER"
grep -qE 'stopped by watchdog| [1-9][0-9]* watchdog stops' "$ENGRAM_STATE_DIR/status.txt" && pass "actuator stopped by its watchdog" || { cat "$ENGRAM_STATE_DIR/status.txt"; fail "no watchdog stop"; }
# SIGKILL it: the launcher restarts it and it reloads its chain.
sleep 0.5
kill -KILL "$PLANNER"
for i in $(seq 1 40); do [ "$(grep -c 'started planner pid' "$LOG")" -ge 2 ] && break; sleep 0.25; done
[ "$(grep -c 'started planner pid' "$LOG")" -ge 2 ] && pass "launcher restarted the planner" || fail "planner not restarted"
for i in $(seq 1 40); do grep -q 'loaded a chain of' "$LOG" && break; sleep 0.25; done
grep -q 'loaded a chain of' "$LOG" && pass "restarted planner reloaded its chain" || fail "chain not reloaded"
# Every component reports again: under load, the restarted planner's
# discovery (and the console's own) can take several seconds.
RECOVERED=0
for i in $(seq 1 8); do
  con status --timeout 2 > "$ENGRAM_STATE_DIR/status2.txt" 2>&1 && { RECOVERED=1; break; }
done
[ $RECOVERED = 1 ] && pass "pipeline goes on after the restart" || { cat "$ENGRAM_STATE_DIR/status2.txt"; fail "pipeline did not recover within 16 s"; }

echo "took $(( $(date +%s) - START )) s"
echo "$PASSES passed, $FAILS failed"
[ "$FAILS" = 0 ]
