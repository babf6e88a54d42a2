# The four robot components on the robot itself, with a real camera and
# the log driver (real motor drivers are not written yet: see the README).
# Run: ENGRAM_DDS_PROFILE=config/dds/lan.xml build/bin/engram-launch deploy/robot.yaml
# and on the laptop: ENGRAM_DDS_PROFILE=config/dds/lan.xml build/bin/engram-console status
# ${ENGRAM_MEMORY_NODES} (default 1024) is the memory's capacity, memory.nodes,
# given to the clustering and the planner alike (the planner refuses a memory of another size).
name: robot
bin_dir: ../build/bin
components:
  - name: actuator
    binary: engram-actuator
    config: ../config/actuator.yaml
    set: ["actuator.driver=log"]
    restart: on-failure
  - name: camera
    binary: engram-camera
    config: ../config/camera.yaml
    set: ["camera.source=v4l2:${ENGRAM_CAMERA:-/dev/video0}", "camera.retry_s=30"]
    restart: on-failure
  - name: clustering
    binary: engram-clustering
    config: ../config/clustering.yaml
    set: ["memory.nodes=${ENGRAM_MEMORY_NODES:-1024}", "memory.file=${ENGRAM_STATE_DIR:-/var/lib/engram}/clustering.mem"]
    restart: on-failure
  - name: planner
    binary: engram-planner
    config: ../config/planner.yaml
    set: ["memory.nodes=${ENGRAM_MEMORY_NODES:-1024}", "planner.chain_file=${ENGRAM_STATE_DIR:-/var/lib/engram}/chain.mem"]
    restart: on-failure
