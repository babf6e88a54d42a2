#!/usr/bin/env bash
# Fault injection against the running sim pipeline (ctest label "faults"):
#  1. SIGSTOP the planner for 2 s: the actuator's watchdog stops the robot,
#     the other components keep running, commands resume after SIGCONT;
#  2. SIGKILL the clustering three times while it saves every 0.5 s: the
#     memory file on disk still loads when the launcher restarts it;
#  3. the disk where the memory is saved fills up (a 16 MB tmpfs; root
#     only, skipped otherwise): saves fail with a clear message, the last
#     good file survives and loads, the component keeps running, and saving
#     resumes once there is room. Then whether the clustering restarted after the last kill takes
#     frames again is reported, and the pipeline starts afresh;
#  4. a second camera writes frames at 10x the camera's rate: the
#     clustering keeps only the newest (Latest delivery), nothing restarts;
#  5. a hostile writer sends impossible values and damaged bytes on four
#     topics: they are rejected or dropped, nothing restarts.
# Prints what each fault did and what was lost. Timing is reported, not asserted.
set -uo pipefail
BIN=${1:?usage: test_faults.sh BIN_DIR SOURCE_DIR}
SRC=${2:?}
export ENGRAM_DOMAIN=$(( 206 + $$ % 4 ))  # test_dds 40-139, components 150-205, pipeline 210-229
export ENGRAM_BIN_DIR=$BIN
export ENGRAM_WORLD=$SRC/tests/integration/worlds/closed.yaml
STATE=$(mktemp -d)
export ENGRAM_STATE_DIR=$STATE/mem
mkdir -p "$ENGRAM_STATE_DIR"
TMPFS=0
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=16m engram-faults "$ENGRAM_STATE_DIR" 2>/dev/null; then TMPFS=1; fi
LOG=$STATE/launch.log
FAILS=0; PASSES=0
pass() { echo "PASS: $*"; PASSES=$((PASSES+1)); }
fail() { echo "FAIL: $*"; FAILS=$((FAILS+1)); }
con() { "$BIN/engram-console" "$@"; }
cleanup() {
  [ -n "${LAUNCH:-}" ] && kill -TERM "$LAUNCH" 2>/dev/null && wait "$LAUNCH" 2>/dev/null
  [ $FAILS -gt 0 ] && { echo "---- launch log (tail) ----"; tail -n 40 "$LOG"; }
  [ $TMPFS = 1 ] && umount "$ENGRAM_STATE_DIR" 2>/dev/null
  rm -rf "$STATE"
}
# Shared-memory segments left by processes killed with SIGKILL (this test
# and earlier ones kill components on purpose) can make Fast DDS 2.9's SHM
# listener in a later process spin at 100% CPU (eProsima/Fast-DDS#2398); at
# SCHED_FIFO that starves the rest of the machine. Remove the dead ones
# (segments in use are kept) before starting and after stopping.
shm_clean() { command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1; true; }
shm_clean
trap 'cleanup; shm_clean' EXIT
# field COMPONENT COLUMN: a number from `engram-console status`.
status() { con status --timeout 2 > "$STATE/status.txt" 2>&1; }
field() { awk -v c="$1" -v k="$2" '$1 == c { print $k }' "$STATE/status.txt"; }
actuator_count() { grep -oE "[0-9]+ $1" "$STATE/status.txt" | head -1 | awk '{print $1}'; }
started() { grep -c "started $1 pid" "$LOG"; }

launch() {
  "$BIN/engram-launch" "$SRC/tests/integration/faults.yaml" >> "$LOG" 2>&1 &
  LAUNCH=$!
  for i in $(seq 1 50); do con status --timeout 1 > /dev/null 2>&1 && break; sleep 0.2; done
  con mode explore > /dev/null || fail "mode explore"
}
launch
for i in $(seq 1 40); do [ -s "$ENGRAM_STATE_DIR/clustering.mem" ] && break; sleep 0.25; done
[ -s "$ENGRAM_STATE_DIR/clustering.mem" ] && pass "memory saved" || fail "no memory file after 10 s"
sleep 1

echo "== 1. SIGSTOP the planner for 2 s"
status
cam_miss0=$(field camera 5); clu_miss0=$(field clustering 5)
stops0=$(actuator_count "watchdog stops"); applied0=$(actuator_count "commands applied")
PLANNER=$(grep -o 'started planner pid [0-9]*' "$LOG" | tail -1 | awk '{print $4}')
kill -STOP "$PLANNER"; sleep 2; kill -CONT "$PLANNER"; sleep 1.5
status
stops1=$(actuator_count "watchdog stops"); applied1=$(actuator_count "commands applied")
echo "   watchdog stops $stops0 -> $stops1, commands applied $applied0 -> $applied1," \
     "deadline misses camera $cam_miss0 -> $(field camera 5), clustering $clu_miss0 -> $(field clustering 5)"
[ "${stops1:-0}" -gt "${stops0:-0}" ] && pass "the watchdog stopped the robot" || fail "no watchdog stop while the planner was frozen"
sleep 1; status
[ "$(actuator_count "commands applied")" -gt "${applied1:-0}" ] && pass "commands resume after SIGCONT" || fail "no commands after SIGCONT"
[ "$(started planner)" = 1 ] && pass "the planner was not restarted (it was only paused)" || fail "the planner was restarted"

echo "== 2. SIGKILL the clustering during saves (every 0.5 s)"
for k in 1 2 3; do
  CLU=$(grep -o 'started clustering pid [0-9]*' "$LOG" | tail -1 | awk '{print $4}')
  sleep "0.$(( (RANDOM % 9) + 1 ))"
  kill -KILL "$CLU"
  # The restarted clustering loads the file (or refuses it) before the next kill.
  for i in $(seq 1 100); do
    [ "$(grep -c "engram-clustering: loaded [0-9]* nodes" "$LOG")" -ge "$k" ] && break
    grep -qE "\[clustering\].*move it away" "$LOG" && break
    sleep 0.1
  done
  sleep 0.5
done
loads=$(grep -c "engram-clustering: loaded [0-9]* nodes" "$LOG")
refusals=$(grep -cE "\[clustering\].*(memory file .*(truncated|corrupted|bad magic|damaged)|move it away)" "$LOG")
echo "   restarts $(( $(started clustering) - 1 )), memory loaded after restart $loads times, refused $refusals times"
[ "$loads" -ge 3 ] && [ "$refusals" = 0 ] && pass "the memory file survived every kill and loaded" || fail "a kill left a memory file that does not load"

echo "== 3. the disk fills up"
if [ $TMPFS = 1 ]; then
  sleep 1
  dd if=/dev/zero of="$ENGRAM_STATE_DIR/fill" bs=64k > /dev/null 2>&1
  SUM=$(md5sum < "$ENGRAM_STATE_DIR/clustering.mem")
  # Every save writes a new file and renames it over the old one: a new
  # inode and time. (The content may be the same when nothing new was learned.)
  INODE=$(stat -c "%i %y" "$ENGRAM_STATE_DIR/clustering.mem")
  sleep 2
  failed_saves=$(grep -c "saving the memory failed" "$LOG")
  echo "   $failed_saves failed-save messages, e.g.: $(grep -m1 'saving the memory failed' "$LOG")"
  [ "$failed_saves" -gt 0 ] && pass "saves fail with a message" || fail "no message for a full disk"
  [ "$(md5sum < "$ENGRAM_STATE_DIR/clustering.mem")" = "$SUM" ] && pass "the last good memory file is untouched" || fail "the memory file changed on a full disk"
  status
  [ "$(field clustering 2)" = active ] && pass "clustering keeps running on a full disk" || fail "clustering is not active on a full disk"
  # The file on disk loads: kill the clustering, the restart loads it.
  before=$(grep -c "engram-clustering: loaded [0-9]* nodes" "$LOG")
  CLU=$(grep -o 'started clustering pid [0-9]*' "$LOG" | tail -1 | awk '{print $4}')
  kill -KILL "$CLU"
  for i in $(seq 1 60); do [ "$(grep -c "engram-clustering: loaded [0-9]* nodes" "$LOG")" -gt "$before" ] && break; sleep 0.1; done
  [ "$(grep -c "engram-clustering: loaded [0-9]* nodes" "$LOG")" -gt "$before" ] && pass "the surviving file loads" || fail "the surviving file does not load"
  rm -f "$ENGRAM_STATE_DIR/fill"
  # The restarted clustering saves every 0.5 s once it runs; on a busy machine
  # its start (participant, discovery, load) can take seconds.
  for i in $(seq 1 150); do
    [ "$(stat -c "%i %y" "$ENGRAM_STATE_DIR/clustering.mem")" != "$INODE" ] && break
    sleep 0.1
  done
  [ "$(stat -c "%i %y" "$ENGRAM_STATE_DIR/clustering.mem")" != "$INODE" ] && pass "saving resumes once there is room" ||
    fail "no save after the disk was freed (the file is still inode and time $INODE)"
else
  echo "   skipped: needs root to mount a small tmpfs"
fi

# Whether the clustering that the launcher restarted after its last SIGKILL
# takes frames again (it learns them: its node count is not 0). Reported,
# not asserted: Fast DDS 2.9's shared-memory transport can leave a process
# restarted after a crash matched but deaf (eProsima/Fast-DDS#2811, #5053),
# which CI met once and this machine never in about 60 restarts. Sections
# 4 and 5 then run on a fresh start, so that they test what they name. (The
# hostile writer waits for its readers for another reason: once in CI the
# planner, never restarted, took none of its samples in 3 s.)
for i in 1 2 3; do status; [ "$(field clustering 9)" != 0 ] && break; sleep 0.2; done
echo "   the restarted clustering: $(field clustering 9) nodes, $(field clustering 4) cycles" \
     "$([ "$(field clustering 9)" = 0 ] && echo "(no frame taken: Fast DDS's shared memory after a crash)")"
kill -TERM "$LAUNCH"; wait "$LAUNCH" 2>/dev/null
shm_clean
launch
sleep 1

echo "== 4. a frame burst at 10x the camera's rate from a second writer"
status
clu_cycles0=$(field clustering 4); clu_miss0=$(field clustering 5)
super0=$(grep -oE "[0-9]+ frames superseded" "$STATE/status.txt" | awk '{print $1}')
"$BIN/engram-camera" --config "$SRC/config/camera.yaml" --set loop.period_us=800 --set rt.fifo_priority=0 \
  --set "camera.source=sim:$ENGRAM_WORLD" --set sim.profile=ideal > "$STATE/camera2.log" 2>&1 &
CAM2=$!
# At least 3 s of burst, and up to 10 s until the clustering has seen the
# second writer (discovery takes longer on a loaded machine; a status takes
# about 2 s).
sleep 3
for i in 1 2 3 4; do
  status
  [ "$(grep -oE "[0-9]+ frames superseded" "$STATE/status.txt" | awk '{print $1}')" -gt "${super0:-0}" ] 2>/dev/null && break
  sleep 0.5
done
kill -TERM $CAM2; wait $CAM2 2>/dev/null
status
super1=$(grep -oE "[0-9]+ frames superseded" "$STATE/status.txt" | awk '{print $1}')
echo "   clustering cycles $clu_cycles0 -> $(field clustering 4), deadline misses $clu_miss0 -> $(field clustering 5)," \
     "frames superseded (newer one came first) ${super0:-?} -> ${super1:-?}"
[ "${super1:-0}" -gt "${super0:-0}" ] && pass "the burst's extra frames are counted as superseded" || fail "superseded frames not counted"
[ "$(field clustering 2)" = active ] && pass "clustering runs on through the burst" || fail "clustering not active after the burst"

echo "== 5. a hostile writer: impossible values and damaged bytes"
restarts0=$(grep -c "started .* pid" "$LOG")
"$BIN/engram-test-hostile" 3 || fail "the hostile writer did not run"
sleep 0.5
status
echo "   rejected: clustering $(field clustering 8), planner $(field planner 8), actuator $(field actuator 8)"
[ "$(grep -c "started .* pid" "$LOG")" = "$restarts0" ] && pass "no component died" || fail "a component died under hostile samples"
[ "$(field actuator 8)" -gt 0 ] && [ "$(field planner 8)" -gt 0 ] && [ "$(field clustering 8)" -gt 0 ] &&
  pass "impossible samples are counted as rejected" || { cat "$STATE/status.txt"; fail "rejected samples not counted"; }

echo "$PASSES passed, $FAILS failed"
[ "$FAILS" = 0 ]
