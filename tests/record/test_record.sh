#!/usr/bin/env bash
# engram-record against the running sim pipeline, read back with @mcap/core
# (the format's reference reader, from npm; ctest label "record"):
#  1. a 4 s recording: engram's types carry omgidl schemas, cmd_vel a
#     ros2msg one; every channel is cdr; camera/frame, memory/percept,
#     planner/command and actuator/state have messages; the indexed reader's
#     count equals the summary's and the recorder's;
#     no Fast DDS data-sharing segment appears meanwhile;
#  2. a recorder killed with SIGKILL: the file it leaves is still read, up to
#     its last complete chunk, by the streaming reader.
# Usage: test_record.sh BIN_DIR SOURCE_DIR
set -uo pipefail
BIN=$1 SRC=$2
command -v node > /dev/null || { echo "SKIP: node is not installed"; exit 77; }
[ -d "$SRC/tests/record/node_modules/@mcap/core" ] || { echo "SKIP: @mcap/core not installed (deploy/setup.sh runs npm ci in tests/record)"; exit 77; }
T=$(mktemp -d /tmp/engram-record.XXXXXX)
export ENGRAM_DOMAIN=204 ENGRAM_STATE_DIR=$T ENGRAM_FIFO=0 ENGRAM_SIM_PROFILE=ideal
export ENGRAM_WORLD=$SRC/config/worlds/default.yaml
unset ENGRAM_SECURITY_DIR
FAILS=0 LAUNCH=""
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; FAILS=$((FAILS + 1)); }
cleanup() { [ -n "$LAUNCH" ] && { kill -TERM "$LAUNCH" 2> /dev/null; wait "$LAUNCH" 2> /dev/null; }; rm -rf "$T"; }
# Shared-memory segments left by processes killed with SIGKILL (this test
# and earlier ones kill components on purpose) can make Fast DDS 2.9's SHM
# listener in a later process spin at 100% CPU (eProsima/Fast-DDS#2398); at
# SCHED_FIFO that starves the rest of the machine. Remove the dead ones
# (segments in use are kept) before starting and after stopping.
shm_clean() { command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1; true; }
shm_clean
trap 'cleanup; shm_clean' EXIT
READ="node $SRC/tests/record/read_mcap.mjs"
# Data-sharing pools (Fast DDS makes one per endpoint in /dev/shm when it
# delivers by data sharing) that exist before the pipeline starts: engram's
# endpoints turn data sharing off, so none may appear while it runs.
ds_segments() { ls /dev/shm 2> /dev/null | grep '^fast_datasharing_' | sort; }
ds_segments > "$T/ds.before"
"$BIN/engram-launch" "$SRC/deploy/sim-fast.yaml" > "$T/launch.log" 2>&1 &
LAUNCH=$!
for _ in $(seq 1 30); do "$BIN/engram-console" status --timeout 1 > /dev/null 2>&1 && break; done
"$BIN/engram-console" mode explore > /dev/null || fail "mode explore"
# What the pipeline said, shown with any failure below: a component that
# crashed and was restarted, or one that ran late, is then named.
evidence() {
  echo "   --- launch log (restarts, exits, warnings):"
  grep -E "^\[launch\]|error|warning" "$T/launch.log" | tail -n 20 | sed 's/^/   /'
  echo "   --- status:"
  "$BIN/engram-console" status --timeout 2 2>&1 | sed 's/^/   /'
}
# Record once the memory is learning (frames reach it and percepts leave it).
for _ in $(seq 1 20); do
  "$BIN/engram-console" status --timeout 1 2> /dev/null | grep -qE "^clustering .* [1-9][0-9]* nodes" && break
  sleep 0.5
done

echo "== 1. a 4 s recording"
TOPICS="camera/frame memory/percept planner/command actuator/state"
count() { echo "$j" | grep -oE "\"$1\":\{\"messages\":[0-9]+" | grep -oE '[0-9]+$'; }
record() {  # record SECONDS: the recording, read back into $j
  "$BIN/engram-record" --out "$T/run.mcap" --seconds "$1" > "$T/rec.txt" 2> "$T/rec.err" || fail "engram-record: $(cat "$T/rec.err")"
  echo "   $(cat "$T/rec.txt")"
  read_ok=true
  $READ "$T/run.mcap" > "$T/read.json" 2> "$T/read.err" || read_ok=false
  j=$(cat "$T/read.json")
}
record 4
# What is tested is the recorder, not the pipeline's rate: on a loaded
# machine a stage may be slow for a few seconds (a CI run once had 9
# percepts in 4 s). Then the evidence is shown and a longer recording is
# made; only a topic still short in it fails.
short=""
for t in $TOPICS; do n=$(count "$t"); [ "${n:-0}" -gt 10 ] || short="$short $t:${n:-0}"; done
if [ -n "$short" ]; then
  echo "   short of messages:$short; the pipeline, then a 10 s recording:"
  evidence
  record 10
fi
$read_ok && pass "@mcap/core reads the file (indexed: summary, chunk indexes, messages)" ||
  fail "@mcap/core: $(cat "$T/read.err")"
has() { echo "$j" | grep -q -- "$1"; }
has '"engram::msg::Frame":"omgidl"' && has '"engram::msg::ActionCommand":"omgidl"' && pass "engram's types have omgidl schemas" || fail "schemas: $j"
has '"geometry_msgs/msg/Twist":"ros2msg"' && pass "cmd_vel has a ros2msg schema" || fail "no ros2msg schema"
! echo "$j" | grep -oE '"encoding":"[a-z0-9]*"' | grep -qv '"cdr"' && pass "every channel is cdr" || fail "a channel is not cdr"
for t in $TOPICS; do
  n=$(count "$t")
  [ "${n:-0}" -gt 10 ] && pass "$t: $n messages" || fail "$t: ${n:-0} messages"
done
[ $FAILS = 0 ] || evidence
grep -q "^\[launch\] restarting" "$T/launch.log" && fail "a component was restarted during the recording: $(grep '^\[launch\]' "$T/launch.log" | tail -n 5)"
total=$(echo "$j" | grep -oE '"messages":[0-9]+,"statistics' | grep -oE '[0-9]+')
stats=$(echo "$j" | grep -oE '"statistics_messages":[0-9]+' | grep -oE '[0-9]+$')
said=$(grep -oE '^engram-record: [0-9]+ messages' "$T/rec.txt" | grep -oE '[0-9]+')
[ -n "$total" ] && [ "$total" = "$stats" ] && [ "$total" = "$said" ] && pass "$total messages read = the summary's = the recorder's" ||
  fail "messages read ${total:-?}, summary ${stats:-?}, recorder ${said:-?}"

new_ds=$(ds_segments | comm -13 "$T/ds.before" -)
[ -z "$new_ds" ] && pass "no data-sharing segment appeared (the SHM transport carries every topic)" ||
  fail "data-sharing segments appeared: $(echo "$new_ds" | head -n 3 | tr '\n' ' ')"

echo "== 2. a recorder killed with SIGKILL"
"$BIN/engram-record" --out "$T/cut.mcap" --seconds 30 > /dev/null 2>&1 &
REC=$!
sleep 3.5
kill -KILL $REC; wait $REC 2> /dev/null
$READ "$T/cut.mcap" --stream > "$T/cut.json" 2> "$T/cut.err" && pass "the cut-short file is read by the streaming reader" ||
  fail "stream read of the cut file: $(cat "$T/cut.err")"
n=$(grep -oE '"messages":[0-9]+,"complete"' "$T/cut.json" | grep -oE '[0-9]+')
[ "${n:-0}" -gt 100 ] && pass "$n messages survive, up to the last complete chunk" || fail "only ${n:-0} messages survived: $(head -c 300 "$T/cut.json")"
[ $FAILS = 0 ]
