#!/usr/bin/env bash
# engram-console map copy between two simulated robots on one domain (ctest
# label "fleet"): alpha explores, then its memory and chain go to beta
#  1. a copy stopped after 3 chunks (--chunks 3) exits 1 and says so; run
#     again, it resumes from what beta has, and beta's clustering and planner
#     start again with alpha's files (the clustering loads alpha's nodes);
#  2. a copy with one byte flipped on the way (--flip-byte) is refused with
#     exit 1, beta's files untouched and no .incoming left;
#  3. --from a robot that is absent exits 2.
# Usage: test_map_copy.sh BIN_DIR SOURCE_DIR
set -uo pipefail
BIN=${1:?usage: test_map_copy.sh BIN_DIR SOURCE_DIR}
SRC=${2:?}
T=$(mktemp -d /tmp/engram-mapcopy.XXXXXX)
export ENGRAM_DOMAIN=225 ENGRAM_FIFO=0 ENGRAM_SIM_PROFILE=ideal
export ENGRAM_WORLD=$SRC/config/worlds/default.yaml
unset ENGRAM_ROBOT ENGRAM_SECURITY_DIR ENGRAM_IDENTITY
. "$SRC/tests/integration/robots_lib.sh"
for r in alpha beta; do start_robot $r; done
for r in alpha beta; do
  for _ in $(seq 1 20); do con status --robot $r --timeout 2 > /dev/null 2>&1 && break; sleep 0.5; done
done
con mode explore --robot alpha > /dev/null || fail "mode explore on alpha"
con mode idle --learn off --robot beta > /dev/null || fail "mode idle on beta"
sleep 15
# Learning off: the files alpha saves next (every 5 s and 2 s) are a pair.
con mode idle --learn off --robot alpha > /dev/null || fail "mode idle on alpha"
sleep 7

echo "== 1. stopped after 3 chunks, then resumed"
con map copy --from alpha --to beta --chunks 3 > "$T/copy1.out" 2>&1; rc=$?
[ $rc = 1 ] && grep -q "stopped after 3 chunks" "$T/copy1.out" && pass "--chunks 3: exit 1, $(grep -m1 stopped "$T/copy1.out")" ||
  fail "--chunks 3: exit $rc, $(cat "$T/copy1.out")"
cp "$T/beta/clustering.mem" "$T/beta-before.mem" 2> /dev/null
# The copy is recorded too (every robot's channels, ROBOT/topic).
"$BIN/engram-record" --all-robots --out "$T/copy.mcap" > "$T/record.log" 2>&1 &
REC=$!
sleep 2
con map copy --from alpha --to beta > "$T/copy2.out" 2>&1; rc=$?
sleep 1; kill -INT $REC 2> /dev/null; wait $REC 2> /dev/null
cat "$T/copy2.out" | sed 's/^/   /'
[ $rc = 0 ] && pass "the copy completed" || fail "the copy: exit $rc"
if command -v node > /dev/null && [ -d "$SRC/tests/record/node_modules/@mcap/core" ]; then
  rec=$(node "$SRC/tests/record/read_mcap.mjs" "$T/copy.mcap" 2>&1)
  chunks() { echo "$rec" | python3 -c "import json, sys; print(json.load(sys.stdin)['channels'].get('$1', {}).get('messages', 0))" 2> /dev/null; }
  a_mem=$(chunks alpha/memory/file) b_in=$(chunks beta/hri/file)
  [ "${a_mem:-0}" -gt 0 ] && [ "${b_in:-0}" -gt 0 ] &&
    pass "engram-record recorded the copy: $a_mem chunks on alpha/memory/file, $b_in on beta/hri/file" ||
    fail "the recording has ${a_mem:-0} alpha/memory/file and ${b_in:-0} beta/hri/file chunks: $(echo "$rec" | head -c 300)"
else
  echo "   (not read back: node or @mcap/core is missing)"
fi
grep -q "has $((3 * 65536)) of .* bytes of this memory file: resuming" "$T/copy2.out" && pass "it resumed from byte $((3 * 65536))" ||
  fail "no resume: $(head -3 "$T/copy2.out")"
for _ in $(seq 1 40); do grep -q "engram-clustering: loaded" <(sed -n '/came from the operator/,$p' "$T/beta.log") && break; sleep 0.5; done
grep -q "engram-clustering: using .*clustering.mem, which came from the operator" "$T/beta.log" &&
  pass "beta's clustering started again with alpha's memory" || fail "beta's clustering did not take the memory"
for _ in $(seq 1 40); do grep -q "engram-planner: loaded a chain" <(sed -n '/chain.mem, which came from the operator/,$p' "$T/beta.log") && break; sleep 0.5; done
b_chain=$(sed -n '/chain.mem, which came from the operator/,$p' "$T/beta.log" | grep -o "loaded a chain of [0-9]* transitions" | head -1 | grep -o "[0-9]*")
[ -n "$b_chain" ] && [ "$b_chain" -gt 0 ] && pass "beta's planner started again with alpha's chain ($b_chain transitions)" ||
  fail "beta's planner did not take the chain (loaded '${b_chain}')"
b_nodes=$(sed -n '/came from the operator/,$p' "$T/beta.log" | grep -o "loaded [0-9]* nodes" | tail -1 | grep -o "[0-9]*")
[ -n "$b_nodes" ] && [ "$b_nodes" -gt 0 ] && pass "beta loaded $b_nodes nodes (alpha's memory)" || fail "beta loaded '${b_nodes}' nodes"
[ -f "$T/beta/clustering.mem.previous" ] && pass "beta kept the memory it had as clustering.mem.previous" ||
  fail "no clustering.mem.previous"
for _ in $(seq 1 20); do con status --robot beta --timeout 2 > /dev/null 2>&1 && break; sleep 0.5; done

echo "== 2. one byte flipped on the way"
con mode idle --learn off --robot beta > /dev/null
sleep 6
cp "$T/beta/clustering.mem" "$T/beta-kept.mem"
con map copy --from alpha --to beta --flip-byte 100000 > "$T/copy3.out" 2>&1; rc=$?
[ $rc = 1 ] && grep -q "refused" "$T/copy3.out" && pass "refused, exit 1: $(grep -m1 refused "$T/copy3.out")" ||
  fail "flipped byte: exit $rc, $(cat "$T/copy3.out")"
[ ! -e "$T/beta/clustering.mem.incoming" ] && pass "nothing left to be used at the next start" || fail "a clustering.mem.incoming was left"
cmp -s "$T/beta/clustering.mem" "$T/beta-kept.mem" && pass "beta's memory file untouched" || fail "beta's memory file changed"

echo "== 3. a robot that is not there"
con map copy --from gamma --to beta > /dev/null 2> "$T/absent.err"; rc=$?
[ $rc = 2 ] && grep -q "no robot 'gamma'" "$T/absent.err" && pass "--from gamma: exit 2, $(cat "$T/absent.err")" ||
  fail "--from gamma: exit $rc, $(cat "$T/absent.err")"
echo "passes=$PASSES fails=$FAILS"
[ $FAILS = 0 ]
