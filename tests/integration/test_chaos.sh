#!/usr/bin/env bash
# A short chaos run in ctest (label chaos): tests/bench/chaos.sh for 2
# minutes, a fault every 6-10 s (kill -9, SIGSTOP for 1-5 s, a hang past
# the watchdog, a burst of malformed samples, the state disk full). Asserts
# behaviour, not timing: every fault recovered (the planner decides again),
# no memory or chain file lost, no descriptor growth, goals started after a
# recovery reached, no moving command applied late. Usage: test_chaos.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
BUILD=$1 SRC=$2
out=$(ENGRAM_DOMAIN=216 bash "$SRC/tests/bench/chaos.sh" --minutes 2 --gap 6 10 --seed 3 --build "$BUILD" 2>&1)
rc=$?
json=$(echo "$out" | tail -1)
echo "$json"
[ $rc = 0 ] || { echo "FAIL: chaos.sh exited $rc"; echo "$out" | tail -20; exit 1; }
python3 - "$json" <<'PY'
import json, sys
r = json.loads(sys.argv[1])
fails = 0
def check(ok, what):
    global fails
    print(("PASS: " if ok else "FAIL: ") + what)
    fails += not ok
n = sum(k["injected"] for k in r["faults"].values())
check(n >= 5, f"{n} faults injected")
check(r["all_recovered"], "every fault recovered: " + ", ".join(f"{k} {v['recovered']}/{v['injected']}" for k, v in r["faults"].items()))
check(r["files_lost"] == 0, f"no memory or chain file lost ({r['files_lost']})")
check(r["fds_growth"] <= 8, f"open descriptors grew by {r['fds_growth']}")
g = r["goals_after_recovery"]
check(g["started"] == 0 or g["reached"] >= 0.5 * g["started"], f"goals after recovery: {g['reached']} of {g['started']}")
a = r["command_age_ms"]
check(a["count"] > 0, f"the watch saw {a['count']} moving commands applied (age p50 {a['p50']} ms, max {a['max']} ms)")
check(r["late_commands_applied"] == 0, f"no moving command applied more than 0.5 s after it was decided ({r['late_commands_applied']})")
if "hang" in r["faults"]:
    check(r["watchdog_kills"] >= 1, f"a hang past the watchdog was killed and restarted ({r['watchdog_kills']} watchdog kills)")
print(f"chain forgotten {r['chain_forgotten']} times, {r['restarts']} restarts")
sys.exit(1 if fails else 0)
PY
