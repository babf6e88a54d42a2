#!/usr/bin/env bash
# The robot and the operator's laptop as two hosts on one machine: two
# network namespaces joined by a veth pair, each with a private /dev/shm, so
# Fast DDS cannot use shared memory between them and every byte crosses the
# link. The robot runs deploy/robot.yaml (with the simulated camera and body
# instead of a webcam and motors); the laptop runs the demo operator (which
# trains the robot, then shows it goal images) and engram-console (mode,
# overrides with their round trip).
#   deploy/two-hosts.sh [--headless] [--goals G] [--seed S] [--train-steps N] [--report FILE]
#                       [--secure] [--cut-link] [--overrides N] [--profile realistic|ideal] [--world FILE]
#                       [--load cpu2]
# --load cpu2: stress-ng --cpu 2 on the machine for the whole run (both hosts' cores).
# --secure: DDS Security on both hosts (certificates from deploy/make-certs.sh).
# --cut-link: afterwards, drive the robot from the laptop, take the link down
#   and measure how long the robot kept moving; bring it up and check that the
#   console reaches the robot again with nothing restarted.
# Needs root (namespaces). Everything it makes is removed on exit, Ctrl-C or
# failure. Exit 0 when the run completed (and every check passed).
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
LOAD=none HEADLESS=0 GOALS=5 SEED=1 TRAIN=3000 REPORT="" SECURE=0 CUT=0 OVERRIDES=20 PROFILE=realistic
WORLD="$ROOT/config/worlds/default.yaml"
while [ $# -gt 0 ]; do
  case "$1" in
    --headless) HEADLESS=1 ;;
    --goals) GOALS=${2:?--goals needs a number}; shift ;;
    --seed) SEED=${2:?--seed needs a number}; shift ;;
    --train-steps) TRAIN=${2:?--train-steps needs a number}; shift ;;
    --report) REPORT=${2:?--report needs a file}; shift ;;
    --secure) SECURE=1 ;;
    --cut-link) CUT=1 ;;
    --overrides) OVERRIDES=${2:?--overrides needs a number}; shift ;;
    --profile) PROFILE=${2:?--profile needs realistic or ideal}; shift ;;
    --world) WORLD=$(realpath "${2:?--world needs a file}"); shift ;;
    --load) LOAD=${2:?--load needs none or cpu2}; shift
            case "$LOAD" in none|cpu2) ;; *) echo "two-hosts: --load is none or cpu2" >&2; exit 2 ;; esac ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "two-hosts: unknown option $1 (try --help)" >&2; exit 2 ;;
  esac
  shift
done
for n in "$GOALS" "$SEED" "$TRAIN" "$OVERRIDES"; do
  [[ "$n" =~ ^[0-9]+$ ]] || { echo "two-hosts: '$n' is not a number" >&2; exit 2; }
done
[ "$(id -u)" = 0 ] || { echo "two-hosts: needs root (network and mount namespaces)" >&2; exit 2; }
command -v ip > /dev/null || { echo "two-hosts: needs iproute2 (apt-get install iproute2)" >&2; exit 2; }
BIN=${ENGRAM_BIN_DIR:-$ROOT/build/bin}
for b in engram-launch engram-console engram-demo-operator engram-camera engram-clustering engram-planner engram-actuator; do
  [ -x "$BIN/$b" ] || { echo "two-hosts: $BIN/$b is missing: build first (deploy/test.sh, or cmake --build build)" >&2; exit 2; }
done

# shellcheck source=deploy/lib/two_hosts_net.sh
. "$ROOT/deploy/lib/two_hosts_net.sh"
TAG=$$
STATE=$(mktemp -d /tmp/engram-two-hosts.XXXXXX)
ROBOT_PID="" STRESS=""
say() { [ "$HEADLESS" = 1 ] || echo "$@"; }
cleanup() {
  [ -n "$STRESS" ] && kill "$STRESS" 2> /dev/null
  if [ -n "$ROBOT_PID" ] && kill -0 "$ROBOT_PID" 2> /dev/null; then
    kill -TERM "$ROBOT_PID" 2> /dev/null
    for _ in $(seq 1 100); do kill -0 "$ROBOT_PID" 2> /dev/null || break; sleep 0.1; done
    kill -KILL "$ROBOT_PID" 2> /dev/null
  fi
  net_down  # anything still running in the namespaces, and them
  [ "${KEEP_STATE:-0}" = 1 ] || rm -rf "$STATE"
}
trap cleanup EXIT
trap 'echo "two-hosts: interrupted"; exit 130' INT TERM

if [ "$LOAD" = cpu2 ]; then
  command -v stress-ng > /dev/null || { echo "two-hosts: --load cpu2 needs stress-ng (ENGRAM_BENCH_TOOLS=1 deploy/setup.sh)" >&2; exit 2; }
  stress-ng --cpu 2 --quiet &
  STRESS=$!
fi
net_up "$TAG" || exit 1
say "== two hosts: robot $NET.1 ($NS_R), laptop $NET.2 ($NS_L), joined by $VR/$VL"

export ENGRAM_DDS_PROFILE="$ROOT/config/dds/lan.xml"
export ENGRAM_DOMAIN=${ENGRAM_DOMAIN:-42}
SEC_ROBOT="" SEC_LAPTOP=""
if [ "$SECURE" = 1 ]; then
  deploy/make-certs.sh "$STATE/certs" > /dev/null || { echo "two-hosts: making certificates failed" >&2; exit 1; }
  # As on real machines: the robot holds its components' identities, the laptop the console's.
  mkdir -p "$STATE/robot-certs" "$STATE/laptop-certs"
  cp "$STATE/certs/ca.pem" "$STATE/certs/governance.p7s" "$STATE/robot-certs/"
  cp "$STATE/certs/ca.pem" "$STATE/certs/governance.p7s" "$STATE/laptop-certs/"
  for c in camera clustering planner actuator observer; do cp "$STATE/certs/$c".* "$STATE/robot-certs/"; done
  cp "$STATE/certs/console".* "$STATE/laptop-certs/"
  SEC_ROBOT="$STATE/robot-certs" SEC_LAPTOP="$STATE/laptop-certs"
  say "== DDS Security on: identities in $STATE/certs"
fi

# A host: its namespace, a private /dev/shm, its own environment.
robot() { on_robot env ENGRAM_SECURITY_DIR="$SEC_ROBOT" ENGRAM_STATE_DIR="$STATE/robot" "$@"; }
laptop() { on_laptop env ENGRAM_SECURITY_DIR="$SEC_LAPTOP" "$@"; }
mkdir -p "$STATE/robot"
ROBOT_LOG="$STATE/robot.log"
# The fast simulation periods of deploy/sim-fast.yaml, so training takes a minute.
# (exec: $! is then the launcher itself, in the robot's namespaces)
EXEC=exec robot "$BIN"/engram-launch deploy/robot.yaml \
  --set "camera:camera.source=sim:$WORLD" --set "camera:sim.profile=$PROFILE" --set camera:loop.period_us=8000 \
  --set actuator:actuator.driver=sim --set "actuator:actuator.world=$WORLD" --set "actuator:sim.profile=$PROFILE" \
  --set actuator:loop.period_us=4000 --set clustering:loop.period_us=4000 --set clustering:memory.save_period_s=5 \
  --set planner:loop.period_us=10000 --set planner:planner.perception_timeout_s=1.0 \
  --set "*:rt.fifo_priority=${ENGRAM_FIFO:-70}" > "$ROBOT_LOG" 2>&1 &
ROBOT_PID=$!
say "== robot: deploy/robot.yaml launched (log $ROBOT_LOG)"

FAILS=0
fail() { echo "two-hosts: FAIL: $*" >&2; FAILS=$((FAILS + 1)); }
veth_bytes() { ip netns exec "$NS_R" cat "/sys/class/net/$VR/statistics/$1_bytes"; }

# The console on the laptop must see every robot component across the link.
ok=0
for _ in $(seq 1 30); do
  if laptop "$BIN"/engram-console status --timeout 2 > "$STATE/status0.txt" 2>&1; then ok=1; break; fi
  kill -0 "$ROBOT_PID" 2> /dev/null || break
done
if [ $ok = 0 ]; then
  echo "two-hosts: the laptop never saw the robot's four components; status said:" >&2
  cat "$STATE/status0.txt" >&2; tail -20 "$ROBOT_LOG" >&2
  exit 1
fi
say "== laptop sees the robot:"; [ "$HEADLESS" = 1 ] || sed 's/^/   /' "$STATE/status0.txt" | head -5
rx0=$(veth_bytes rx) tx0=$(veth_bytes tx)

# Train and show goals from the laptop (images rendered there, as a person's photos).
say "== laptop: training ($TRAIN steps), then $GOALS goals by image"
laptop "$BIN"/engram-demo-operator --set "world=$WORLD" --set "train_steps=$TRAIN" --set "goals=$GOALS" \
  --set "seed=$SEED" --set "sim.profile=$PROFILE" --set "report=$STATE/demo.json" > "$STATE/demo.log" 2>&1
DEMO_RC=$?
[ "$HEADLESS" = 1 ] || grep -E "^(goal|goals reached|end-to-end)" "$STATE/demo.log" | sed 's/^/   /' | tail -n $((GOALS + 3))
[ $DEMO_RC = 0 ] || { fail "the demo operator exited $DEMO_RC"; tail -20 "$STATE/demo.log" >&2; }

# Overrides from the laptop: each applied once; the round trip console -> planner -> actuator -> console.
say "== laptop: $OVERRIDES overrides with their round trip"
laptop "$BIN"/engram-console mode explore > /dev/null 2>&1 || fail "mode explore from the laptop"
: > "$STATE/rtt.txt"
once=0
for i in $(seq 1 "$OVERRIDES"); do
  if out=$(laptop "$BIN"/engram-console override spin_left --wait 2>&1); then
    once=$((once + 1))
    echo "$out" | grep -oE 'actuator [0-9.]+ ms' | awk '{print $2}' >> "$STATE/rtt.txt"
  else
    echo "   override $i not applied exactly once: $out"
  fi
done
[ "$once" = "$OVERRIDES" ] && say "   every override was applied exactly once" || fail "$((OVERRIDES - once)) of $OVERRIDES overrides not applied exactly once"
pct() { sort -n "$STATE/rtt.txt" | awk -v q="$1" '{v[NR]=$1} END {if (NR==0) {print "null"; exit} i=int(q*NR+0.999999); if (i<1) i=1; if (i>NR) i=NR; print v[i]}'; }
RTT50=$(pct 0.5) RTT99=$(pct 0.99)
say "   round trip: p50 $RTT50 ms, p99 $RTT99 ms"

CUT_JSON="null"
if [ "$CUT" = 1 ]; then
  say "== link cut: drive forward from the laptop, then take the link down"
  laptop "$BIN"/engram-console mode teleop > /dev/null 2>&1 || fail "mode teleop from the laptop"
  # The watcher joins the robot's own namespaces (network and /dev/shm), as a
  # process on the robot would.
  nsenter -t "$ROBOT_PID" -m -n env ENGRAM_SECURITY_DIR="$SEC_ROBOT" ENGRAM_IDENTITY=observer \
    "$BIN/engram-console" watch --json --seconds 10 > "$STATE/watch.json" 2> "$STATE/watch.err" &
  WATCH=$!
  sleep 1.5
  # The drive ends during the cut: whatever moves the robot after the link
  # returns would be an override queued while it was down, applied late.
  # It drives 3 s from when it matched the planner (m s after it started);
  # the cut begins 2.5 s after the start and lasts 3.5 s, so the last
  # override queued is at least 3 - m s old when the link returns: over the
  # planner's 0.5 s lateness bound for any m that leaves moving commands
  # before the cut (m < 2.5 s). (A 4 s drive and a 3 s cut left only
  # 1 - m s, and under load a few overrides were less than 0.5 s late.)
  laptop "$BIN"/engram-console drive forward --seconds 3 --rate 20 > /dev/null 2>&1 &
  DRIVE=$!
  sleep 2.5
  T_CUT=$(date +%s%3N)
  link_down
  sleep 3.5
  T_UP=$(date +%s%3N)
  link_up
  wait "$DRIVE" 2> /dev/null
  wait "$WATCH" 2> /dev/null
  # Moving commands from the laptop: before the cut, during it (after the
  # watchdog's 0.5 s and one cycle there must be none), and after it.
  times() { grep '"event": "command"' "$STATE/watch.json" | grep '"source": "operator"' | grep -v '"action": "stop"' |
            grep -oE '"t_ms": [0-9]+' | awk '{print $2}'; }
  before=$(times | awk -v t="$T_CUT" '$1 < t' | grep -c .)
  during=$(times | awk -v a="$((T_CUT + 510))" -v b="$T_UP" '$1 >= a && $1 < b' | grep -c .)
  last=$(times | awk -v a="$T_CUT" -v b="$T_UP" '$1 >= a && $1 < b' | tail -1)
  after=$(times | awk -v t="$T_UP" '$1 >= t' | grep -c .)
  AFTER=0; [ -n "$last" ] && AFTER=$((last - T_CUT))
  say "   moving commands from the laptop: $before before the cut, the last $AFTER ms after it, $during later in the cut, $after (stale) after the link came back"
  [ "$before" -gt 0 ] || fail "no moving commands from the laptop were seen on the robot before the cut"
  [ "$during" = 0 ] || fail "the robot moved on during the cut ($during commands after the watchdog's 0.5 s + one cycle)"
  [ "$after" = 0 ] || fail "$after overrides queued during the cut moved the robot after the link came back"
  # Restored: the console reaches the robot again, nothing restarted.
  sleep 1
  if laptop "$BIN"/engram-console override spin_left --wait --timeout 10 > "$STATE/reconnect.txt" 2>&1; then
    say "   link restored: $(cat "$STATE/reconnect.txt")"
    RECON=true
  else
    RECON=false
    fail "after the link came back the console could not reach the robot: $(cat "$STATE/reconnect.txt")"
  fi
  # A component that exits 4 asked for a new participant (a link stayed
  # silent after its reader was recreated): healing, not a crash.
  restarts=$(( $(grep -c "restarting" "$ROBOT_LOG") - $(grep -c "exited with code 4" "$ROBOT_LOG") ))
  [ "$restarts" -le 0 ] && restarts=0
  [ "$restarts" = 0 ] || fail "$restarts robot components restarted"
  CUT_JSON="{\"moving_before\": $before, \"last_moving_after_cut_ms\": $AFTER, \"moving_during_cut\": $during, \"moving_after_restore\": $after, \"reconnected\": $RECON, \"restarts\": $restarts}"
fi

rx1=$(veth_bytes rx) tx1=$(veth_bytes tx)
RX=$((rx1 - rx0)) TX=$((tx1 - tx0))
say "== veth (robot side): received $RX bytes from the laptop, sent $TX bytes to it"
kill -0 "$ROBOT_PID" 2> /dev/null || fail "the robot's launcher died"
DEMO_JSON=$(cat "$STATE/demo.json" 2> /dev/null || echo null)
# Links the robot's components healed (engram/runtime/link_health.hpp).
HEALS=$(grep -c "recreating the reader" "$ROBOT_LOG") HEAL_RESTARTS=$(grep -c "exited with code 4" "$ROBOT_LOG")
[ "$HEALS" = 0 ] || say "== links healed on the robot: $HEALS reader(s) recreated, $HEAL_RESTARTS component(s) started again for a new participant"
JSON="{\"secure\": $([ $SECURE = 1 ] && echo true || echo false), \"load\": \"$LOAD\", \"goals\": $GOALS, \"seed\": $SEED, \"demo\": $DEMO_JSON, \
\"overrides\": $OVERRIDES, \"overrides_applied_once\": $once, \"override_round_trip_ms\": {\"p50\": $RTT50, \"p99\": $RTT99}, \
\"veth_bytes\": {\"robot_rx\": $RX, \"robot_tx\": $TX}, \"link_cut\": $CUT_JSON, \"link_heals\": {\"readers\": $HEALS, \"restarts\": $HEAL_RESTARTS}, \"failures\": $FAILS}"
if [ -n "$REPORT" ]; then echo "$JSON" > "$REPORT"; say "report written to $REPORT"; fi
[ "$HEADLESS" = 1 ] && echo "$JSON"
if [ $FAILS -gt 0 ]; then
  echo "two-hosts: $FAILS check(s) failed; robot log tail:" >&2
  tail -15 "$ROBOT_LOG" >&2
  exit 1
fi
exit 0
