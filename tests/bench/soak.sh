#!/usr/bin/env bash
# The soak: the four robot components at their default periods
# (deploy/local.yaml, sim camera and actuator), exploring, for MINUTES, with
# cyclictest at the actuator's 10 ms period alongside and optionally both
# cores loaded. Reports, as one JSON line:
#   deadline_misses {component}   after the first minute, against
#   cyclictest_overruns           wake-ups later than 10 ms in the same window
#   command_gaps                  decision_seq gaps seen by a console watching
#                                 planner/command (reliable): lost samples
#   rss_kb {component: [after 1 min, at the end]} and rss_growth_kb
#   reload                        the memory and chain saved at the stop load again
# Usage: tests/bench/soak.sh [--minutes N] [--load none|cpu2] [--fifo P] [--build DIR]
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
MIN=10; LOAD=none; FIFO=0; BUILD=$ROOT/build
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MIN=$2; shift 2 ;;
    --load) LOAD=$2; shift 2 ;;
    --fifo) FIFO=$2; shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    *) echo "usage: $0 [--minutes N] [--load none|cpu2] [--fifo P] [--build DIR]" >&2; exit 2 ;;
  esac
done
for t in cyclictest python3; do command -v $t > /dev/null || { echo "soak: $t is missing (ENGRAM_BENCH_TOOLS=1 deploy/setup.sh)" >&2; exit 1; }; done
B=$BUILD/bin
export ENGRAM_DOMAIN=$(( 130 + $$ % 9 )) ENGRAM_FIFO=$FIFO ENGRAM_STATE_DIR=$(mktemp -d)
WORK=$ENGRAM_STATE_DIR
cleanup() {
  [ -n "${WATCH:-}" ] && kill "$WATCH" 2>/dev/null
  [ -n "${LAUNCH:-}" ] && kill -TERM "$LAUNCH" 2>/dev/null && wait "$LAUNCH" 2>/dev/null
  [ -n "${STRESS:-}" ] && kill "$STRESS" 2>/dev/null && wait "$STRESS" 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
rss() { for c in camera clustering planner actuator; do
  pid=$(grep -o "started $c pid [0-9]*" "$WORK/launch.log" | tail -1 | awk '{print $4}')
  printf '%s %s\n' "$c" "$(awk '/VmRSS/ {print $2}' /proc/$pid/status 2>/dev/null || echo 0)"; done; }
fastdds shm clean > /dev/null 2>&1
[ "$LOAD" = cpu2 ] && { stress-ng --cpu 2 --quiet > /dev/null 2>&1 & STRESS=$!; }
"$B/engram-launch" "$ROOT/deploy/local.yaml" > "$WORK/launch.log" 2>&1 &
LAUNCH=$!
for i in $(seq 1 50); do "$B/engram-console" status --timeout 1 > /dev/null 2>&1 && break; sleep 0.2; done
"$B/engram-console" mode explore > /dev/null || { echo "soak: the pipeline did not start" >&2; exit 1; }
"$B/engram-console" watch --json --seconds $(( MIN * 60 + 5 )) > "$WORK/watch.json" 2>/dev/null &
WATCH=$!
sleep 60
rss > "$WORK/rss1.txt"
"$B/engram-console" status --json --timeout 3 > "$WORK/before.json"
PRIO="-m"; [ "$FIFO" -gt 0 ] && PRIO="-m -p $FIFO"
cyclictest $PRIO -i 10000 -h 10000 -D $(( (MIN - 1) * 60 )) -q > "$WORK/cyclictest.txt" 2>&1
"$B/engram-console" status --json --timeout 3 > "$WORK/after.json"
rss > "$WORK/rss2.txt"
kill "$WATCH" 2>/dev/null; WATCH=
kill -TERM "$LAUNCH"; wait "$LAUNCH" 2>/dev/null; LAUNCH=
# Reload what was saved at the stop.
"$B/engram-launch" "$ROOT/deploy/local.yaml" > "$WORK/reload.log" 2>&1 &
LAUNCH=$!
for i in $(seq 1 50); do grep -q "loaded a chain" "$WORK/reload.log" && grep -q "engram-clustering: loaded" "$WORK/reload.log" && break; sleep 0.2; done
kill -TERM "$LAUNCH"; wait "$LAUNCH" 2>/dev/null; LAUNCH=
python3 - "$WORK" "$LOAD" "$FIFO" "$MIN" <<'PY'
import json, re, sys
work, load, fifo, minutes = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
b = json.load(open(f"{work}/before.json")); a = json.load(open(f"{work}/after.json"))
misses = {c: a[c]["deadline_misses"] - b[c]["deadline_misses"] for c in a if a[c] and b.get(c)}
ct = open(f"{work}/cyclictest.txt").read()
m = re.findall(r"# Histogram Overflows:\s*(.*)", ct)
over = sum(int(x) for x in m[0].split()) if m else None
seqs = []
for line in open(f"{work}/watch.json"):
    try:
        e = json.loads(line)
    except ValueError:
        continue
    if e.get("event") == "command":
        seqs.append(e["decision"])
# A restarted planner starts its seqs at the wall clock: count gaps within runs.
gaps = sum(1 for x, y in zip(seqs, seqs[1:]) if 1 < y - x < 1000)
def rss(f):
    return {l.split()[0]: int(l.split()[1]) for l in open(f) if len(l.split()) == 2}
r1, r2 = rss(f"{work}/rss1.txt"), rss(f"{work}/rss2.txt")
log = open(f"{work}/reload.log").read()
reload = {"clustering": bool(re.search(r"engram-clustering: loaded \d+ nodes", log)), "planner": "loaded a chain" in log}
print(json.dumps({"bench": "soak", "load": load, "fifo": fifo, "minutes": minutes, "deadline_misses": misses,
                  "cyclictest_overruns": over, "commands_seen": len(seqs), "command_gaps": gaps,
                  "rss_kb": {c: [r1.get(c), r2.get(c)] for c in r1}, "rss_growth_kb": {c: r2.get(c, 0) - r1.get(c, 0) for c in r1},
                  "reload": reload}))
PY
