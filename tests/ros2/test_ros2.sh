#!/usr/bin/env bash
# engram-ros2-bridge against Cyclone DDS, an independent DDS implementation
# (ctest label "ros2"):
#  1. a scripted planner/command sequence (forward, spin_left, spin_right,
#     back, stop) comes out as geometry_msgs/msg/Twist on rt/cmd_vel, read by a
#     Cyclone subscriber: the right values in the right order, zero between
#     actions, and a final zero when the bridge shuts down;
#  2. sensor_msgs/msg/Image frames published by Cyclone on
#     rt/camera/image_raw reach engram-clustering as camera/frame and come out
#     as percepts; damaged images are dropped and counted;
#  Parts 1 and 2 are in the robot's ROS 2 namespace (rt/r1/...), part 3 at
#  the root (ros2.namespaced=false).
#  3. engram-actuator with actuator.driver=ros2 drives a Cyclone base that
#     integrates cmd_vel and publishes nav_msgs/msg/Odometry: each forward
#     and back moves the base 0.5 m +- 5%, each spin turns it 45 deg +- 5%
#     (closed on odometry, not on time), and the base is left at rest.
# Usage: test_ros2.sh BIN_DIR SOURCE_DIR
set -uo pipefail
BIN=$1 SRC=$2
T=$(mktemp -d /tmp/engram-ros2.XXXXXX)
D=${ENGRAM_TEST_DOMAIN:-203}
export ENGRAM_DOMAIN=$D
export ENGRAM_ROBOT=r1
unset ROS_DOMAIN_ID ENGRAM_SECURITY_DIR
PIDS=()
FAILS=0
pass() { echo "PASS: $*"; }
fail() { echo "FAIL: $*"; FAILS=$((FAILS + 1)); }
cleanup() {
  for p in "${PIDS[@]}"; do kill -TERM "$p" 2> /dev/null; done
  for p in "${PIDS[@]}"; do wait "$p" 2> /dev/null; done
  [ $FAILS -gt 0 ] && { echo "---- bridge log ----"; cat "$T"/bridge*.log 2> /dev/null | tail -20; }
  rm -rf "$T"
}
trap cleanup EXIT
FWD=0.25 SPIN=0.785 BACK=0.25

echo "== 1. planner/command -> rt/r1/cmd_vel (Cyclone subscriber)"
"$BIN/cyclone_twist_sub" "$D" r1/cmd_vel 14 > "$T/twist.log" 2> "$T/twist.err" &
SUB=$!; PIDS+=($SUB)
"$BIN/engram-ros2-bridge" --set ros2.forward_s=0.4 --set ros2.spin_s=0.4 --set ros2.back_s=0.4 \
  --set ros2.forward_mps=$FWD --set ros2.spin_radps=$SPIN --set ros2.back_mps=$BACK --set rt.fifo_priority=0 > "$T/bridge1.log" 2>&1 &
BR=$!; PIDS+=($BR)
sleep 1.5
"$BIN/engram-test-intruder" --commands forward,spin_left,spin_right,back,stop --gap 0.8 > "$T/sent.txt" 2> "$T/sent.err" ||
  fail "the scripted planner: $(cat "$T/sent.err")"
sleep 0.5
kill -TERM $BR; wait $BR; BR_RC=$?
sleep 0.5
kill -TERM $SUB 2> /dev/null; wait $SUB 2> /dev/null
[ $BR_RC = 0 ] && pass "the bridge stops cleanly on SIGTERM" || fail "the bridge exited $BR_RC"
n=$(grep -c '^twist' "$T/twist.log")
echo "   $n twists received; commands sent: $(awk '{print $2}' "$T/sent.txt" | tr '\n' ' ')"
[ "$n" -gt 20 ] && pass "Cyclone DDS receives the bridge's Twists ($n)" || fail "only $n twists reached the Cyclone subscriber: $(cat "$T/twist.err")"
# The sequence of distinct velocities, consecutive repeats folded.
seq=$(awk '/^twist/ {k=sprintf("%.3f,%.3f", $3, $8); if (k != last) {print k; last = k}}' "$T/twist.log" | tr '\n' ' ')
echo "   velocities in order (linear.x,angular.z): $seq"
want="0.000,0.000 $FWD,0.000 0.000,0.000 0.000,$SPIN 0.000,0.000 0.000,-$SPIN 0.000,0.000 -$BACK,0.000 0.000,0.000"
got_moving=$(echo "$seq" | tr ' ' '\n' | grep -v -e '^0.000,0.000$' -e '^$' | xargs)
want_moving=$(printf "%.3f,0.000 0.000,%.3f 0.000,-%.3f -%.3f,0.000" $FWD $SPIN $SPIN $BACK)
[ "$got_moving" = "$want_moving" ] && pass "forward, spin_left, spin_right, back come out as the table says, in order" ||
  fail "moving velocities '$got_moving', wanted '$want_moving' (full sequence wanted like: $want)"
[ "$(echo "$seq" | wc -w)" = 9 ] && pass "zero between the actions (each lasts its duration)" || fail "not zero between actions: $seq"
last=$(grep '^twist' "$T/twist.log" | tail -1 | awk '{printf "%.3f %.3f %.3f %.3f %.3f %.3f", $3, $4, $5, $6, $7, $8}')
[ "$last" = "0.000 0.000 0.000 0.000 0.000 0.000" ] && pass "the last Twist is zero" || fail "the last Twist is '$last'"
# Latency: each command's send time to the first Twist with its velocity.
lat=$(awk 'NR == FNR {if ($1 == "sent") {t[++n] = $3}; next}
           /^twist/ {k = sprintf("%.3f,%.3f", $3, $8); if (k != last && k != "0.000,0.000") {m++; if (m <= n) print $2 - t[m]}; last = k}' \
      "$T/sent.txt" "$T/twist.log" | sort -n | tr '\n' ' ')
echo "   command -> Twist received (ms, each moving command): $lat"

echo "== 2. rt/r1/camera/image_raw (Cyclone publisher) -> camera/frame -> percepts"
"$BIN/engram-clustering" --set "memory.file=$T/clustering.mem" --set rt.fifo_priority=0 > "$T/clustering.log" 2>&1 &
CL=$!; PIDS+=($CL)
"$BIN/engram-ros2-bridge" --set ros2.image_topic=camera/image_raw --set rt.fifo_priority=0 > "$T/bridge2.log" 2>&1 &
BR=$!; PIDS+=($BR)
sleep 1.5
"$BIN/engram-test-intruder" --observe --seconds 6 > "$T/obs.txt" 2>&1 &
OBS=$!; PIDS+=($OBS)
sleep 0.5
"$BIN/cyclone_image_pub" "$D" r1/camera/image_raw 3 10 640 480 6 > "$T/pub.txt" 2> "$T/pub.err" || fail "the Cyclone publisher: $(cat "$T/pub.err")"
wait $OBS
kill -TERM $BR; wait $BR
echo "   publisher: $(cat "$T/pub.txt"); observer: $(cat "$T/obs.txt")"
echo "   $(grep -h 'twists,' "$T/bridge2.log" | tail -1)"
frames=$(sed -n 's/.*frames=\([0-9]*\).*/\1/p' "$T/obs.txt")
percepts=$(sed -n 's/.*percepts=\([0-9]*\).*/\1/p' "$T/obs.txt")
[ "${frames:-0}" -ge 20 ] && pass "the Cyclone images come out as camera/frame ($frames frames)" || fail "only ${frames:-0} camera frames"
[ "${percepts:-0}" -ge 10 ] && pass "engram-clustering makes percepts from them ($percepts)" || fail "only ${percepts:-0} percepts"
refused=$(grep -h 'twists,' "$T/bridge2.log" | tail -1 | sed -n 's/.* \([0-9]*\) refused.*/\1/p')
[ "${refused:-0}" = 6 ] && pass "6 damaged images dropped and counted" || fail "${refused:-?} images refused, wanted 6"
grep -q "dropped .* images from rt/r1/camera/image_raw" "$T/bridge2.log" && pass "a warning names the topic and the reason: $(grep -m1 'dropped' "$T/bridge2.log")" ||
  fail "no warning for the damaged images"
kill -0 $CL 2> /dev/null && pass "clustering still running" || fail "clustering died"

echo "== 3. actuator.driver=ros2: each action closed on the base's odometry (Cyclone base)"
"$BIN/cyclone_odom_base" "$D" 22 50 > "$T/base.log" 2> "$T/base.err" &
BASE=$!; PIDS+=($BASE)
"$BIN/engram-actuator" --set actuator.driver=ros2 --set ros2.namespaced=false --set actuator.watchdog_s=3 --set ros2.forward_mps=0.5 --set ros2.back_mps=0.5 \
  --set ros2.spin_radps=1.57 --set rt.fifo_priority=0 > "$T/act.log" 2>&1 &
ACT=$!; PIDS+=($ACT)
# The bridge beside it, images only: a second cmd_vel writer would spoil the motion.
"$BIN/engram-ros2-bridge" --set ros2.image_topic=camera/image_raw --set ros2.timed_cmd_vel=false --set rt.fifo_priority=0 > "$T/bridge3.log" 2>&1 &
BR3=$!; PIDS+=($BR3)
sleep 2
"$BIN/engram-test-intruder" --commands forward,spin_left,spin_left,forward,spin_right,back --gap 2.5 > "$T/sent3.txt" 2> "$T/sent3.err" ||
  fail "the scripted planner: $(cat "$T/sent3.err")"
sleep 2.5
kill -TERM $ACT; wait $ACT; ACT_RC=$?
kill -TERM $BR3; wait $BR3
wait $BASE
grep -q "engram-ros2-bridge: 0 twists" "$T/bridge3.log" && pass "the images-only bridge sent no cmd_vel" ||
  fail "the images-only bridge: $(tail -2 "$T/bridge3.log")"
echo "   $(cat "$T/base.err")"
[ $ACT_RC = 0 ] && pass "the actuator stops cleanly on SIGTERM" || { fail "the actuator exited $ACT_RC"; tail -5 "$T/act.log"; }
# Each action's motion: between consecutive rests (the base starts at 0 0 0).
moves=$(awk 'BEGIN {x = 0; y = 0; a = 0; pi = atan2(0, -1)}
  /^rest/ {d = sqrt(($3 - x)^2 + ($4 - y)^2); t = $5 - a; while (t > pi) t -= 2 * pi; while (t <= -pi) t += 2 * pi;
           printf "%.4f,%.2f ", d, t * 180 / pi; x = $3; y = $4; a = $5}' "$T/base.log")
echo "   per action (metres,degrees): $moves"
set -- $moves
[ $# = 6 ] && pass "six actions, six rests" || fail "$# rests for six actions: $(cat "$T/base.log")"
i=0
for want in "forward" "spin_left" "spin_left" "forward" "spin_right" "back"; do
  i=$((i + 1)); m=${!i:-0,0}; d=${m%,*}; t=${m#*,}
  case $want in
    forward | back) ok=$(awk -v d="$d" -v t="$t" 'BEGIN {print (d >= 0.475 && d <= 0.525 && t > -2.25 && t < 2.25) ? 1 : 0}') ;;
    spin_left) ok=$(awk -v d="$d" -v t="$t" 'BEGIN {print (t >= 42.75 && t <= 47.25 && d < 0.01) ? 1 : 0}') ;;
    spin_right) ok=$(awk -v d="$d" -v t="$t" 'BEGIN {print (t <= -42.75 && t >= -47.25 && d < 0.01) ? 1 : 0}') ;;
  esac
  [ "$ok" = 1 ] && pass "$want moved the base $d m, turned it $t deg" || fail "$want moved the base $d m, turned it $t deg"
done
[ $FAILS = 0 ]
