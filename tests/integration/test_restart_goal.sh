#!/usr/bin/env bash
# A restart loses nothing of what the operator asked (ctest label "faults"),
# on a memory of 24 nodes that fills at once and merges while the robot
# explores a room it does not know yet (the realistic simulation: no two
# views of a place are the same). Each robot component is killed in turn:
#  1. the clustering, while exploring with a goal set: it comes back from a
#     memory file older than the memory the planner followed (merges were
#     made since), and the planner's chain goes back to what it was at that
#     file (ChainRollback) instead of being forgotten; the goal is answered
#     again by the restarted clustering and stands; the mode stays explore;
#  2. the planner, in seek: it comes back in seek (the mode saved beside its
#     chain file) with the same goal (memory/goal_node is latched by the
#     clustering, which kept running), and with its learned chain;
#  3. the actuator and the camera: the mode stays seek.
# No planner ever forgets its chain. (Parts 2 and 3 on a fresh start: see there.)
set -uo pipefail
BIN=${1:?usage: test_restart_goal.sh BIN_DIR SOURCE_DIR}
SRC=${2:?}
# shellcheck source=tests/integration/faults_lib.sh
. "$SRC/tests/integration/faults_lib.sh"
# robot FIELD: mode or goal_node, from engram-console robots --json.
robot() {
  timeout 5 "$BIN/engram-console" robots --json --timeout 2 2> /dev/null | python3 -c "
import json, sys
r = json.load(sys.stdin)[0]
print({'mode': r['mode'], 'goal_node': r['goal_node']}['$1'])" 2> /dev/null
}
learned() { timeout 8 "$BIN/engram-console" status --timeout 2 2> /dev/null | grep -oE "[0-9]+ learned" | head -1 | awk '{print $1}'; }
merges_sent() { timeout 8 "$BIN/engram-console" status --timeout 2 2> /dev/null | grep -E "^clustering" | grep -oE "[0-9]+ merges sent" | awk '{print $1}'; }
started() { grep -c "started $1 pid" "$T/launch.log"; }
pid_of() { grep -o "started $1 pid [0-9]*" "$T/launch.log" | tail -1 | awk '{print $4}'; }
has_goal() { [ -n "$1" ] && [ "$1" != null ] && [ "$1" != -1 ] && [ "$1" != None ]; }
chain_base=0 learned_base=0  # the chain's size at a known `learned` count
launch ENGRAM_MEMORY_NODES=24 ENGRAM_SIM_PROFILE=realistic ENGRAM_MEMORY_SAVE_S=3
con mode explore > /dev/null || fail "mode explore"
out=$(con goal --node 3 2>&1) || fail "goal --node 3: $out"

echo "== 1. the clustering, killed with a memory that merged since its file was saved"
# A crash leaves the file of the last save (here every 3 s); whether the
# memory merged since is chance. So the test keeps a save aside as it is
# written, waits until the memory has merged since, freezes the clustering,
# puts that save back and kills it: the restart loads a memory older than
# the one the planner followed, as a crash would leave it. (The planner
# keeps its chain as it was at the last three saves memory/info announced;
# the one before the save kept aside covers it for two more saves.) Early,
# while the memory is young, it merges about once a second.
for _ in $(seq 1 60); do [ -s "$ENGRAM_STATE_DIR/clustering.mem" ] && break; sleep 0.25; done
saved_at() { stat -c "%i %Y" "$ENGRAM_STATE_DIR/clustering.mem" 2> /dev/null; }
s0=$(saved_at)
for _ in $(seq 1 200); do [ "$(saved_at)" != "$s0" ] && break; sleep 0.02; done  # the next save: keep it
cp "$ENGRAM_STATE_DIR/clustering.mem" "$T/older.mem"
m0=$(merges_sent) m1=$m0
for _ in $(seq 1 10); do
  sleep 0.5
  m1=$(merges_sent)
  [ "${m1:-0}" -gt "${m0:-0}" ] && break
done
goal0=$(robot goal_node)
echo "   merges sent: ${m0:-?} when the save was kept aside, ${m1:-?} at the kill; goal node $goal0"
CLU=$(pid_of clustering)
kill -STOP "$CLU"
cp "$T/older.mem" "$ENGRAM_STATE_DIR/clustering.mem.tmp" && mv "$ENGRAM_STATE_DIR/clustering.mem.tmp" "$ENGRAM_STATE_DIR/clustering.mem"
kill -9 "$CLU"
for _ in $(seq 1 50); do [ "$(started clustering)" -ge 2 ] && break; sleep 0.2; done
[ "$(started clustering)" -ge 2 ] && pass "engram-launch started the clustering again" || fail "the clustering was not restarted"
if [ "${m1:-0}" -gt "${m0:-0}" ]; then
  for _ in $(seq 1 40); do grep -q "the chain went back" "$T/launch.log" && break; sleep 0.25; done
  back=$(grep -h "the chain went back" "$T/launch.log" | tail -1)
  echo "   planner: ${back:-nothing said}"
  back_n=$(echo "$back" | grep -oE "\([0-9]+ transitions" | grep -oE "[0-9]+")
  [ "${back_n:-0}" -gt 0 ] && pass "the planner's chain went back to the memory file's ($back_n transitions)" ||
    fail "the planner's chain did not go back to the memory file's"
  # The chain holds back_n transitions and grows from here; `learned` counts on.
  chain_base=${back_n:-0} learned_base=$(learned)
else
  echo "   (no merge in 5 s: the file is the memory the planner followed, nothing to go back from)"
  sleep 2
fi
mode2="" goal2="" until=$(( $(date +%s) + 15 ))
while [ "$(date +%s)" -lt $until ]; do
  mode2=$(robot mode) goal2=$(robot goal_node)
  [ "$mode2" = explore ] && has_goal "$goal2" && break
  sleep 0.5
done
echo "   after: mode $mode2, goal node $goal2"
[ "$mode2" = explore ] && pass "the planner explores on after the clustering's restart" || fail "mode '$mode2' after the clustering's restart, not explore"
has_goal "$goal2" && pass "the goal stands again (node $goal2, answered by the restarted clustering)" ||
  fail "no goal after the clustering's restart (goal node '$goal2')"

# Parts 2 and 3 run on a fresh start of the pipeline (the memory and the
# chain files kept): Fast DDS 2.9's shared-memory transport can leave a
# process started after a crash matched but deaf to another restarted one
# (eProsima/Fast-DDS#2811; test_faults.sh says more). Here, 1 run in 9 had
# the planner restarted in part 2 hear nothing of the clustering restarted
# in part 1, its latched goal answer included.
forgot1=$(grep -h "forgot the chain" "$T/launch.log" | head -1)
cp "$T/launch.log" "$T/launch1.log"
stop_pipeline
shm_clean
launch ENGRAM_MEMORY_NODES=24 ENGRAM_SIM_PROFILE=realistic ENGRAM_MEMORY_SAVE_S=3
grep -h "engram-planner: loaded a chain of" "$T/launch.log" | tail -1 | sed 's/^/   fresh start: /'
con mode explore > /dev/null || fail "mode explore"

echo "== 2. the planner, killed in seek"
sleep 8
con mode seek > /dev/null || fail "mode seek"
out=$(con goal --node 3 2>&1) || fail "goal --node 3: $out"
sleep 2
goal0=$(robot goal_node) mode0=$(robot mode) learned0=$(learned)
echo "   before: mode $mode0, goal node $goal0, $learned0 learned"
[ "$mode0" = seek ] && has_goal "$goal0" || fail "the goal was not set (mode $mode0, goal $goal0)"
sleep 1  # a chain save (planner.save_period_s 0.5) after the goal
kill -9 "$(pid_of planner)"
for _ in $(seq 1 50); do [ "$(started planner)" -ge 2 ] && break; sleep 0.2; done
[ "$(started planner)" -ge 2 ] && pass "engram-launch started the planner again" || fail "the planner was not restarted"
mode1="" goal1="" until=$(( $(date +%s) + 20 ))
while [ "$(date +%s)" -lt $until ]; do
  sleep 0.5
  mode1=$(robot mode) goal1=$(robot goal_node)
  [ "$mode1" = seek ] && [ "$goal1" = "$goal0" ] && break
done
# The chain it came back with, as the restarted planner said when it loaded it.
chain1=$(grep -h "engram-planner: loaded a chain of" "$T/launch.log" | tail -1 | grep -oE "of [0-9]+ transitions" | awk '{print $2}')
echo "   after: mode $mode1, goal node $goal1, a chain of ${chain1:-no} transitions loaded"
[ "$mode1" = seek ] && pass "the restarted planner is in seek again" || fail "the restarted planner is in '$mode1', not seek"
[ "$goal1" = "$goal0" ] && pass "the restarted planner has the goal node $goal0 again" || fail "goal node $goal1 after the restart, $goal0 before"
# Saved every 0.5 s: the chain it loaded holds at least what it had learned 1 s before the kill.
want=$(( chain_base + ${learned0:-1} - ${learned_base:-0} ))
[ "${chain1:-0}" -ge "$want" ] 2> /dev/null && pass "the restarted planner kept its chain (at least $want transitions before, $chain1 loaded)" ||
  fail "the restarted planner's chain: ${chain1:-none} transitions loaded, at least $want before ($chain_base at the rollback + $learned0 - $learned_base learned since)"

for c in actuator camera; do
  echo "== 3. the $c, killed"
  kill -9 "$(pid_of $c)"
  for _ in $(seq 1 50); do [ "$(started $c)" -ge 2 ] && break; sleep 0.2; done
  [ "$(started $c)" -ge 2 ] && pass "engram-launch started the $c again" || fail "the $c was not restarted"
  sleep 2
  m=$(robot mode)
  [ "$m" = seek ] && pass "the mode is still seek after the $c's restart" || fail "mode '$m' after the $c's restart, not seek"
done
forgot=${forgot1:-$(grep -h "forgot the chain" "$T/launch.log" | head -1)}
[ -z "$forgot" ] && pass "no chain forgotten" || fail "a planner forgot its chain: $forgot"
echo "restart goal: $PASSES passed, $FAILS failed"
[ $FAILS = 0 ]
