# The simulator (world files, kinematics, raycast renderer, optimal paths)
# and the in-process evaluator engram-eval. No DDS.
add_library(engram_sim STATIC
  src/eval_config.cpp
  src/evaluator.cpp
  src/kinematics.cpp
  src/optimal_paths.cpp
  src/renderer.cpp
  src/sim_actuator.cpp
  src/sim_camera.cpp
  src/world.cpp)
target_include_directories(engram_sim PUBLIC include)
target_link_libraries(engram_sim PUBLIC engram_planning engram_actuation engram_camera_api ${OpenCV_LIBS} yaml-cpp PRIVATE engram_warnings)

add_executable(engram-eval src/eval_main.cpp src/eval_commands.cpp)
target_link_libraries(engram-eval PRIVATE engram_sim engram_warnings)
