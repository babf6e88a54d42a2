#!/usr/bin/env bash
# tests/fuzz/run.sh SECONDS [TARGET...]: builds the libFuzzer targets (clang,
# ASan+UBSan, in build-fuzz/) and runs each for SECONDS on a working copy of
# its corpus (tests/fuzz/corpus/<target>, the shipped config, world and launch
# files, and seeds fuzz_seeds writes). Fails on any crash, leak, timeout or
# sanitizer report, printing the reproducer's path; prints executions per
# second and in total for each target.
set -uo pipefail
SECONDS_PER=${1:?usage: tests/fuzz/run.sh SECONDS [TARGET...]}
shift
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BUILD=${ENGRAM_FUZZ_BUILD:-$ROOT/build-fuzz}
ALL=(fuzz_memory_file fuzz_config fuzz_world fuzz_launch fuzz_goal_image fuzz_samples)
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL[@]}")
command -v clang++ > /dev/null || { echo "fuzz: clang++ is missing (deploy/setup.sh installs it with ENGRAM_FUZZ_TOOLS=1)" >&2; exit 1; }

cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ -DENGRAM_FUZZ=ON > "$BUILD.configure.log" 2>&1 ||
  { tail -30 "$BUILD.configure.log"; echo "fuzz: configure failed" >&2; exit 1; }
cmake --build "$BUILD" -j 2 --target fuzzers || { echo "fuzz: build failed" >&2; exit 1; }

WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
"$BUILD/bin/fuzz_seeds" "$WORK/seeds" > /dev/null || { echo "fuzz: fuzz_seeds failed" >&2; exit 1; }
ARTIFACTS=${ENGRAM_FUZZ_ARTIFACTS:-$BUILD/artifacts}
mkdir -p "$ARTIFACTS"
seed_files() {  # shipped files a target reads
  case "$1" in
    fuzz_config) ls "$ROOT"/config/*.yaml 2>/dev/null ;;
    fuzz_world) ls "$ROOT"/config/worlds/*.yaml "$ROOT"/tests/integration/worlds/*.yaml 2>/dev/null ;;
    fuzz_launch) ls "$ROOT"/deploy/*.yaml 2>/dev/null ;;
    fuzz_goal_image) ls /usr/share/doc/opencv-doc/examples/data/{box,lena}.jpg 2>/dev/null ;;
  esac
}
FAILED=0
printf '%-18s %10s %12s %8s  %s\n' target exec/s executions corpus result
for t in "${TARGETS[@]}"; do
  corpus=$WORK/corpus/$t
  mkdir -p "$corpus"
  [ -d "$ROOT/tests/fuzz/corpus/$t" ] && cp "$ROOT/tests/fuzz/corpus/$t"/* "$corpus"/ 2>/dev/null
  [ -d "$WORK/seeds/$t" ] && cp "$WORK/seeds/$t"/* "$corpus"/
  for f in $(seed_files "$t"); do cp "$f" "$corpus/$(basename "$f")"; done
  log=$WORK/$t.log
  ASAN_OPTIONS=detect_leaks=1:new_delete_type_mismatch=0 UBSAN_OPTIONS=print_stacktrace=1 \
    "$BUILD/bin/$t" -max_total_time="$SECONDS_PER" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$ARTIFACTS/$t-" "$corpus" > "$log" 2>&1
  rc=$?
  execs=$(grep -m1 '^stat::number_of_executed_units' "$log" | awk '{print $2}')
  rate=$(grep -m1 '^stat::average_exec_per_sec' "$log" | awk '{print $2}')
  size=$(ls "$corpus" | wc -l)
  if [ $rc -eq 0 ]; then
    printf '%-18s %10s %12s %8s  %s\n' "$t" "${rate:-?}" "${execs:-?}" "$size" ok
  else
    FAILED=1
    printf '%-18s %10s %12s %8s  %s\n' "$t" "${rate:-?}" "${execs:-?}" "$size" "FAILED (exit $rc)"
    grep -E "ERROR: |SUMMARY: |runtime error|Test unit written to" "$log" | head -8
    echo "  full log: $ARTIFACTS/$t.log"
    cp "$log" "$ARTIFACTS/$t.log"
  fi
done
exit $FAILED
