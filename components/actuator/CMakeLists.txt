# The actuator's logic and its driver interface: ActuationController (seq
# filter, watchdog, done from the driver, latency), ActuatorDriver and its
# registry helpers, the log driver. No DDS.
add_library(engram_actuation STATIC
  src/actuation_controller.cpp
  src/actuator_driver.cpp)
target_include_directories(engram_actuation PUBLIC include)
target_link_libraries(engram_actuation PUBLIC engram_planning engram_rt_core fmt::fmt PRIVATE engram_warnings)

# The sim driver (moves the simulated body), in a library of its own (its
# tests link it); in engram-actuator only with ENGRAM_SIM_DRIVERS.
add_library(engram_actuator_sim STATIC src/sim_driver.cpp)
target_link_libraries(engram_actuator_sim PUBLIC engram_actuation engram_sim PRIVATE engram_warnings)

# The registry of drivers engram-actuator offers.
add_library(engram_actuator_drivers STATIC app/drivers.cpp app/ros2_driver.cpp)
target_include_directories(engram_actuator_drivers PUBLIC app)
target_link_libraries(engram_actuator_drivers PUBLIC engram_actuation PRIVATE engram_ros2_glue engram_warnings)
if(ENGRAM_SIM_DRIVERS)
  target_link_libraries(engram_actuator_drivers PUBLIC engram_actuator_sim)
  target_compile_definitions(engram_actuator_drivers PUBLIC ENGRAM_SIM_DRIVERS=1)
endif()
