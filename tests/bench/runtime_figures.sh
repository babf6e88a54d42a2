#!/usr/bin/env bash
# Reproduces the runtime figures in the README: dds-hop against dds-raw
# (64 B and 921600 B), the periodic loop against cyclictest, and the SPSC
# queue; each idle and with both cores loaded by stress-ng, all --fifo 80.
# Needs root (or rtprio) for SCHED_FIFO, and stress-ng + rt-tests
# (ENGRAM_BENCH_TOOLS=1 deploy/setup.sh installs them).
# Usage: tests/bench/runtime_figures.sh [BUILD_DIR] > figures.jsonl
set -uo pipefail
B=${1:-build}/bin
COUNT=${COUNT:-5000}
SECONDS_LOOP=${SECONDS_LOOP:-20}
run_set() {
  local load=$1
  for bytes in 64 921600; do
    for mode in dds-raw dds-hop; do
      "$B/engram-bench" $mode --bytes $bytes --count $COUNT --fifo 80 2>/dev/null | sed "s/^{/{\"load\": \"$load\", /"
    done
  done
  "$B/engram-bench" loop --period-us 1000 --seconds "$SECONDS_LOOP" --fifo 80 2>/dev/null | sed "s/^{/{\"load\": \"$load\", /"
  local ct
  ct=$(cyclictest -m -p 80 -i 1000 -h 20000 -l $((SECONDS_LOOP * 1000)) -q 2>/dev/null)
  # cyclictest's histogram: percentiles of the wake-up latency in us.
  echo "$ct" | awk -v load="$load" '
    /^[0-9]+[ \t]/ { n=$1+0; c=$2+0; hist[n]=c; total+=c }
    /# Max Latencies:/ { max=$4+0 }
    END {
      p50=-1; p99=-1; p999=-1; s=0
      for (i=0; i<20000; i++) { s+=hist[i]; if (p50<0 && s>=0.5*total) p50=i; if (p99<0 && s>=0.99*total) p99=i; if (p999<0 && s>=0.999*total) p999=i }
      printf "{\"load\": \"%s\", \"bench\": \"cyclictest\", \"period_us\": 1000, \"wake_p50_us\": %d, \"wake_p99_us\": %d, \"wake_p999_us\": %d, \"wake_max_us\": %d}\n", load, p50, p99, p999, max
    }'
  "$B/engram-bench" spsc --fifo 80 2>/dev/null | sed "s/^{/{\"load\": \"$load\", /"
}
run_set idle
stress-ng --cpu 2 --timeout 600s --quiet &
STRESS=$!
sleep 1
run_set "stress-ng --cpu 2"
kill $STRESS 2>/dev/null
wait $STRESS 2>/dev/null
