# The demo's fast simulation profile: all five components on one host with
# short periods, so that training and goals take a minute, not an hour.
# ${ENGRAM_WORLD} picks the world, ${ENGRAM_SIM_PROFILE} realistic (default:
# noise, drift, slip, pose jitter) or ideal (exact repeats), ${ENGRAM_STATE_DIR} where memory files go,
# ${ENGRAM_FIFO} the SCHED_FIFO priority of every loop (default 70; 0 = the
# normal scheduler; where it is refused each component warns and runs on).
# With FIFO the demo's deadline misses went from 0-13 to 0-1 per component here.
# ${ENGRAM_MEMORY_NODES} (default 1024) is the memory's capacity, memory.nodes,
# given to the clustering and the planner alike (the planner refuses a memory of another size).
name: sim-fast
bin_dir: ../build/bin
backoff_initial_s: 0.2
# A component that stops petting its watchdog this long (hung, stopped,
# starved) is killed and restarted by its restart policy, as systemd's WatchdogSec.
watchdog_s: 10
components:
  - name: actuator
    binary: engram-actuator
    config: ../config/actuator.yaml
    set: ["loop.period_us=4000", "actuator.watchdog_s=0.5", "rt.fifo_priority=${ENGRAM_FIFO:-70}", "actuator.world=${ENGRAM_WORLD:-${launch_dir}/../config/worlds/default.yaml}",
          "sim.profile=${ENGRAM_SIM_PROFILE:-realistic}"]
    restart: on-failure
  - name: camera
    binary: engram-camera
    config: ../config/camera.yaml
    set: ["loop.period_us=8000", "rt.fifo_priority=${ENGRAM_FIFO:-70}", "camera.source=sim:${ENGRAM_WORLD:-${launch_dir}/../config/worlds/default.yaml}",
          "sim.profile=${ENGRAM_SIM_PROFILE:-realistic}"]
    restart: on-failure
  - name: clustering
    binary: engram-clustering
    config: ../config/clustering.yaml
    set: ["memory.nodes=${ENGRAM_MEMORY_NODES:-1024}", "loop.period_us=4000", "rt.fifo_priority=${ENGRAM_FIFO:-70}", "memory.file=${ENGRAM_STATE_DIR:-/tmp/engram}/clustering.mem",
          "memory.goal_match_max=${ENGRAM_GOAL_MATCH_MAX:-0}", "memory.save_period_s=5"]
    restart: on-failure
  - name: planner
    binary: engram-planner
    config: ../config/planner.yaml
    set: ["memory.nodes=${ENGRAM_MEMORY_NODES:-1024}", "loop.period_us=10000", "rt.fifo_priority=${ENGRAM_FIFO:-70}", "planner.chain_file=${ENGRAM_STATE_DIR:-/tmp/engram}/chain.mem",
          "planner.perception_timeout_s=1.0", "planner.save_period_s=2"]
    restart: on-failure
