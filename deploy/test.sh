#!/usr/bin/env bash
# The README's test command: installs what is missing, builds with Ninja and
# runs ctest. BUILD_DIR (default build/), JOBS (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
./deploy/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-2}
WERROR=OFF
[ "${CI:-}" = true ] && WERROR=ON
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DENGRAM_WERROR=$WERROR "$@"
cmake --build "$BUILD_DIR" -j "$JOBS"
# Stale Fast DDS shared memory from a crashed run makes participants fail.
fastdds shm clean >/dev/null 2>&1 || true
ctest --test-dir "$BUILD_DIR" -j "$JOBS" --output-on-failure --timeout 300
