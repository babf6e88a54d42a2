#!/usr/bin/env bash
# docs/config.md is what the programs say their keys are (--help-keys).
# Usage: test_config_reference.sh BIN_DIR SOURCE_DIR
set -euo pipefail
BIN=$1 SRC=$2
if ! diff -u "$SRC/docs/config.md" <(bash "$SRC/deploy/config-reference.sh" "$BIN") > /tmp/config_reference.$$.diff; then
  head -40 /tmp/config_reference.$$.diff
  echo "FAIL: docs/config.md is out of date: cmake --build build --target config_reference rewrites it"
  rm -f /tmp/config_reference.$$.diff
  exit 1
fi
rm -f /tmp/config_reference.$$.diff
grep -q '| `camera.source` |' "$SRC/docs/config.md" || { echo "FAIL: docs/config.md lacks camera.source"; exit 1; }
echo PASS
