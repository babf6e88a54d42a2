# The fault-injection test's launch file: deploy/sim-fast.yaml with exact
# repeats and memory saves every 0.5 s (so that a kill lands during one).
# ENGRAM_BIN_DIR (set by the test) names the binaries' folder; ENGRAM_MEMORY_NODES
# (default 1024) the memory's capacity, small to make a memory that merges;
# ENGRAM_SIM_PROFILE (default ideal) the simulation's profile; ENGRAM_MEMORY_SAVE_S
# (default 0.5) the memory's save period.
name: faults
bin_dir: ../../build/bin
backoff_initial_s: 0.2
components:
  - name: actuator
    binary: engram-actuator
    config: ../../config/actuator.yaml
    set: ["loop.period_us=4000", "actuator.watchdog_s=0.5", "rt.fifo_priority=0", "actuator.world=${ENGRAM_WORLD}",
          "sim.profile=${ENGRAM_SIM_PROFILE:-ideal}"]
    restart: on-failure
  - name: camera
    binary: engram-camera
    config: ../../config/camera.yaml
    set: ["loop.period_us=8000", "rt.fifo_priority=0", "camera.source=sim:${ENGRAM_WORLD}", "sim.profile=${ENGRAM_SIM_PROFILE:-ideal}"]
    restart: on-failure
  - name: clustering
    binary: engram-clustering
    config: ../../config/clustering.yaml
    set: ["loop.period_us=4000", "rt.fifo_priority=0", "memory.file=${ENGRAM_STATE_DIR}/clustering.mem",
          "memory.nodes=${ENGRAM_MEMORY_NODES:-1024}",
          "memory.save_period_s=${ENGRAM_MEMORY_SAVE_S:-0.5}"]
    restart: on-failure
  - name: planner
    binary: engram-planner
    config: ../../config/planner.yaml
    set: ["loop.period_us=10000", "rt.fifo_priority=0", "planner.chain_file=${ENGRAM_STATE_DIR}/chain.mem",
          "memory.nodes=${ENGRAM_MEMORY_NODES:-1024}",
          "planner.perception_timeout_s=1.0", "planner.save_period_s=0.5"]
    restart: on-failure
