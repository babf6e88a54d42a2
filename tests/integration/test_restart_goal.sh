#!/usr/bin/env bash
# A restart loses nothing of what the operator asked (ctest label "faults"):
# the sim pipeline explores, the operator sets the mode seek and a goal node,
# then the planner is killed with SIGKILL. engram-launch starts it again; it
# must come back in seek (the mode saved beside its chain file) with the same
# goal (memory/goal_node is latched by the clustering, which kept running),
# and with its learned chain.
set -uo pipefail
BIN=${1:?usage: test_restart_goal.sh BIN_DIR SOURCE_DIR}
SRC=${2:?}
# shellcheck source=tests/integration/faults_lib.sh
. "$SRC/tests/integration/faults_lib.sh"
# robot FIELD: mode or goal_node, from engram-console robots --json.
robot() {
  con robots --json --timeout 3 2> /dev/null | python3 -c "
import json, sys
r = json.load(sys.stdin)[0]
print({'mode': r['mode'], 'goal_node': r['goal_node']}['$1'])" 2> /dev/null
}
learned() { con status --timeout 2 2> /dev/null | grep -oE "[0-9]+ learned" | head -1 | awk '{print $1}'; }
launch
con mode explore > /dev/null || fail "mode explore"
sleep 12
con mode seek > /dev/null || fail "mode seek"
out=$(con goal --node 3 2>&1) || fail "goal --node 3: $out"
sleep 2
goal0=$(robot goal_node) mode0=$(robot mode) learned0=$(learned)
echo "   before: mode $mode0, goal node $goal0, $learned0 learned"
[ "$mode0" = seek ] && [ -n "$goal0" ] && [ "$goal0" != null ] && [ "$goal0" != -1 ] || fail "the goal was not set (mode $mode0, goal $goal0)"
PLANNER=$(grep -o 'started planner pid [0-9]*' "$T/launch.log" | tail -1 | awk '{print $4}')
sleep 1  # a chain save (planner.save_period_s 0.5) after the goal
kill -9 "$PLANNER"
for _ in $(seq 1 50); do [ "$(grep -c 'started planner pid' "$T/launch.log")" -ge 2 ] && break; sleep 0.2; done
[ "$(grep -c 'started planner pid' "$T/launch.log")" -ge 2 ] && pass "engram-launch started the planner again" || fail "the planner was not restarted"
mode1="" goal1=""
for _ in $(seq 1 20); do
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
[ "${chain1:-0}" -ge "${learned0:-1}" ] 2> /dev/null && pass "the restarted planner kept its chain ($learned0 learned before, $chain1 transitions loaded)" ||
  fail "the restarted planner's chain: ${chain1:-none} transitions loaded, $learned0 learned before"
if grep -q "forgot the chain" "$T/launch.log"; then fail "a planner forgot its chain: $(grep -h "forgot the chain" "$T/launch.log" | head -1)"; else pass "no chain forgotten"; fi
echo "restart goal: $PASSES passed, $FAILS failed"
[ $FAILS = 0 ]
