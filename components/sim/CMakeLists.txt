# The simulated world: world files, kinematics and wheel odometry, the
# raycast renderer, optimal paths, and their keys (render.*, kinematics.*,
# odometry.*, sim.profile). No DDS. Used by the sim camera source and sim
# actuator driver (ENGRAM_SIM_DRIVERS), the evaluator and the demo operator.
add_library(engram_sim STATIC
  src/kinematics.cpp
  src/optimal_paths.cpp
  src/renderer.cpp
  src/sim_config.cpp
  src/world.cpp)
target_include_directories(engram_sim PUBLIC include)
target_link_libraries(engram_sim PUBLIC engram_planning engram_map engram_rt_core ${OpenCV_LIBS} yaml-cpp PRIVATE engram_warnings)
