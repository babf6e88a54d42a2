# Sourced by the tests that inject one fault into the sim pipeline of
# tests/integration/faults.yaml (test_link_healing.sh, test_restart_goal.sh);
# BIN and SRC set before. Exports the pipeline's environment (a domain of
# its own, the closed world, state in T/mem) and gives:
#   pass / fail / con, launch [ENV=VALUE ...] (the pipeline in the background,
#   its log in T/launch.log, once the console sees it), stop_pipeline, and an
#   EXIT trap that stops it (with its log's tail when something failed),
#   removes T and stale shared memory.
export ENGRAM_DOMAIN=$(( 206 + $$ % 4 ))
export ENGRAM_BIN_DIR=$BIN
export ENGRAM_WORLD=$SRC/tests/integration/worlds/closed.yaml
T=$(mktemp -d)
export ENGRAM_STATE_DIR=$T/mem
mkdir -p "$ENGRAM_STATE_DIR"
FAILS=0 PASSES=0 LAUNCH=""
pass() { echo "PASS: $*"; PASSES=$((PASSES+1)); }
fail() { echo "FAIL: $*"; FAILS=$((FAILS+1)); }
con() { "$BIN/engram-console" "$@"; }
shm_clean() { command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1; true; }
stop_pipeline() {
  if [ -n "$LAUNCH" ]; then kill -TERM "$LAUNCH" 2> /dev/null; wait "$LAUNCH" 2> /dev/null; fi
  LAUNCH=""
}
launch() {  # [ENV=VALUE ...]
  : > "$T/launch.log"
  env "$@" "$BIN/engram-launch" "$SRC/tests/integration/faults.yaml" >> "$T/launch.log" 2>&1 &
  LAUNCH=$!
  for _ in $(seq 1 50); do con status --timeout 1 > /dev/null 2>&1 && break; sleep 0.2; done
}
faults_cleanup() {
  stop_pipeline
  [ $FAILS -gt 0 ] && { echo "---- launch log (tail) ----"; tail -n 40 "$T/launch.log"; }
  rm -rf "$T"
  shm_clean
}
trap faults_cleanup EXIT
shm_clean
