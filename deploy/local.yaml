# All five components on one host, simulated robot, normal periods.
# Run: build/bin/engram-launch deploy/local.yaml   (then drive it with engram-console)
# Memory files go to ${ENGRAM_STATE_DIR} (default /tmp/engram); ${ENGRAM_FIFO} is the
# SCHED_FIFO priority of every loop (default 70; 0: the normal scheduler; where
# FIFO is not permitted each component warns and runs on).
# ${ENGRAM_MEMORY_NODES} (default 1024) is the memory's capacity, memory.nodes,
# given to the clustering and the planner alike (the planner refuses a memory of another size).
name: local
bin_dir: ../build/bin
# A component that stops petting its watchdog this long (hung, stopped,
# starved) is killed and restarted by its restart policy, as systemd's WatchdogSec.
watchdog_s: 10
components:
  - name: actuator
    binary: engram-actuator
    config: ../config/actuator.yaml
    set: ["rt.fifo_priority=${ENGRAM_FIFO:-70}"]
    restart: on-failure
  - name: camera
    binary: engram-camera
    config: ../config/camera.yaml
    set: ["camera.source=sim:${ENGRAM_WORLD:-${launch_dir}/../config/worlds/default.yaml}", "rt.fifo_priority=${ENGRAM_FIFO:-70}"]
    restart: on-failure
  - name: clustering
    binary: engram-clustering
    config: ../config/clustering.yaml
    set: ["memory.nodes=${ENGRAM_MEMORY_NODES:-1024}", "memory.file=${ENGRAM_STATE_DIR:-/tmp/engram}/clustering.mem", "rt.fifo_priority=${ENGRAM_FIFO:-70}"]
    restart: on-failure
  - name: planner
    binary: engram-planner
    config: ../config/planner.yaml
    set: ["memory.nodes=${ENGRAM_MEMORY_NODES:-1024}", "planner.chain_file=${ENGRAM_STATE_DIR:-/tmp/engram}/chain.mem", "rt.fifo_priority=${ENGRAM_FIFO:-70}"]
    restart: on-failure
