#!/usr/bin/env bash
# engram-web in a real browser against the sim pipeline (ctest label "web"):
# starts the fast sim pipeline and engram-web, then tests/web/browser.mjs
# drives Debian's chromium through playwright-core. Screenshots go to
# BUILD_DIR/web-screenshots. Skipped (77) without node, chromium or the npm
# package (deploy/setup.sh installs all three).
# Usage: test_web.sh BIN_DIR SOURCE_DIR BUILD_DIR
set -uo pipefail
BIN=$1 SRC=$2 BUILD=$3
. "$SRC/tests/web/browser_env.sh"
T=$(mktemp -d /tmp/engram-web.XXXXXX)
export ENGRAM_DOMAIN=205 ENGRAM_STATE_DIR=$T ENGRAM_FIFO=0 ENGRAM_SIM_PROFILE=ideal
export ENGRAM_WORLD=$SRC/config/worlds/default.yaml
# Goal photos match no place unless nearly identical: the test's photo (a
# flat grey PNG the page draws) is of no known place, so the robot asks for help.
export ENGRAM_GOAL_MATCH_MAX=0.001
unset ENGRAM_SECURITY_DIR
LAUNCH="" WEB=""
cleanup() {
  [ -n "$WEB" ] && { kill -TERM "$WEB" 2> /dev/null; wait "$WEB" 2> /dev/null; }
  [ -n "$LAUNCH" ] && { kill -TERM "$LAUNCH" 2> /dev/null; wait "$LAUNCH" 2> /dev/null; }
  rm -rf "$T"
}
# Shared-memory segments left by processes killed with SIGKILL (this test
# and earlier ones kill components on purpose) can make Fast DDS 2.9's SHM
# listener in a later process spin at 100% CPU (eProsima/Fast-DDS#2398); at
# SCHED_FIFO that starves the rest of the machine. Remove the dead ones
# (segments in use are kept) before starting and after stopping.
shm_clean() { command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1; true; }
shm_clean
trap 'cleanup; shm_clean' EXIT
"$BIN/engram-launch" "$SRC/deploy/sim-fast.yaml" --set clustering:memory.view_period_s=0.5 > "$T/launch.log" 2>&1 &
LAUNCH=$!
"$BIN/engram-web" --set web.port=0 --set "web.url_file=$T/url" > "$T/web.log" 2>&1 &
WEB=$!
for _ in $(seq 1 50); do [ -s "$T/url" ] && break; sleep 0.1; done
[ -s "$T/url" ] || { echo "FAIL: engram-web did not start: $(cat "$T/web.log")"; exit 1; }
for _ in $(seq 1 30); do "$BIN/engram-console" status --timeout 1 > /dev/null 2>&1 && break; done
node "$SRC/tests/web/browser.mjs" "$(cat "$T/url")" "$BUILD/web-screenshots"
RC=$?
[ $RC = 0 ] || { echo "---- engram-web ----"; tail -5 "$T/web.log"; echo "---- launch ----"; tail -10 "$T/launch.log"; }
exit $RC
