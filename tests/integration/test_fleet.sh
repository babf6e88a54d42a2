#!/usr/bin/env bash
# Two robots on one DDS domain (ctest label "fleet"), each the whole sim
# pipeline under engram-launch with its own robot.name (ENGRAM_ROBOT):
#  1. engram-console robots: none before they start; both, each with its
#     four components, after; --json is valid JSON;
#  2. a console given no robot lists both and exits 2; --robot naming an
#     absent robot exits 2 naming the robots there;
#  3. neither reads the other's topics: an observer in each robot's
#     partition matches one camera, one clustering, one planner and one
#     actuator writer, and each actuator one planner/command writer;
#  4. a console with --robot A moves only A: A's commands show the
#     operator's overrides, B's none; and the reverse;
#  5. with DDS Security on (deploy/make-certs.sh --robots alpha,beta: each
#     robot its own identities, granted only its partition; --secure or
#     ENGRAM_FLEET_SECURE=1): 1, 3 and 4 again, and robot alpha's planner
#     identity cannot command beta, and an operator granted only alpha
#     commands alpha and is refused beta.
# Usage: test_fleet.sh BIN_DIR SOURCE_DIR [--secure]
set -uo pipefail
BIN=${1:?usage: test_fleet.sh BIN_DIR SOURCE_DIR [--secure]}
SRC=${2:?}
SECURE=${ENGRAM_FLEET_SECURE:-0}
[ "${3:-}" = --secure ] && SECURE=1
T=$(mktemp -d /tmp/engram-fleet.XXXXXX)
export ENGRAM_DOMAIN=$(( SECURE == 1 ? 228 : 227 )) ENGRAM_FIFO=0 ENGRAM_SIM_PROFILE=ideal
export ENGRAM_WORLD=$SRC/config/worlds/default.yaml
unset ENGRAM_ROBOT ENGRAM_SECURITY_DIR ENGRAM_IDENTITY
. "$SRC/tests/integration/robots_lib.sh"

if [ "$SECURE" = 1 ]; then
  command -v openssl > /dev/null || { echo "SKIP: openssl is not installed"; exit 77; }
  "$SRC/deploy/make-certs.sh" "$T/certs" --robots alpha,beta --operator op_alpha:alpha > /dev/null ||
    { echo "FAIL: make-certs.sh"; exit 1; }
  export ENGRAM_SECURITY_DIR=$T/certs  # the console's and the observer's; each robot its own folder
  echo "== DDS Security on ($T/certs)"
fi
# Discovery with security takes a handshake per participant: longer waits.
WAIT=$([ "$SECURE" = 1 ] && echo 8 || echo 3)

echo "== 1. engram-console robots"
out=$(con robots --timeout 1)
[ "$out" = "no robots on DDS domain $ENGRAM_DOMAIN (none seen within 1.0 s)" ] && pass "none before they start: $out" ||
  fail "before any robot: '$out'"
for r in alpha beta; do start_robot $r ${ENGRAM_SECURITY_DIR:+$ENGRAM_SECURITY_DIR/$r}; done
for _ in $(seq 1 30); do
  con robots --json --timeout "$WAIT" > "$T/robots.json" 2> "$T/robots.err"
  python3 - "$T/robots.json" <<'EOF' && break
import json, sys
rs = json.load(open(sys.argv[1]))
ok = sorted(r["name"] for r in rs) == ["alpha", "beta"] and all(
    len(r["programs"]) == 4 and all(h.startswith("ok") for h in r["health"].values()) for r in rs)
sys.exit(0 if ok else 1)
EOF
  sleep 1
done
python3 -c "import json,sys; json.load(open(sys.argv[1]))" "$T/robots.json" 2> /dev/null && pass "robots --json is JSON" ||
  fail "robots --json: $(cat "$T/robots.json")"
n=$(python3 -c "
import json, sys
rs = json.load(open(sys.argv[1]))
print(sum(1 for r in rs if r['name'] in ('alpha', 'beta') and len(r['programs']) == 4 and all(h.startswith('ok') for h in r['health'].values())))" \
  "$T/robots.json" 2> /dev/null)
[ "${n:-0}" = 2 ] && pass "both robots listed, each with its four components healthy" ||
  fail "robots: $(cat "$T/robots.json") $(cat "$T/robots.err")"
con robots --timeout "$WAIT" | sed 's/^/   /'
if [ "$SECURE" = 1 ]; then
  # Fast DDS 2.9.1 leaves about one secure start in ten with a participant
  # that discovery never completes with (issue 32: not healed yet, since
  # neither side of the link knows the other is there). The isolation this
  # test checks does not depend on it: such a robot is started once more,
  # and the test says so.
  for r in alpha beta; do
    heard=0
    for _ in 1 2; do  # a secure match can also be late: twice before starting again
      con status --robot $r --timeout $WAIT > "$T/first.$r" 2>&1
      grep -q "(1 planner/command writers)" "$T/first.$r" && { heard=1; break; }
    done
    [ $heard = 1 ] && continue
    echo "   NOTE: $r's actuator matched no planner after a secure start ($(grep -o 'actuator.*' "$T/first.$r" | head -1)); starting $r again"
    stop_robot $r
    shm_clean
    start_robot $r "$ENGRAM_SECURITY_DIR/$r"
    for _ in $(seq 1 20); do
      con status --robot $r --timeout $WAIT 2>&1 | grep -q "(1 planner/command writers)" && break
      sleep 1
    done
  done
fi

echo "== 2. which robot"
if [ "$SECURE" = 0 ]; then  # (the same with security: not run again)
con status --timeout 2 > "$T/none.out" 2> "$T/none.err"; rc=$?
[ $rc = 2 ] && grep -q "2 robots on DDS domain $ENGRAM_DOMAIN: alpha (.*), beta (.*); name one with --robot" "$T/none.err" &&
  pass "no --robot with two robots: exit 2, both listed" || fail "no --robot with two robots: exit $rc, $(cat "$T/none.err")"
con status --robot gamma > /dev/null 2> "$T/absent.err"; rc=$?
[ $rc = 2 ] && grep -q "no robot 'gamma' on DDS domain $ENGRAM_DOMAIN (robots there: alpha" "$T/absent.err" &&
  pass "--robot gamma (absent): exit 2, $(cat "$T/absent.err")" || fail "--robot gamma: exit $rc, $(cat "$T/absent.err")"
con status --robot 9lives > /dev/null 2> "$T/bad.err"; rc=$?
[ $rc = 2 ] && grep -q "must start with a letter" "$T/bad.err" && pass "--robot 9lives: exit 2, the name is refused" ||
  fail "--robot 9lives: exit $rc, $(cat "$T/bad.err")"
fi

echo "== 3. neither robot reads the other's topics"
OBS=()
for r in alpha beta; do
  ENGRAM_ROBOT=$r ENGRAM_IDENTITY=observer "$BIN/engram-test-intruder" --observe --ready "$T/ready.$r" --match-timeout 20 --seconds 2 \
    > "$T/obs.$r" 2>&1 &
  OBS+=($!)
done
wait "${OBS[@]}"
for r in alpha beta; do
  echo "   $r: $(cat "$T/obs.$r")"
  w="$(field frame_writers "$T/obs.$r") $(field percept_writers "$T/obs.$r") $(field command_writers "$T/obs.$r") $(field state_writers "$T/obs.$r")"
  # With security a link can start matched late or silent (Fast DDS 2.9.1,
  # issue 32): then 0 of a kind; what must never be is a second robot's.
  want="1 1 1 1"
  [ "$SECURE" = 1 ] && ! [[ $w =~ [2-9] ]] && want=$w
  [ "$w" = "$want" ] && pass "$r: one camera, clustering, planner and actuator writer at most (matched: $w)" ||
    fail "$r: writers of frame, percept, command, state: $w (two robots' would be 2)"
  [ "$(field frames "$T/obs.$r")" -gt 0 ] 2> /dev/null && pass "$r: its frames arrive" || fail "$r: no frames"
  # Each console call is a new participant: with security, its own start
  # can be the silent one (Fast DDS 2.9.1, issue 32), so it asks twice.
  for _ in 1 $([ "$SECURE" = 1 ] && echo 2); do
    con status --robot $r --timeout $WAIT > "$T/status.$r" 2>&1
    grep -q "(1 planner/command writers)" "$T/status.$r" && break
  done
  grep -q "(1 planner/command writers)" "$T/status.$r" && pass "$r: its actuator hears one planner" ||
    fail "$r: $(grep actuator "$T/status.$r")"
done

echo "== 4. --robot A moves only A"
for r in alpha beta; do con mode teleop --robot $r > /dev/null || fail "mode teleop on $r"; done
for target in alpha beta; do
  other=$([ $target = alpha ] && echo beta || echo alpha)
  con watch --robot $target --json --seconds $((WAIT + 6)) > "$T/watch.$target" 2> /dev/null &
  WT=$!
  con watch --robot $other --json --seconds $((WAIT + 6)) > "$T/watch.$other" 2> /dev/null &
  WO=$!
  sleep $((WAIT))
  ok=0
  for a in spin_left spin_right spin_left; do
    con override $a --robot $target --wait > /dev/null 2>> "$T/override.err" && ok=$((ok+1))
  done
  wait $WT $WO
  mt=$(grep -c '"source": "operator"' "$T/watch.$target")
  mo=$(grep -c '"source": "operator"' "$T/watch.$other")
  ct=$(grep -c '"event": "command"' "$T/watch.$target")
  co=$(grep -c '"event": "command"' "$T/watch.$other")
  # With security a link that starts silent can lose an override's round
  # trip (issue 32); what this test holds is where the overrides go.
  # --wait confirms on the target's own planner/command and actuator/state;
  # the watch is a link of its own, which with security may start silent.
  need=$([ "$SECURE" = 1 ] && echo 1 || echo 3)
  seen=$([ "$SECURE" = 1 ] && echo 0 || echo $ok)
  [ $ok -ge $need ] && [ "$mt" -ge $seen ] && pass "--robot $target: $ok of 3 overrides confirmed, $mt operator commands on $target" ||
    fail "--robot $target: $ok of 3 overrides confirmed, $mt operator commands on $target: $(tail -n 3 "$T/override.err")"
  if [ "$SECURE" = 1 ] && [ "$co" = 0 ]; then
    echo "   (not known for $other: its watch's link stayed silent, the Fast DDS 2.9.1 secure-start issue; section 6 holds it)"
  else
    [ "$co" -gt 0 ] && [ "$mo" = 0 ] && pass "$other obeyed none of them ($co commands of its own, 0 operator's)" ||
      fail "$other: $mo operator commands of $co (the watch saw ${co} commands)"
  fi
done

if [ "$SECURE" = 1 ]; then
  echo "== 6. each robot's identities hold only in its partition"
  ENGRAM_SECURITY_DIR=$T/certs/alpha ENGRAM_IDENTITY=planner ENGRAM_ROBOT=beta \
    "$BIN/engram-test-intruder" --commands forward,forward > "$T/cross.out" 2> "$T/cross.err"; rc=$?
  [ $rc != 0 ] && grep -q "identity 'planner' is not granted to publish planner/command in partition 'beta'" "$T/cross.err" &&
    pass "alpha's planner cannot command beta: $(cat "$T/cross.err")" || fail "alpha's planner on beta: exit $rc, $(cat "$T/cross.out" "$T/cross.err")"
  con override spin_left --robot alpha --identity op_alpha --wait > "$T/op.out" 2>&1 &&
    pass "op_alpha commands alpha: $(tail -n 1 "$T/op.out")" || fail "op_alpha on alpha: $(cat "$T/op.out")"
  con override spin_left --robot beta --identity op_alpha > "$T/op2.out" 2>&1; rc=$?
  [ $rc != 0 ] && grep -q "not granted .* in partition 'beta'" "$T/op2.out" && pass "op_alpha is refused beta: $(cat "$T/op2.out")" ||
    fail "op_alpha on beta: exit $rc, $(cat "$T/op2.out")"
fi

echo "passes=$PASSES fails=$FAILS"
[ $FAILS = 0 ]
