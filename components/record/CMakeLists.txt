# engram-record: topics to MCAP (a writer of our own, from the format's specification).
file(READ ${CMAKE_SOURCE_DIR}/idl/engram.idl ENGRAM_IDL_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/idl/engram.idl)
configure_file(schemas.hpp.in ${CMAKE_BINARY_DIR}/generated/engram/record/schemas.hpp @ONLY)
add_library(engram_record STATIC src/mcap_writer.cpp)
target_include_directories(engram_record PUBLIC include ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(engram_record PUBLIC engram_runtime PRIVATE ZLIB::ZLIB fmt::fmt engram_warnings)
add_executable(engram-record app/record_main.cpp app/record_session.cpp)
target_link_libraries(engram-record PRIVATE engram_record engram_ros2_msgs engram_runtime engram_warnings)
