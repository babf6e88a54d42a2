#!/usr/bin/env bash
# The cost of DDS Security on one hop: engram-bench dds-hop (the runtime's
# Writer/Reader between two processes) at 64 B and at frame size (640x480x3),
# without and with security (PKI-DH, Access-Permissions, AES-GCM-GMAC;
# certificates from deploy/make-certs.sh), in one run, and their ratio.
# Usage: tests/bench/security.sh [--count K] [--bin DIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
COUNT=5000 BIN=build/bin
while [ $# -gt 0 ]; do
  case $1 in
    --count) COUNT=$2; shift 2 ;;
    --bin) BIN=$2; shift 2 ;;
    *) echo "usage: $0 [--count K] [--bin DIR]" >&2; exit 2 ;;
  esac
done
CERTS=$(mktemp -d /tmp/engram-bench-certs.XXXXXX)
trap 'rm -rf "$CERTS"' EXIT
deploy/make-certs.sh "$CERTS" > /dev/null
get() { grep -oE "\"$1\": [0-9.]+" | awk '{print $2}'; }
printf "%-8s %-9s %10s %10s %10s\n" bytes security p50_us p99_us p999_us
for bytes in 64 921600; do
  off=$("$BIN/engram-bench" dds-hop --bytes $bytes --count "$COUNT" 2> /dev/null | grep '"bench"')
  on=$("$BIN/engram-bench" dds-hop --bytes $bytes --count "$COUNT" --secure "$CERTS" 2> /dev/null | grep '"bench"')
  for row in "off:$off" "on:$on"; do
    j=${row#*:}
    printf "%-8s %-9s %10s %10s %10s\n" $bytes "${row%%:*}" "$(echo "$j" | get p50_us)" "$(echo "$j" | get p99_us)" "$(echo "$j" | get p999_us)"
  done
  awk -v a="$(echo "$off" | get p50_us)" -v b="$(echo "$on" | get p50_us)" -v c="$(echo "$off" | get p99_us)" -v d="$(echo "$on" | get p99_us)" \
    -v n=$bytes 'BEGIN {printf "%-8s ratio     %9.2fx %9.2fx\n", n, b / a, d / c}'
done
