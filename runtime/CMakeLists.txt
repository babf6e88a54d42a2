add_library(engram_runtime STATIC
  src/cli.cpp
  src/component.cpp
  src/config.cpp
  src/dds.cpp
  src/periodic_loop.cpp
  src/persist.cpp
  src/rt_setup.cpp
  src/paths.cpp
  src/security.cpp)
target_include_directories(engram_runtime PUBLIC include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(engram_runtime PUBLIC engram_msgs fmt::fmt yaml-cpp Threads::Threads PRIVATE ZLIB::ZLIB OpenSSL::Crypto engram_warnings)

add_executable(engram-launch tools/launch_main.cpp tools/launcher.cpp)
target_include_directories(engram-launch PRIVATE tools)
target_link_libraries(engram-launch PRIVATE engram_runtime engram_warnings)
