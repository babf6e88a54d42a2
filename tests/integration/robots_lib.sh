# Sourced by the tests that run several simulated robots on one domain
# (test_fleet.sh, test_map_copy.sh); BIN, SRC and T set before.
#   start_robot NAME [SECURITY_DIR]   engram-launch deploy/sim-fast.yaml as robot NAME
#   stop_robot NAME                    stops it
#   pass / fail / con / field, and an EXIT trap that stops the robots (their
#   launch logs' tails when something failed), removes T and stale shared memory.
FAILS=0 PASSES=0
declare -A LAUNCH=()
pass() { echo "PASS: $*"; PASSES=$((PASSES+1)); }
fail() { echo "FAIL: $*"; FAILS=$((FAILS+1)); }
con() { "$BIN/engram-console" "$@"; }
field() { tr ' ' '\n' < "$2" | sed -n "s/^$1=//p" | head -n 1; }  # NAME FILE: the value of NAME=VALUE
start_robot() {
  mkdir -p "$T/$1"
  ENGRAM_ROBOT=$1 ENGRAM_STATE_DIR=$T/$1 ENGRAM_SECURITY_DIR=${2:-} "$BIN/engram-launch" "$SRC/deploy/sim-fast.yaml" \
    > "$T/$1.log" 2>&1 &
  LAUNCH[$1]=$!
}
stop_robot() {  # NAME: stops one robot's launcher (and its components)
  [ -n "${LAUNCH[$1]:-}" ] || return 0
  kill -TERM "${LAUNCH[$1]}" 2> /dev/null
  wait "${LAUNCH[$1]}" 2> /dev/null
  unset "LAUNCH[$1]"
}
stop_robots() {
  for r in "${!LAUNCH[@]}"; do kill -TERM "${LAUNCH[$r]}" 2> /dev/null; done
  for r in "${!LAUNCH[@]}"; do wait "${LAUNCH[$r]}" 2> /dev/null; done
  if [ $FAILS -gt 0 ]; then for r in "${!LAUNCH[@]}"; do echo "---- $r launch log (tail) ----"; tail -n 20 "$T/$r.log" 2> /dev/null; done; fi
  rm -rf "$T"
}
shm_clean() { command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1; true; }
shm_clean
trap 'stop_robots; shm_clean' EXIT
