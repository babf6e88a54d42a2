#!/usr/bin/env bash
# Links that heal themselves, against the running sim pipeline (ctest label
# "faults"). ENGRAM_FAULT_SILENT makes the actuator's reader of
# planner/command hear nothing, as Fast DDS 2.9.1's secure links that start
# matched but silent:
#  1. silent once: the actuator notices it from the planner's health (it
#     wrote commands, none came), recreates the reader, and the robot acts;
#  2. silent again after that: the actuator exits 4 (a new participant is
#     needed) and engram-launch starts it again.
# Timing is reported, not asserted.
set -uo pipefail
BIN=${1:?usage: test_link_healing.sh BIN_DIR SOURCE_DIR}
SRC=${2:?}
# shellcheck source=tests/integration/faults_lib.sh
. "$SRC/tests/integration/faults_lib.sh"
applied() {  # commands the actuator applied, from engram-console status
  "$BIN/engram-console" status --timeout 2 2>/dev/null | grep -oE "[0-9]+ commands applied" | head -1 | awk '{print $1}'
}
launch_silent() {  # FAULT: the pipeline with ENGRAM_FAULT_SILENT=FAULT, exploring
  launch ENGRAM_FAULT_SILENT="$1"
  con mode explore > /dev/null || fail "mode explore"
}
wait_log() {  # PATTERN SECONDS: true once the launch log has PATTERN
  for _ in $(seq 1 $(( $2 * 5 ))); do grep -q -- "$1" "$T/launch.log" && return 0; sleep 0.2; done
  return 1
}

echo "== 1. planner/command silent at the actuator's start: the reader is recreated"
launch_silent planner/command:1
t0=$(date +%s.%N)
if wait_log "link planner/command: healed" 30; then
  pass "the actuator healed its link: $(grep -h "link planner/command" "$T/launch.log" | head -2 | tr '\n' ' ')"
  echo "   healed $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s after mode explore"
else
  fail "no healing within 30 s"
fi
a0=$(applied); sleep 2; a1=$(applied)
[ "${a1:-0}" -gt "${a0:-0}" ] 2>/dev/null && pass "the robot acts on the healed link (commands applied $a0 -> $a1)" ||
  fail "no command applied after healing ($a0 -> $a1)"
grep -q "started actuator pid" "$T/launch.log" && [ "$(grep -c "started actuator pid" "$T/launch.log")" = 1 ] &&
  pass "healing needed no restart" || fail "the actuator was restarted"
stop_pipeline
shm_clean

echo "== 2. still silent after the reader was recreated: exit 4 and a restart"
launch_silent planner/command:2
if wait_log "stayed silent after its reader was recreated" 40; then
  pass "the actuator says why: $(grep -h "stayed silent" "$T/launch.log" | head -1)"
else
  fail "no second-failure message within 40 s"
fi
wait_log "actuator exited with code 4\|restarting actuator" 10 && pass "engram-launch starts it again: $(grep -h "restarting actuator" "$T/launch.log" | head -1)" ||
  fail "the actuator was not restarted"
stop_pipeline
echo "link healing: $PASSES passed, $FAILS failed"
[ $FAILS = 0 ]
