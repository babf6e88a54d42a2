# The runtime in two layers.
# engram_rt_core: the real-time core without Fast DDS (queues, mailbox,
# periodic loop, histograms, clock, rt setup, config, persistence, command
# line). The clustering, planner and simulator libraries link only this.
add_library(engram_rt_core STATIC
  src/cli.cpp
  src/config.cpp
  src/dds_env.cpp
  src/periodic_loop.cpp
  src/persist.cpp
  src/rt_setup.cpp
  src/service_notify.cpp
  src/paths.cpp)
target_include_directories(engram_rt_core PUBLIC include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(engram_rt_core PUBLIC fmt::fmt yaml-cpp Threads::Threads PRIVATE ZLIB::ZLIB engram_warnings)
# engram_runtime: the DDS layer (participants, typed readers and writers,
# DDS Security) and the component lifecycle, over the core.
add_library(engram_runtime STATIC
  src/component.cpp
  src/dds.cpp
  src/robots.cpp
  src/link_health.cpp
  src/file_transfer.cpp
  src/security.cpp)
target_link_libraries(engram_runtime PUBLIC engram_rt_core engram_msgs PRIVATE OpenSSL::Crypto engram_warnings)

# engram-topology: the picture of processes and topics, from topics.hpp
# (docs/architecture.dot), and its check against the sources.
add_executable(engram-topology tools/topology_main.cpp)
target_link_libraries(engram-topology PRIVATE engram_runtime engram_warnings)
add_executable(engram-launch tools/launch_main.cpp tools/launcher.cpp)
target_include_directories(engram-launch PRIVATE tools)
target_link_libraries(engram-launch PRIVATE engram_runtime engram_warnings)
