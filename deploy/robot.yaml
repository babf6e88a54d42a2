# The four robot components on the robot itself, with a real camera and an
# actuator driver: ${ENGRAM_DRIVER} (default log: prints each action; ros2:
# a ROS 2 base driven on its odometry, see the README).
# ${ENGRAM_FIFO} is the SCHED_FIFO priority of every loop (default 70; 0 =
# the normal scheduler). Where FIFO is not permitted, each component warns
# and runs on: grant rtprio (limits.conf) or CAP_SYS_NICE.
# Run: ENGRAM_DDS_PROFILE=config/dds/lan.xml build/bin/engram-launch deploy/robot.yaml
# and on the laptop: ENGRAM_DDS_PROFILE=config/dds/lan.xml build/bin/engram-console status
# ${ENGRAM_MEMORY_NODES} (default 1024) is the memory's capacity, memory.nodes,
# given to the clustering and the planner alike (the planner refuses a memory of another size).
name: robot
bin_dir: ../build/bin
# A component that stops petting its watchdog this long (hung, stopped,
# starved) is killed and restarted by its restart policy, as systemd's WatchdogSec.
watchdog_s: 10
components:
  - name: actuator
    binary: engram-actuator
    config: ../config/actuator.yaml
    set: ["actuator.driver=${ENGRAM_DRIVER:-log}", "rt.fifo_priority=${ENGRAM_FIFO:-70}"]
    restart: on-failure
  - name: camera
    binary: engram-camera
    config: ../config/camera.yaml
    set: ["camera.source=v4l2:${ENGRAM_CAMERA:-/dev/video0}", "camera.retry_s=30", "rt.fifo_priority=${ENGRAM_FIFO:-70}"]
    restart: on-failure
  - name: clustering
    binary: engram-clustering
    config: ../config/clustering.yaml
    set: ["memory.nodes=${ENGRAM_MEMORY_NODES:-1024}", "memory.file=${ENGRAM_STATE_DIR:-/var/lib/engram}/clustering.mem", "rt.fifo_priority=${ENGRAM_FIFO:-70}"]
    restart: on-failure
  - name: planner
    binary: engram-planner
    config: ../config/planner.yaml
    set: ["memory.nodes=${ENGRAM_MEMORY_NODES:-1024}", "planner.chain_file=${ENGRAM_STATE_DIR:-/var/lib/engram}/chain.mem",
          "rt.fifo_priority=${ENGRAM_FIFO:-70}"]
    restart: on-failure
