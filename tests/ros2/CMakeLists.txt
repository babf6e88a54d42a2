# ROS 2 wire compatibility, checked against an independent DDS implementation
# (Debian's Cyclone DDS): a Twist subscriber and an Image publisher in C.
find_package(CycloneDDS CONFIG QUIET)
if(NOT CycloneDDS_FOUND)
  message(STATUS "Cyclone DDS not found (apt-get install cyclonedds-dev cyclonedds-tools): the ros2 tests are left out")
  return()
endif()
enable_language(C)
idlc_generate(TARGET engram_ros2_cyclone_types FILES ${CMAKE_CURRENT_SOURCE_DIR}/ros2_types.idl)
foreach(prog cyclone_twist_sub cyclone_image_pub cyclone_odom_base)
  add_executable(${prog} ${prog}.c)
  target_link_libraries(${prog} PRIVATE engram_ros2_cyclone_types CycloneDDS::ddsc m)
  set_target_properties(${prog} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin C_STANDARD 11)
endforeach()
add_test(NAME ros2_cyclone_interop
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/ros2/test_ros2.sh ${CMAKE_BINARY_DIR}/bin ${CMAKE_SOURCE_DIR})
set_tests_properties(ros2_cyclone_interop PROPERTIES LABELS "components;ros2" TIMEOUT 180 RUN_SERIAL TRUE)
