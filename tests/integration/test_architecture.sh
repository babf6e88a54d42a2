#!/usr/bin/env bash
# The picture of processes and topics cannot drift: docs/architecture.dot is
# what engram-topology draws from topics.hpp, the declarations match what
# each program's sources open, and docs/architecture.svg shows every topic.
# Usage: test_architecture.sh BIN_DIR SOURCE_DIR
set -euo pipefail
BIN=$1 SRC=$2
"$BIN/engram-topology" --check "$SRC"
if ! diff -u "$SRC/docs/architecture.dot" <("$BIN/engram-topology" --dot); then
  echo "FAIL: docs/architecture.dot is out of date: cmake --build build --target architecture rewrites it (and the SVG)"
  exit 1
fi
missing=0
for t in $(grep -o 'label="[a-z_/]*' "$SRC/docs/architecture.dot" | cut -d'"' -f2); do
  grep -q ">$t<" "$SRC/docs/architecture.svg" || { echo "FAIL: docs/architecture.svg does not show $t"; missing=1; }
done
[[ $missing -eq 0 ]] || { echo "cmake --build build --target architecture re-renders it"; exit 1; }
echo PASS
