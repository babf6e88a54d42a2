#!/usr/bin/env bash
# DDS Security against the running sim pipeline (ctest label "security"):
#  A. control, security off: an intruder built from the IDL alone reads the
#     camera, and its planner/command and hri/override samples are obeyed
#     (so the checks in B can fail);
#  B. security on (deploy/make-certs.sh): the same intruder receives no frame
#     and nothing it sends is applied while a valid identity (observer) sees
#     the robot decide and act, and the console's override is obeyed (a
#     round whose links delivered nothing is run again on a fresh start, at
#     most three times, with the components' status printed); a valid identity
#     without a publish grant (observer) cannot create the writers, and the
#     console says so;
#  C. broken files: permissions signed by another CA, a tampered governance,
#     a missing key, a key of another identity: the component exits 1 naming
#     the file and the reason.
# Usage: test_security.sh BIN_DIR SOURCE_DIR
set -uo pipefail
BIN=$1 SRC=$2
command -v openssl > /dev/null || { echo "SKIP: openssl is not installed"; exit 0; }
T=$(mktemp -d /tmp/engram-security.XXXXXX)
export ENGRAM_DOMAIN=230 ENGRAM_STATE_DIR=$T/state ENGRAM_FIFO=0 ENGRAM_SIM_PROFILE=ideal
export ENGRAM_WORLD=$SRC/config/worlds/default.yaml
unset ENGRAM_SECURITY_DIR ENGRAM_IDENTITY
mkdir -p "$ENGRAM_STATE_DIR"
FAILS=0 PASSES=0 LAUNCH=""
pass() { echo "PASS: $*"; PASSES=$((PASSES+1)); }
fail() { echo "FAIL: $*"; FAILS=$((FAILS+1)); }
stop_pipeline() {
  if [ -n "$LAUNCH" ]; then kill -TERM "$LAUNCH" 2> /dev/null; wait "$LAUNCH" 2> /dev/null; fi
  LAUNCH=""
}
cleanup() { stop_pipeline; [ $FAILS -gt 0 ] && tail -n 30 "$T/launch.log" 2> /dev/null; rm -rf "$T"; }
# Shared-memory segments left by processes killed with SIGKILL (this test
# and earlier ones kill components on purpose) can make Fast DDS 2.9's SHM
# listener in a later process spin at 100% CPU (eProsima/Fast-DDS#2398); at
# SCHED_FIFO that starves the rest of the machine. Remove the dead ones
# (segments in use are kept) before starting and after stopping.
shm_clean() { command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1; true; }
shm_clean
trap 'cleanup; shm_clean' EXIT
field() { tr ' ' '\n' < "$2" | sed -n "s/^$1=//p" | head -n 1; }  # NAME FILE: the value of NAME=VALUE
# The observer first waits until each of its links delivered a sample (with
# security each has its own handshake and exchange of keys, which under load
# has taken more than 5 s), then counts for 5 s; the intruder starts then.
observe() {  # [ENV=VALUE ...]: runs the observer in the background (OBS)
  rm -f "$T/ready"
  env "$@" "$BIN/engram-test-intruder" --observe --ready "$T/ready" --match-timeout 15 --seconds 5 > "$T/obs.txt" 2>&1 &
  OBS=$!
  for _ in $(seq 1 200); do [ -e "$T/ready" ] && break; sleep 0.1; done
  sleep 0.2
}
start_pipeline() {  # waits until the console sees all four components
  "$BIN/engram-launch" "$SRC/deploy/sim-fast.yaml" > "$T/launch.log" 2>&1 &
  LAUNCH=$!
  # Few long waits rather than many short ones: each call is one more
  # participant for every component to authenticate (and, for those that
  # fail, hold a handshake message for).
  for _ in 1 2 3; do
    "$BIN/engram-console" status --timeout 10 > /dev/null 2>&1 && return 0
  done
  return 1
}

"$SRC/deploy/make-certs.sh" "$T/certs" > /dev/null || { echo "FAIL: make-certs.sh"; exit 1; }
"$SRC/deploy/make-certs.sh" "$T/other" > /dev/null || { echo "FAIL: make-certs.sh (second CA)"; exit 1; }

echo "== A. security off (control)"
start_pipeline || fail "the open pipeline did not come up"
"$BIN/engram-console" mode explore > /dev/null
observe
"$BIN/engram-test-intruder" --seconds 4 > "$T/intr.txt" 2>&1
wait $OBS
echo "   intruder: $(cat "$T/intr.txt")"
echo "   observer: $(cat "$T/obs.txt")"
[ "$(field frames "$T/intr.txt")" -gt 0 ] 2> /dev/null && pass "open: the intruder reads the camera" || fail "open: the intruder read no frame (the control cannot show anything)"
[ "$(field marked_states "$T/obs.txt")" -gt 0 ] 2> /dev/null && pass "open: the intruder's commands are applied" || fail "open: the intruder's commands were not applied"
[ "$(field operator_commands "$T/obs.txt")" -gt 0 ] 2> /dev/null && pass "open: the intruder's overrides are obeyed" || fail "open: the intruder's overrides were not obeyed"
stop_pipeline

echo "== B. security on"
# Its own domain, so no shared-memory port of section A's processes is reused.
export ENGRAM_SECURITY_DIR=$T/certs ENGRAM_DOMAIN=232
# One round: a fresh secure pipeline, the observer, the intruder, the
# console's override. Its links are working when the observer got a sample
# on each of its four links and the console's override went round.
secure_round() {
  shm_clean
  start_pipeline || echo "   the secure pipeline did not come up (the console has identity console)"
  "$BIN/engram-console" mode explore > /dev/null || echo "   the console (identity console) cannot set the mode"
  observe ENGRAM_IDENTITY=observer
  env -u ENGRAM_SECURITY_DIR "$BIN/engram-test-intruder" --seconds 4 > "$T/intr.txt" 2>&1
  wait $OBS
  echo "   intruder without an identity: $(cat "$T/intr.txt")"
  echo "   observer (valid identity): $(cat "$T/obs.txt")"
  CONSOLE_OUT=$("$BIN/engram-console" override spin_left --wait 2>&1); CONSOLE_RC=$?
  LINKS_OK=true
  for f in first_frame_ms first_state_ms first_percept_ms first_command_ms; do
    [ "$(field $f "$T/obs.txt")" = -1 ] && LINKS_OK=false
  done
  [ $CONSOLE_RC = 0 ] || LINKS_OK=false
  if ! $LINKS_OK; then
    echo "   a secure link delivered nothing (console: $CONSOLE_OUT); the components said:"
    "$BIN/engram-console" status --timeout 2 2>&1 | sed 's/^/     /'
  fi
}
# With DDS Security, Fast DDS 2.9.1 leaves about one secure start in ten
# with a link that never delivers (the planner's commands to the actuator,
# the clustering's percepts, the actuator's state to the observer; measured
# here: 2 of 15 starts over shared memory and UDP, 3 of 20 over UDP alone,
# 0 of 16 without security; more often under load). Up to three more
# rounds, each on a fresh start, tell that apart from security refusing a
# link for good: the checks below take the last round.
secure_round
for retry in 1 2 3; do
  $LINKS_OK && break
  echo "   RETRY $retry: a fresh secure pipeline"
  stop_pipeline
  secure_round
done
[ "$(field frames "$T/obs.txt")" -gt 0 ] 2> /dev/null && pass "secure: a valid identity reads the camera" || fail "secure: the observer read no frame"
[ "$(field frames "$T/intr.txt")" = 0 ] && pass "secure: the intruder receives no frame" || fail "secure: the intruder received frames"
# Meaningful only where the observer saw the robot act (states) and decide (commands).
[ "$(field states "$T/obs.txt")" -gt 0 ] 2> /dev/null && [ "$(field marked_states "$T/obs.txt")" = 0 ] &&
  pass "secure: none of the intruder's commands is applied" || fail "secure: intruder commands were applied, or the observer saw no actuator state"
[ "$(field commands "$T/obs.txt")" -gt 0 ] 2> /dev/null && [ "$(field operator_commands "$T/obs.txt")" = 0 ] &&
  pass "secure: none of the intruder's overrides is obeyed" || fail "secure: intruder overrides were obeyed, or the observer saw no planner command"
[ $CONSOLE_RC = 0 ] && pass "secure: the console's override is applied: ${CONSOLE_OUT#override applied: }" ||
  fail "secure: the console's override: $CONSOLE_OUT"
ENGRAM_IDENTITY=observer "$BIN/engram-test-intruder" --seconds 1 2> /dev/null | grep "^frames=" > "$T/ungranted.txt"
echo "   observer as writer: $(cat "$T/ungranted.txt")"
[ "$(field override_writer "$T/ungranted.txt")" = refused ] && [ "$(field command_writer "$T/ungranted.txt")" = refused ] &&
  pass "secure: an identity without a publish grant cannot write hri/override or planner/command" ||
  fail "secure: an ungranted identity could create writers"
out=$("$BIN/engram-console" override forward --identity observer 2>&1); rc=$?
[ $rc = 1 ] && echo "$out" | grep -q "not granted to publish hri/override" && pass "secure: the console says which grant is missing (exit 1)" ||
  fail "secure: console with identity observer: exit $rc: $out"
stop_pipeline
unset ENGRAM_SECURITY_DIR

echo "== C. broken files: the component exits 1 naming the file"
broken() {  # NAME SETUP-COMMAND EXPECTED-TEXT
  local name=$1 setup=$2 want=$3 dir="$T/$1"
  cp -r "$T/certs" "$dir"
  (cd "$dir" && eval "$setup")
  out=$(timeout 20 "$BIN/engram-planner" --set "dds.security_dir=$dir" 2>&1); rc=$?
  if [ $rc = 1 ] && echo "$out" | grep -q -- "$want"; then
    pass "$name: exit 1: $(echo "$out" | grep -m1 security: | sed 's/^engram-planner: //')"
  else
    fail "$name: exit $rc, wanted 1 and '$want': $out"
  fi
}
broken other-ca "cp '$T/other/planner.permissions.p7s' planner.permissions.p7s" "planner.permissions.p7s fails its signature check"
broken tampered "sed -i 's/<data_protection_kind>ENCRYPT/<data_protection_kind>NONE/' governance.p7s" "governance.p7s fails its signature check"
broken no-key "rm planner.key.pem" "planner.key.pem does not exist"
broken wrong-key "cp camera.key.pem planner.key.pem" "does not belong to certificate"
broken other-ca-cert "cp '$T/other/planner.cert.pem' planner.cert.pem" "is not signed by the CA"
broken no-folder "cd / && rm -rf '$T/no-folder'" "is not a folder"

echo "$PASSES passed, $FAILS failed"
[ $FAILS = 0 ]
