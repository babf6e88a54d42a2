#!/usr/bin/env bash
# No folder depends on another in both directions: from the #include
# "engram/<x>/..." lines of each folder's sources, where <x> names the folder
# that holds the header. A pair that includes each other is a cycle.
# Usage: test_layering.sh SOURCE_DIR
set -euo pipefail
SRC=$1
declare -A FOLDER=(
  [runtime]=runtime [clustering]=components/clustering [map]=components/map [planner]=components/planner
  [camera]=components/camera [actuator]=components/actuator [sim]=components/sim [eval]=components/eval
  [components]=components/common [web]=components/web [ros2]=components/ros2_bridge [record]=components/record
)
folders=(runtime components/clustering components/map components/planner components/camera components/actuator
         components/sim components/eval components/common components/web components/ros2_bridge components/record
         components/hri_console)
declare -A DEP=()
for f in "${folders[@]}"; do
  [[ -d $SRC/$f ]] || { echo "FAIL: no folder $f"; exit 1; }
  while read -r ns; do
    to=${FOLDER[$ns]:-}
    [[ -n $to && $to != "$f" ]] && DEP["$f>$to"]=1
  done < <(grep -rhoE '#include "engram/[a-z0-9_]+/' "$SRC/$f" --include=*.cpp --include=*.hpp | sed -E 's|#include "engram/([a-z0-9_]+)/|\1|' | sort -u)
done
# the generated header engram/version.hpp is not a folder's
fail=0
for k in "${!DEP[@]}"; do
  a=${k%%>*} b=${k##*>}
  if [[ -n ${DEP["$b>$a"]:-} && $a < $b ]]; then
    echo "FAIL: $a and $b include each other:"
    grep -rlE "#include \"engram/$(for n in "${!FOLDER[@]}"; do [[ ${FOLDER[$n]} == "$b" ]] && echo "$n"; done)/" "$SRC/$a" | head -3 | sed 's/^/  /'
    fail=1
  fi
done
[[ ${#DEP[@]} -gt 10 ]] || { echo "FAIL: only ${#DEP[@]} dependencies found: the check reads nothing"; exit 1; }
[[ $fail -eq 0 ]] && echo "PASS: ${#DEP[@]} folder dependencies, none both ways"
exit $fail
