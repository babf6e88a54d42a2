# Topic types: generated with fastddsgen at build time into the build tree.
set(IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/engram.idl)
set(GEN_DIR ${CMAKE_BINARY_DIR}/generated/engram/msg)
set(GEN_SRCS ${GEN_DIR}/engram.cxx ${GEN_DIR}/engramPubSubTypes.cxx)
set(GEN_HDRS ${GEN_DIR}/engram.h ${GEN_DIR}/engramPubSubTypes.h)
add_custom_command(
  OUTPUT ${GEN_SRCS} ${GEN_HDRS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${GEN_DIR}
  COMMAND ${FASTDDSGEN} -d ${GEN_DIR} -replace ${IDL_FILES}
  DEPENDS ${IDL_FILES}
  COMMENT "fastddsgen engram.idl"
  VERBATIM)
add_library(engram_msgs STATIC ${GEN_SRCS})
target_include_directories(engram_msgs SYSTEM PUBLIC ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(engram_msgs PUBLIC fastrtps fastcdr)
set_target_properties(engram_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(engram_msgs PRIVATE -w)

# ROS 2 messages for engram-ros2-bridge only, with ROS 2's wire type names.
set(ROS2_IDL ${CMAKE_CURRENT_SOURCE_DIR}/ros2.idl)
set(ROS2_GEN_DIR ${CMAKE_BINARY_DIR}/generated/engram/ros2/msg)
set(ROS2_GEN_SRCS ${ROS2_GEN_DIR}/ros2.cxx ${ROS2_GEN_DIR}/ros2PubSubTypes.cxx)
add_custom_command(
  OUTPUT ${ROS2_GEN_SRCS} ${ROS2_GEN_DIR}/ros2.h ${ROS2_GEN_DIR}/ros2PubSubTypes.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${ROS2_GEN_DIR}
  COMMAND ${FASTDDSGEN} -typeros2 -d ${ROS2_GEN_DIR} -replace ${ROS2_IDL}
  DEPENDS ${ROS2_IDL}
  COMMENT "fastddsgen -typeros2 ros2.idl"
  VERBATIM)
add_library(engram_ros2_msgs STATIC ${ROS2_GEN_SRCS})
target_include_directories(engram_ros2_msgs SYSTEM PUBLIC ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(engram_ros2_msgs PUBLIC fastrtps fastcdr)
target_compile_options(engram_ros2_msgs PRIVATE -w)
