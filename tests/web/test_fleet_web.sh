#!/usr/bin/env bash
# engram-web's fleet page (web.fleet=true) in a real browser against four
# simulated robots on one domain (ctest label "web"): tests/web/fleet.mjs.
# Skipped (77) without node, chromium or the npm package.
# Usage: test_fleet_web.sh BIN_DIR SOURCE_DIR BUILD_DIR
set -uo pipefail
BIN=$1 SRC=$2 BUILD=$3
. "$SRC/tests/web/browser_env.sh"
T=$(mktemp -d /tmp/engram-fleet-web.XXXXXX)
export ENGRAM_DOMAIN=226 ENGRAM_FIFO=0 ENGRAM_SIM_PROFILE=ideal
export ENGRAM_WORLD=$SRC/config/worlds/default.yaml
unset ENGRAM_SECURITY_DIR ENGRAM_ROBOT
ROBOTS=(ada bea cy dot)
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2> /dev/null; done
  for p in "${PIDS[@]}"; do wait "$p" 2> /dev/null; done
  rm -rf "$T"
}
shm_clean() { command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1; true; }
shm_clean
trap 'cleanup; shm_clean' EXIT
for r in "${ROBOTS[@]}"; do
  mkdir -p "$T/$r"
  ENGRAM_ROBOT=$r ENGRAM_STATE_DIR=$T/$r "$BIN/engram-launch" "$SRC/deploy/sim-fast.yaml" > "$T/$r.log" 2>&1 &
  PIDS+=($!)
done
"$BIN/engram-web" --set web.fleet=true --set web.port=0 --set "web.url_file=$T/url" > "$T/web.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 1 50); do [ -s "$T/url" ] && break; sleep 0.1; done
[ -s "$T/url" ] || { echo "FAIL: engram-web did not start: $(cat "$T/web.log")"; exit 1; }
node "$SRC/tests/web/fleet.mjs" "$(cat "$T/url")" "$(IFS=,; echo "${ROBOTS[*]}")" "$BUILD/web-screenshots"
RC=$?
[ $RC = 0 ] || { echo "---- engram-web ----"; tail -8 "$T/web.log"; }
exit $RC
