#!/usr/bin/env bash
# The chaos soak: the simulated pipeline (deploy/sim-fast.yaml under
# engram-launch, which restarts what dies and kills what stops petting its
# watchdog) while the demo operator explores and then gives goals. Every
# GAP_MIN..GAP_MAX seconds, chosen with the seed, one fault:
#   kill9      kill -9 of a robot component (camera, clustering, planner, actuator)
#   stop       SIGSTOP of a component for 1-5 s, then SIGCONT
#   hang       SIGSTOP for longer than the watchdog (12 s): engram-launch must kill and restart it
#   hostile    a burst of malformed and oversized samples (engram-test-hostile)
#   diskfull   the state disk (a 64 MB tmpfs; root only) full for 10 s
#   rogue      with --secure: a participant without credentials reads and
#              commands for 5 s (engram-test-intruder); nothing it sends may act
#   linkcut    with --two-hosts: the link down for 1-10 s
# --secure runs every process with DDS Security (identities from
# deploy/make-certs.sh; the operator and the console as "console").
# --two-hosts (root): the robot's components in a network namespace of their
# own, the operator, the console's watch and the attackers in another, joined
# by a veth pair (deploy/lib/two_hosts_net.sh), as deploy/two-hosts.sh.
# Recovery is the time from the end of a fault until the planner decides
# again (a planner/command after it). The last line of output is one JSON
# object: faults {kind: {injected, recovered, recovery_s {p50, p99}}},
# chain_forgotten (times a restarted planner forgot its chain),
# chain_rolled_back (times the chain went back to a restarted clustering's
# memory file instead), restarts,
# watchdog_kills, files_lost (memory or chain file that does not load
# after the run), rss_growth_pct, fds_growth, shm_growth (second half
# against the first), goals_after_recovery {started, reached} (goals started
# at least 5 s after a fault ended), late_commands_applied (moving commands
# the actuator applied more than 0.5 s after the planner decided them, from
# the console's watch: its commands' decided_ms against the actuator's
# applied_ms) with command_age_ms {p50, p99, max}, secure, two_hosts.
# Usage: tests/bench/chaos.sh [--minutes M] [--seed S] [--load none|cpu2] [--secure] [--two-hosts]
#          [--gap MIN MAX] [--fifo P] [--build DIR] [--kinds kill9,stop,hang,hostile,diskfull]
set -uo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
MIN=30; SEED=1; LOAD=none; GAP_MIN=20; GAP_MAX=60; FIFO=0; BUILD=$ROOT/build; KINDS=kill9,stop,hang,hostile,diskfull; SECURE=0; TWO=0
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) MIN=$2; shift 2 ;;
    --seed) SEED=$2; shift 2 ;;
    --load) LOAD=$2; shift 2 ;;
    --gap) GAP_MIN=$2; GAP_MAX=$3; shift 3 ;;
    --fifo) FIFO=$2; shift 2 ;;
    --build) BUILD=$2; shift 2 ;;
    --kinds) KINDS=$2; shift 2 ;;
    --secure) SECURE=1; shift ;;
    --two-hosts) TWO=1; shift ;;
    *) echo "usage: $0 [--minutes M] [--seed S] [--load none|cpu2] [--gap MIN MAX] [--fifo P] [--build DIR] [--kinds LIST]" >&2; exit 2 ;;
  esac
done
command -v python3 > /dev/null || { echo "chaos: python3 is missing" >&2; exit 1; }
[ "$LOAD" = none ] || [ "$LOAD" = cpu2 ] || { echo "chaos: --load is none or cpu2" >&2; exit 2; }
[ "$LOAD" = cpu2 ] && ! command -v stress-ng > /dev/null && { echo "chaos: --load cpu2 needs stress-ng (ENGRAM_BENCH_TOOLS=1 deploy/setup.sh)" >&2; exit 1; }
B=$BUILD/bin
for b in engram-launch engram-console engram-demo-operator engram-test-hostile engram-test-intruder; do
  [ -x "$B/$b" ] || { echo "chaos: $B/$b is missing (build first)" >&2; exit 1; }
done
W=$(mktemp -d /tmp/engram-chaos.XXXXXX)
export ENGRAM_DOMAIN=${ENGRAM_DOMAIN:-$(( 150 + $$ % 9 ))} ENGRAM_FIFO=$FIFO ENGRAM_STATE_DIR=$W/state
mkdir -p "$ENGRAM_STATE_DIR"
# The state disk, small enough to fill: a tmpfs (root only); else no diskfull faults.
TMPFS=0
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=64m engram-chaos "$ENGRAM_STATE_DIR" 2> /dev/null; then TMPFS=1; fi
if [ $SECURE = 1 ]; then
  "$ROOT/deploy/make-certs.sh" "$W/certs" > /dev/null || { echo "chaos: make-certs.sh failed" >&2; exit 1; }
  export ENGRAM_SECURITY_DIR=$W/certs
  case ",$KINDS," in *,rogue,*) ;; *) KINDS=$KINDS,rogue ;; esac
fi
# Where each side runs: the robot's launcher, and the operator's tools.
RUN_R=() RUN_L=()
if [ $TWO = 1 ]; then
  [ "$(id -u)" = 0 ] && command -v ip > /dev/null || { echo "chaos: --two-hosts needs root and iproute2" >&2; exit 2; }
  # shellcheck source=deploy/lib/two_hosts_net.sh
  . "$ROOT/deploy/lib/two_hosts_net.sh"
  net_up $$ || { net_down; exit 1; }
  export ENGRAM_DDS_PROFILE=$ROOT/config/dds/lan.xml  # no shared memory between the hosts
  RUN_R=(on_robot) RUN_L=(on_laptop)
  case ",$KINDS," in *,linkcut,*) ;; *) KINDS=$KINDS,linkcut ;; esac
fi
[ $TMPFS = 1 ] || KINDS=$(echo "$KINDS" | tr ',' '\n' | grep -vx diskfull | paste -sd, -)
RANDOM=$SEED
cleanup() {
  for p in ${OPERATOR:-} ${WATCH:-} ${STRESS:-}; do kill "$p" 2> /dev/null; done
  pkill -CONT -f "$B/engram-" 2> /dev/null
  [ -n "${LAUNCH:-}" ] && kill -TERM "$LAUNCH" 2> /dev/null && wait "$LAUNCH" 2> /dev/null
  [ "$TWO" = 1 ] && net_down
  [ "${TMPFS:-0}" = 1 ] && umount "$ENGRAM_STATE_DIR" 2> /dev/null
  [ -n "${KEEP:-}" ] || rm -rf "$W"
}
trap cleanup EXIT
now() { date +%s.%N; }
pid_of() { grep -o "started $1 pid [0-9]*" "$W/launch.log" | tail -1 | awk '{print $4}'; }
sample() {  # rss_kb fds shm_files
  local rss=0 fds=0 c p
  for c in camera clustering planner actuator; do
    p=$(pid_of $c); [ -n "$p" ] || continue
    rss=$(( rss + $(awk '/VmRSS/ {print $2}' /proc/$p/status 2> /dev/null || echo 0) ))
    fds=$(( fds + $(ls /proc/$p/fd 2> /dev/null | wc -l) ))
  done
  echo "$rss $fds $(ls /dev/shm 2> /dev/null | wc -l)"
}

fastdds shm clean > /dev/null 2>&1
[ "$LOAD" = cpu2 ] && { stress-ng --cpu 2 --quiet > /dev/null 2>&1 & STRESS=$!; }
EXEC=exec "${RUN_R[@]}" "$B/engram-launch" "$ROOT/deploy/sim-fast.yaml" > "$W/launch.log" 2>&1 &
LAUNCH=$!
for i in $(seq 1 100); do "${RUN_L[@]}" "$B/engram-console" status --timeout 1 > /dev/null 2>&1 && break; sleep 0.2; done
EXEC=exec "${RUN_L[@]}" "$B/engram-console" watch --json --seconds $(( MIN * 60 + 30 )) > "$W/watch.json" 2> /dev/null &
WATCH=$!
# The operator: explores, then goals until the end (its lines stamped).
"${RUN_L[@]}" "$B/engram-demo-operator" --set train_steps=1500 --set goals=100000 --set goal_timeout_s=60 2>&1 |
  while IFS= read -r l; do echo "$(now) $l"; done > "$W/operator.log" &
OPERATOR=$!
sleep 20
read -r RSS1 FDS1 SHM1 <<< "$(sample)"
IFS=, read -r -a kinds <<< "$KINDS"
comps=(camera clustering planner actuator)
END=$(( $(date +%s) + MIN * 60 - 20 ))
: > "$W/faults.txt"
while [ "$(date +%s)" -lt "$END" ]; do
  sleep $(( GAP_MIN + RANDOM % (GAP_MAX - GAP_MIN + 1) ))
  [ "$(date +%s)" -lt "$END" ] || break
  kind=${kinds[$(( RANDOM % ${#kinds[@]} ))]}
  c=${comps[$(( RANDOM % 4 ))]}
  p=$(pid_of "$c")
  start=$(now)
  case $kind in
    kill9) kill -9 "$p" 2> /dev/null ;;
    stop) kill -STOP "$p" 2> /dev/null; sleep $(( 1 + RANDOM % 5 )); kill -CONT "$p" 2> /dev/null ;;
    hang) kill -STOP "$p" 2> /dev/null; sleep 12; kill -CONT "$p" 2> /dev/null ;;  # past the 10 s watchdog
    hostile) c=network; "${RUN_L[@]}" timeout 10 "$B/engram-test-hostile" 3 > /dev/null 2>&1 ;;
    rogue) c=network; "${RUN_L[@]}" env -u ENGRAM_SECURITY_DIR timeout 10 "$B/engram-test-intruder" --seconds 5 >> "$W/rogue.txt" 2>&1 ;;
    linkcut) c=link; link_down; sleep $(( 1 + RANDOM % 10 )); link_up ;;
    diskfull) c=disk; dd if=/dev/zero of="$ENGRAM_STATE_DIR/filler" bs=1M count=64 > /dev/null 2>&1; sleep 10
              rm -f "$ENGRAM_STATE_DIR/filler" ;;
  esac
  echo "$kind $c $start $(now)" >> "$W/faults.txt"
  # The planner's half of a midway check: RSS and descriptors at half time.
  if [ -z "${RSS_MID:-}" ] && [ "$(date +%s)" -gt $(( END - MIN * 30 )) ]; then RSS_MID=1; read -r RSS2 FDS2 SHM2 <<< "$(sample)"; fi
done
sleep 15
read -r RSS3 FDS3 SHM3 <<< "$(sample)"
kill "$OPERATOR" "$WATCH" 2> /dev/null; OPERATOR=; WATCH=
pkill -f "$B/engram-demo-operator" 2> /dev/null
kill -TERM "$LAUNCH"; wait "$LAUNCH" 2> /dev/null; LAUNCH=
# Do the files still load? Start once more, read what the components say.
"$B/engram-launch" "$ROOT/deploy/sim-fast.yaml" > "$W/reload.log" 2>&1 &
LAUNCH=$!
for i in $(seq 1 75); do grep -q "loaded a chain" "$W/reload.log" && grep -q "engram-clustering: loaded" "$W/reload.log" && break; sleep 0.2; done
kill -TERM "$LAUNCH"; wait "$LAUNCH" 2> /dev/null; LAUNCH=
CHAOS_SECURE=$SECURE CHAOS_TWO=$TWO python3 - "$W" "$RSS1" "$FDS1" "$SHM1" "$RSS3" "$FDS3" "$SHM3" "$MIN" "$SEED" "$LOAD" <<'PY'
import json, os, re, statistics, sys
w = sys.argv[1]
rss1, fds1, shm1, rss3, fds3, shm3 = (float(x) for x in sys.argv[2:8])
minutes, seed, load = int(sys.argv[8]), int(sys.argv[9]), sys.argv[10]
cmds = []
decided = {}  # decision seq -> (decided_ms, action)
ages = []
for line in open(f"{w}/watch.json"):
    try:
        e = json.loads(line)
    except ValueError:
        continue
    if e.get("event") == "command":
        cmds.append(e["t_ms"] / 1000.0)
        if e.get("decided_ms"):
            decided[e["decision"]] = (e["decided_ms"], e["action"])
    elif e.get("event") == "applied" and e["decision"] in decided:
        d, action = decided[e["decision"]]
        if action != "stop":
            ages.append(e["applied_ms"] - d)
cmds.sort()
ages.sort()
aq = lambda p: ages[min(len(ages) - 1, int(p * len(ages)))] if ages else None
faults = [l.split() for l in open(f"{w}/faults.txt") if l.strip()]
out = {}
recovered_all = True
for kind, comp, start, end in faults:
    start, end = float(start), float(end)
    nxt = next((t for t in cmds if t > end), None)
    k = out.setdefault(kind, {"injected": 0, "recovered": 0, "_r": []})
    k["injected"] += 1
    if nxt is not None and nxt - end < 60:
        k["recovered"] += 1
        k["_r"].append(nxt - end)
    else:
        recovered_all = False
for k in out.values():
    r = sorted(k.pop("_r"))
    q = lambda p: round(r[min(len(r) - 1, int(p * len(r)))], 3) if r else None
    k["recovery_s"] = {"p50": q(0.5), "p99": q(0.99)}
launch = open(f"{w}/launch.log").read()
reload = open(f"{w}/reload.log").read()
spans = [(float(f[2]), float(f[3])) for f in faults]
started = reached = 0
prev = None  # a goal starts when the one before it ended (the first: when training ended)
for line in open(f"{w}/operator.log"):
    parts = line.split(" ", 1)
    if len(parts) < 2:
        continue
    t, text = float(parts[0]), parts[1]
    if "explored" in text and prev is None and "/" in text:
        continue
    m = re.match(r"goal\s+\d+: .*?: (REACHED|[A-Z_ ]+)", text)
    if not m:
        if text.startswith("operator: explored") and text.split()[2] == text.split()[4]:
            prev = t
        continue
    start, end = (prev if prev is not None else t - 60), t
    prev = t
    before = [e for (s0, e) in spans if e <= start]
    clear = (not before or start - max(before) >= 5) and not any(start <= s0 <= end for (s0, e) in spans)
    if clear:
        started += 1
        reached += m.group(1) == "REACHED"
files_lost = int("loaded a chain" not in reload) + int("engram-clustering: loaded" not in reload)
res = {
    "minutes": minutes, "seed": seed, "load": load, "faults": out, "all_recovered": recovered_all,
    "restarts": launch.count("restarting "), "watchdog_kills": launch.count("missed its watchdog"),
    "chain_forgotten": launch.count("forgot the chain"), "chain_rolled_back": launch.count("the chain went back"),
    "files_lost": files_lost,
    "rss_growth_pct": round(100.0 * (rss3 - rss1) / rss1, 1) if rss1 else None,
    "fds_growth": int(fds3 - fds1), "shm_growth": int(shm3 - shm1),
    "goals_after_recovery": {"started": started, "reached": reached},
    "late_commands_applied": sum(1 for a in ages if a > 500),
    "command_age_ms": {"count": len(ages), "p50": aq(0.5), "p99": aq(0.99), "max": ages[-1] if ages else None},
    "secure": os.environ.get("CHAOS_SECURE") == "1", "two_hosts": os.environ.get("CHAOS_TWO") == "1",
    # With --secure: frames the rogue participant read (security holds at 0).
    "rogue_frames_read": sum(int(m) for m in re.findall(r"^frames=(\d+)", open(f"{w}/rogue.txt").read(), re.M))
                         if os.path.exists(f"{w}/rogue.txt") else None,
}
print(json.dumps(res))
PY
