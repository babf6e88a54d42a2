#!/usr/bin/env bash
# The demo: the whole robot loop in simulation as five processes.
# The components are not in this tree yet (see the open issue on the five
# components); until they are, this says so and exits non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x build/bin/engram-planner ]; then
  echo "demo: the components (camera, clustering, planner, actuator, console) are not built yet." >&2
  echo "demo: this tree has the runtime, the cognitive core and the tools; the demo comes with the components." >&2
  exit 1
fi
exec ./deploy/run-demo.sh "$@"
