#!/usr/bin/env bash
# cmake --install into a fresh prefix; the installed engram-eval finds its
# default world and configs under PREFIX/share/engram (ENGRAM_CONFIG_DIR),
# without the source tree, and runs (ctest label "install").
# Usage: test_install.sh BUILD_DIR
set -uo pipefail
BUILD=$1
P=$(mktemp -d /tmp/engram-install.XXXXXX)
trap 'rm -rf "$P"' EXIT
cmake --install "$BUILD" --prefix "$P" > "$P.log" 2>&1 || { echo "FAIL: cmake --install: $(tail -5 "$P.log")"; exit 1; }
rm -f "$P.log"
FAILS=0
for b in engram-camera engram-clustering engram-planner engram-actuator engram-console engram-launch engram-eval engram-web engram-record engram-ros2-bridge; do
  [ -x "$P/bin/$b" ] || { echo "FAIL: $b not installed"; FAILS=1; }
done
for f in config/dds/local.xml config/dds/lan.xml config/worlds/default.yaml config/planner.yaml make-certs.sh; do
  [ -e "$P/share/engram/$f" ] || { echo "FAIL: share/engram/$f not installed"; FAILS=1; }
done
U=$P/lib/systemd/system
for u in engram-robot.target engram-operator.target engram-camera.service engram-clustering.service engram-planner.service \
         engram-actuator.service engram-web.service; do
  [ -f "$U/$u" ] || { echo "FAIL: $u not installed"; FAILS=1; }
done
grep -q "^ExecStart=$P/bin/engram-planner --config $P/share/engram/config/planner.yaml" "$U/engram-planner.service" &&
  echo "PASS: the installed units name the installed binaries and configs" || { echo "FAIL: engram-planner.service: $(grep ExecStart "$U/engram-planner.service")"; FAILS=1; }
if command -v systemd-analyze > /dev/null; then
  # Any complaint fails: an unknown key is only a warning to systemd.
  v=$(systemd-analyze verify "$U"/engram-*.service "$U"/engram-*.target 2>&1); rc=$?
  [ $rc = 0 ] && [ -z "$v" ] && echo "PASS: systemd-analyze verify passes on the installed units" ||
    { echo "FAIL: systemd-analyze verify (exit $rc): $v"; FAILS=1; }
else
  echo "NOTE: systemd-analyze not installed: the units were not verified"
fi
export ENGRAM_CONFIG_DIR=$P/share/engram
"$P/bin/engram-eval" --help | grep "default: $P/share/engram/config/worlds/default.yaml" > /dev/null &&
  echo "PASS: the installed engram-eval's default world is the installed one" || { echo "FAIL: default world not under $P"; FAILS=1; }
out=$("$P/bin/engram-eval" --set train_steps=300 --set goals=2 --set sim.profile=ideal 2>&1) &&
  echo "PASS: the installed engram-eval runs: $(echo "$out" | grep -m1 'goals reached')" || { echo "FAIL: engram-eval: $out"; FAILS=1; }
exit $FAILS
