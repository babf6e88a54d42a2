# engram-ros2-bridge: cmd_vel out, sensor_msgs/Image in, over plain DDS.
add_library(engram_ros2 STATIC src/bridge.cpp src/odometry_drive.cpp)
target_include_directories(engram_ros2 PUBLIC include)
target_link_libraries(engram_ros2 PUBLIC engram_msgs engram_planning PRIVATE engram_warnings)
# The ROS 2 side's DDS glue (app/ros2_msgs.hpp), for the bridge and the actuator's ros2 driver.
add_library(engram_ros2_glue INTERFACE)
target_include_directories(engram_ros2_glue INTERFACE app)
target_link_libraries(engram_ros2_glue INTERFACE engram_ros2 engram_ros2_msgs engram_runtime)
add_executable(engram-ros2-bridge app/ros2_bridge_main.cpp)
target_link_libraries(engram-ros2-bridge PRIVATE engram_ros2_glue engram_planner_wire engram_warnings)
