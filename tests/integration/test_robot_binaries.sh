#!/usr/bin/env bash
# The robot's binaries carry no evaluator and no demo operator; built with
# -DENGRAM_SIM_DRIVERS=OFF, no simulator either (no renderer, world or
# kinematics). Checked on their symbols, as `nm` shows them.
# Usage: test_robot_binaries.sh BIN_DIR SIM_DRIVERS(ON|OFF)
set -euo pipefail
BIN=$1 SIM=$2
eval_re='engram::sim::(evaluate|Evaluator|EvalConfig|EvalResult|run_eval)|engram::demo::|DemoOperator'
sim_re='engram::sim::(Renderer|Kinematics|load_world|World::|OptimalPaths)'
fail=0
for b in engram-camera engram-planner engram-actuator engram-clustering; do
  [[ -x $BIN/$b ]] || { echo "FAIL: $BIN/$b not built"; exit 1; }
  syms=$(nm -C "$BIN/$b")
  [[ $(wc -l <<<"$syms") -gt 1000 ]] || { echo "FAIL: $b: nm shows only $(wc -l <<<"$syms") symbols (stripped?)"; exit 1; }
  e=$(grep -cE "$eval_re" <<<"$syms" || true)
  s=$(grep -cE "$sim_re" <<<"$syms" || true)
  echo "$b: $e evaluator or demo-operator symbols, $s simulator symbols"
  [[ $e -eq 0 ]] || { echo "FAIL: $b links the evaluator or demo operator:"; grep -E "$eval_re" <<<"$syms" | head -5; fail=1; }
  if [[ $SIM == OFF && $s -ne 0 ]]; then
    echo "FAIL: $b links the simulator although ENGRAM_SIM_DRIVERS is OFF:"; grep -E "$sim_re" <<<"$syms" | head -5; fail=1
  fi
done
# The check can fail: the evaluator's own binary has the symbols it looks for.
[[ -x $BIN/engram-eval ]] && { grep -qE "$eval_re" <<<"$(nm -C "$BIN/engram-eval")" || { echo "FAIL: the pattern finds nothing in engram-eval"; fail=1; }; }
if [[ $SIM == ON ]]; then
  grep -qE "$sim_re" <<<"$(nm -C "$BIN/engram-camera")" || { echo "FAIL: engram-camera has no sim source although ENGRAM_SIM_DRIVERS is ON"; fail=1; }
fi
[[ $fail -eq 0 ]] && echo "PASS"
exit $fail
