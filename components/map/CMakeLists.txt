# The experience map: where the robot is, from its views and its measured
# motion (odometry). No DDS; the planner's DecisionCycle steps it.
add_library(engram_map STATIC src/experience_map.cpp src/motion_grid.cpp)
target_include_directories(engram_map PUBLIC include)
target_link_libraries(engram_map PUBLIC engram_clustering engram_rt_core PRIVATE fmt::fmt engram_warnings)
