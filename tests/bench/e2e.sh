#!/usr/bin/env bash
# engram-bench e2e: the four robot components on the sim camera (deploy/
# sim-fast.yaml, exploring) for SECONDS, optionally with both cores loaded by
# stress-ng and SCHED_FIFO, with cyclictest at the clustering's period and
# priority alongside. Prints one JSON line:
#   e2e_us {p50, p99, max}        frame capture -> command applied (actuator)
#   hops {name: {p50, p99}}       per hop (msg::HOPS)
#   deadline_misses {component}   during the measured window
#   cyclictest_overruns           cyclictest wake-ups later than one period, same window
#   raw_hop_p99_us {frame, command}  Fast DDS one-way, under the same load, just after
#   ratio = e2e p99 / (raw frame p99 + 2 raw command p99 + exec p99 of clustering, planner, actuator)
# Usage: tests/bench/e2e.sh [--seconds N] [--load none|cpu2] [--fifo P] [--build DIR]
# Needs stress-ng, rt-tests and python3 (ENGRAM_BENCH_TOOLS=1 deploy/setup.sh), root for --fifo.
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
SECS=30; LOAD=none; FIFO=0; BUILD=$ROOT/build
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) SECS=$2; shift 2 ;;
    --load) LOAD=$2; shift 2 ;;
    --fifo) FIFO=$2; shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    *) echo "usage: $0 [--seconds N] [--load none|cpu2] [--fifo P] [--build DIR]" >&2; exit 2 ;;
  esac
done
case "$LOAD" in none|cpu2) ;; *) echo "e2e: --load takes none or cpu2" >&2; exit 2 ;; esac
for t in cyclictest python3; do command -v $t > /dev/null || { echo "e2e: $t is missing (ENGRAM_BENCH_TOOLS=1 deploy/setup.sh)" >&2; exit 1; }; done
[ "$LOAD" = cpu2 ] && { command -v stress-ng > /dev/null || { echo "e2e: stress-ng is missing" >&2; exit 1; }; }
B=$BUILD/bin
export ENGRAM_DOMAIN=$(( 100 + $$ % 30 )) ENGRAM_FIFO=$FIFO ENGRAM_STATE_DIR=$(mktemp -d)
WORK=$ENGRAM_STATE_DIR
cleanup() {
  [ -n "${LAUNCH:-}" ] && kill -TERM "$LAUNCH" 2>/dev/null && wait "$LAUNCH" 2>/dev/null
  [ -n "${STRESS:-}" ] && kill "$STRESS" 2>/dev/null && wait "$STRESS" 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
fastdds shm clean > /dev/null 2>&1
[ "$LOAD" = cpu2 ] && { stress-ng --cpu 2 --quiet > /dev/null 2>&1 & STRESS=$!; }
"$B/engram-launch" "$ROOT/deploy/sim-fast.yaml" > "$WORK/launch.log" 2>&1 &
LAUNCH=$!
for i in $(seq 1 50); do "$B/engram-console" status --timeout 1 > /dev/null 2>&1 && break; sleep 0.2; done
"$B/engram-console" mode explore > /dev/null || { echo "e2e: the pipeline did not start" >&2; tail "$WORK/launch.log" >&2; exit 1; }
sleep 2
"$B/engram-console" status --json --timeout 2 > "$WORK/before.json"
PRIO_ARGS="-m"; [ "$FIFO" -gt 0 ] && PRIO_ARGS="-m -p $FIFO"
# Histogram up to one clustering period (4000 us): what overflows is an overrun.
cyclictest $PRIO_ARGS -i 4000 -h 4000 -D "$SECS" -q > "$WORK/cyclictest.txt" 2>&1
"$B/engram-console" status --json --timeout 2 > "$WORK/after.json"
kill -TERM "$LAUNCH"; wait "$LAUNCH" 2>/dev/null; LAUNCH=
"$B/engram-bench" dds-raw --bytes 921600 --count 1000 --fifo "$FIFO" > "$WORK/raw_frame.json" 2>/dev/null
"$B/engram-bench" dds-raw --bytes 64 --count 2000 --fifo "$FIFO" > "$WORK/raw_cmd.json" 2>/dev/null
python3 - "$WORK" "$LOAD" "$FIFO" "$SECS" <<'PY'
import json, re, sys
work, load, fifo, secs = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
before = json.load(open(f"{work}/before.json")); after = json.load(open(f"{work}/after.json"))
ct = open(f"{work}/cyclictest.txt").read()
over = sum(int(x) for x in re.findall(r"# Histogram Overflows:\s*(.*)", ct)[0].split()) if "Histogram Overflows" in ct else None
raw_f = json.load(open(f"{work}/raw_frame.json")); raw_c = json.load(open(f"{work}/raw_cmd.json"))
act = after["actuator"]
names = ["capture_to_clustering", "clustering", "percept_to_planner", "planner", "decision_to_actuator"]
hops = {n: h for n, h in zip(names, act["hops_us"])}
misses = {c: after[c]["deadline_misses"] - before[c]["deadline_misses"] for c in after if after[c] and before.get(c)}
denom = raw_f["p99_us"] + 2 * raw_c["p99_us"] + sum(after[c]["exec_p99_us"] for c in ("clustering", "planner", "actuator"))
out = {"bench": "e2e", "load": load, "fifo": fifo, "seconds": secs,
       "e2e_us": {k: act["e2e_us"][k] for k in ("p50", "p99", "max")}, "e2e_count": act["e2e_us"]["count"],
       "hops": hops, "deadline_misses": misses, "cyclictest_overruns": over,
       "exec_p99_us": {c: after[c]["exec_p99_us"] for c in after if after[c]},
       "raw_hop_p99_us": {"frame": raw_f["p99_us"], "command": raw_c["p99_us"]},
       "ratio": round(act["e2e_us"]["p99"] / denom, 3) if denom > 0 else None}
print(json.dumps(out))
PY
