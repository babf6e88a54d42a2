#!/usr/bin/env bash
# Several simulated robots on one DDS domain, each the whole loop (sim-fast
# launch file) with its own robot.name and its own demo operator, after one
# robot alone for comparison (a benchmark; the ctest fleet_two_robots checks
# the behaviour).
#   deploy/fleet.sh [--robots N] [--headless] [--goals G] [--seed S] [--train-steps T]
#                   [--world FILE] [--profile realistic|ideal] [--report FILE]
# The report (JSON): {"single": {success_rate, e2e_us: {p50, p99}},
#   "robots": {NAME: {success_rate, foreign_writers, e2e_us: {p50, p99}}}}.
# foreign_writers: the writers of camera/frame, memory/percept,
# planner/command and actuator/state that an observer in the robot's
# partition matched beyond its own one of each (0: nothing crosses robots).
# Every robot sees the same world and goals (seed S). SCHED_FIFO 70 unless
# ENGRAM_FIFO says otherwise. Run from a built tree (build/bin).
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
N=4 GOALS=10 SEED=1 TRAIN=2000 REPORT="" WORLD="$ROOT/config/worlds/default.yaml" PROFILE=realistic
while [ $# -gt 0 ]; do
  case "$1" in
    --robots) N=${2:?}; shift ;;
    --headless) ;;  # there is no window: accepted for symmetry with demo.sh
    --goals) GOALS=${2:?}; shift ;;
    --seed) SEED=${2:?}; shift ;;
    --train-steps) TRAIN=${2:?}; shift ;;
    --world) WORLD=$(realpath "${2:?}"); shift ;;
    --profile) PROFILE=${2:?}; shift ;;
    --report) REPORT=${2:?}; shift ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *) echo "fleet: unknown option $1 (try --help)" >&2; exit 2 ;;
  esac
  shift
done
for n in "$N" "$GOALS" "$SEED" "$TRAIN"; do [[ "$n" =~ ^[0-9]+$ ]] || { echo "fleet: '$n' is not a number" >&2; exit 2; }; done
[ "$N" -ge 1 ] && [ "$N" -le 16 ] || { echo "fleet: --robots is 1 to 16" >&2; exit 2; }
[ -f "$WORLD" ] || { echo "fleet: world file $WORLD does not exist" >&2; exit 2; }
BIN=$ROOT/build/bin
for b in engram-launch engram-demo-operator engram-test-intruder; do
  [ -x "$BIN/$b" ] || { echo "fleet: $BIN/$b is missing: build first (cmake --build build)" >&2; exit 1; }
done
T=$(mktemp -d /tmp/engram-fleet.XXXXXX)
export ENGRAM_WORLD=$WORLD ENGRAM_SIM_PROFILE=$PROFILE ENGRAM_DOMAIN=${ENGRAM_DOMAIN:-43} ENGRAM_FIFO=${ENGRAM_FIFO:-70}
unset ENGRAM_ROBOT
PIDS=()
stop_all() {
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2> /dev/null; done
  for p in "${PIDS[@]}"; do wait "$p" 2> /dev/null; done
  PIDS=()
  command -v fastdds > /dev/null && fastdds shm clean > /dev/null 2>&1
}
trap 'stop_all; exit 130' INT TERM

run_robots() {  # NAME...: launches them, runs a demo operator on each, waits for all
  local ops=() r
  for r in "$@"; do
    mkdir -p "$T/$r"
    ENGRAM_ROBOT=$r ENGRAM_STATE_DIR=$T/$r "$BIN/engram-launch" deploy/sim-fast.yaml > "$T/$r/launch.log" 2>&1 &
    PIDS+=($!)
  done
  sleep 3
  for r in "$@"; do
    "$BIN/engram-demo-operator" --robot "$r" --set "world=$WORLD" --set "train_steps=$TRAIN" --set "goals=$GOALS" \
      --set "seed=$SEED" --set "sim.profile=$PROFILE" --set "report=$T/$r/report.json" > "$T/$r/operator.log" 2>&1 &
    ops+=($!)
  done
  # Halfway through training: whose writers each robot's topics match.
  sleep 20
  for r in "$@"; do
    ENGRAM_ROBOT=$r "$BIN/engram-test-intruder" --observe --seconds 1 > "$T/$r/observe.txt" 2>&1
  done
  for p in "${ops[@]}"; do wait "$p"; done
  stop_all
}

echo "== one robot alone (solo), $GOALS goals after $TRAIN training steps"
run_robots solo
robots=()
for i in $(seq 1 "$N"); do robots+=("robot$i"); done
echo "== $N robots at once: ${robots[*]}"
run_robots "${robots[@]}"

python3 - "$T" "$REPORT" solo "${robots[@]}" <<'PYEOF'
import json, sys
t, out, solo, robots = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
def load(r):
    try:
        return json.load(open(f"{t}/{r}/report.json"))
    except (OSError, ValueError):
        return None
def foreign(r):
    try:
        kv = dict(x.split("=", 1) for x in open(f"{t}/{r}/observe.txt").read().split() if "=" in x)
        return sum(max(0, int(kv[k]) - 1) for k in ("frame_writers", "percept_writers", "command_writers", "state_writers"))
    except (OSError, KeyError, ValueError):
        return None
def entry(r):
    j = load(r)
    if j is None:
        return {"success_rate": None, "foreign_writers": foreign(r), "e2e_us": None, "error": f"no report: see {t}/{r}/operator.log"}
    e = j.get("e2e_latency_us", {})
    return {"success_rate": j.get("success_rate"), "foreign_writers": foreign(r), "e2e_us": {"p50": e.get("p50"), "p99": e.get("p99")}}
s = entry(solo)
report = {"single": {"success_rate": s["success_rate"], "e2e_us": s["e2e_us"]}, "robots": {r: entry(r) for r in robots}}
text = json.dumps(report, indent=2)
print(text)
if out:
    open(out, "w").write(text + "\n")
ok = s["success_rate"] is not None and all(report["robots"][r]["success_rate"] is not None for r in robots)
sys.exit(0 if ok else 1)
PYEOF
rc=$?
[ $rc = 0 ] && rm -rf "$T" || echo "fleet: a run did not complete; logs kept in $T" >&2
exit $rc
