#!/usr/bin/env bash
# The demo: the whole robot loop in simulation as five processes over Fast DDS.
#   deploy/demo.sh [--headless] [--train-steps N] [--goals G] [--seed S] [--report FILE] [--world FILE]
#                  [--profile realistic|ideal]  (perception: realistic, the default, or exact repeats)
# Installs and builds what is missing, launches the fast simulation profile
# (deploy/sim-fast.yaml), explores to train, then a scripted operator shows
# goal images and answers help requests with one-cycle overrides. Prints as
# it goes and a summary at the end; exits 0 only when the run completed.
# Ctrl-C stops everything cleanly.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
HEADLESS=0 TRAIN=5000 GOALS=20 SEED=1 REPORT="" WORLD="$ROOT/config/worlds/default.yaml"
while [ $# -gt 0 ]; do
  case "$1" in
    --headless) HEADLESS=1 ;;
    --train-steps) TRAIN=${2:?--train-steps needs a number}; shift ;;
    --goals) GOALS=${2:?--goals needs a number}; shift ;;
    --seed) SEED=${2:?--seed needs a number}; shift ;;
    --report) REPORT=${2:?--report needs a file}; shift ;;
    --world) WORLD=$(realpath "${2:?--world needs a file}"); shift ;;
    --profile) PROFILE=${2:?--profile needs realistic or ideal}; shift
               case "$PROFILE" in realistic|ideal) ;; *) echo "demo: --profile is realistic or ideal, got $PROFILE" >&2; exit 2 ;; esac ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "demo: unknown option $1 (try --help)" >&2; exit 2 ;;
  esac
  shift
done
for n in "$TRAIN" "$GOALS" "$SEED"; do
  [[ "$n" =~ ^[0-9]+$ ]] || { echo "demo: '$n' is not a number" >&2; exit 2; }
done
[ -f "$WORLD" ] || { echo "demo: world file $WORLD does not exist" >&2; exit 2; }

echo "== engram demo: installing and building what is missing"
./deploy/setup.sh || exit 1
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo > /dev/null || exit 1
fi
cmake --build build -j 2 > /tmp/engram-demo-build.log 2>&1 || { tail -30 /tmp/engram-demo-build.log; exit 1; }

export ENGRAM_STATE_DIR=$(mktemp -d /tmp/engram-demo.XXXXXX)
export ENGRAM_WORLD="$WORLD"
export ENGRAM_SIM_PROFILE=${PROFILE:-realistic}
export ENGRAM_DOMAIN=${ENGRAM_DOMAIN:-42}
LOG="$ENGRAM_STATE_DIR/launch.log"
LAUNCH="" WATCH="" WEB=""
stop_all() {
  [ -n "$WATCH" ] && kill "$WATCH" 2>/dev/null
  [ -n "$WEB" ] && kill "$WEB" 2>/dev/null
  if [ -n "$LAUNCH" ] && kill -0 "$LAUNCH" 2>/dev/null; then
    kill -TERM "$LAUNCH"; wait "$LAUNCH" 2>/dev/null
  fi
}
trap 'echo; echo "demo: interrupted, stopping the components"; stop_all; exit 130' INT TERM

echo "== launching camera, clustering, planner, actuator (world $(basename "$WORLD"), logs in $LOG)"
build/bin/engram-launch deploy/sim-fast.yaml > "$LOG" 2>&1 &
LAUNCH=$!
if [ "$HEADLESS" = 0 ]; then
  # The web console: the robot learning, live, in a browser.
  build/bin/engram-web --set "web.port=${ENGRAM_WEB_PORT:-8080}" --set "web.url_file=$ENGRAM_STATE_DIR/url" \
    > "$ENGRAM_STATE_DIR/web.log" 2>&1 &
  WEB=$!
  for _ in $(seq 1 30); do [ -s "$ENGRAM_STATE_DIR/url" ] && break; sleep 0.1; done
  if [ -s "$ENGRAM_STATE_DIR/url" ]; then
    echo "== watch it live: open $(cat "$ENGRAM_STATE_DIR/url")"
  else
    echo "== (the web console did not start: $(tail -1 "$ENGRAM_STATE_DIR/web.log"))"
  fi
  # The console: help requests and goals as they happen.
  (sleep 2; build/bin/engram-console watch | grep --line-buffered -E '^(HELP|GOAL)' | sed -u 's/^/   console: /') &
  WATCH=$!
fi
ARGS=(--set "world=$WORLD" --set "train_steps=$TRAIN" --set "goals=$GOALS" --set "seed=$SEED" --set "sim.profile=$ENGRAM_SIM_PROFILE")
[ -n "$REPORT" ] && ARGS+=(--set "report=$REPORT")
build/bin/engram-demo-operator "${ARGS[@]}"
RC=$?
stop_all
trap - INT TERM
if [ $RC -ne 0 ]; then
  echo "demo: the run did not complete (exit $RC); the components said:" >&2
  tail -20 "$LOG" >&2
  exit $RC
fi
[ -n "$REPORT" ] && echo "report written to $REPORT"
rm -rf "$ENGRAM_STATE_DIR"
exit 0
