# The camera source interface (header only: the sim source implements it
# without OpenCV's video I/O) and the built-in sources: v4l2,
# file (a video paced at its frame rate, or a folder of images), pattern.
# No DDS.
add_library(engram_camera_api INTERFACE)
target_include_directories(engram_camera_api INTERFACE include)
target_link_libraries(engram_camera_api INTERFACE engram_rt_core opencv_core)

add_library(engram_camera STATIC
  src/file_source.cpp
  src/folder_source.cpp
  src/pattern_source.cpp
  src/source_registry.cpp
  src/v4l2_source.cpp
  src/video_file_source.cpp)
target_link_libraries(engram_camera PUBLIC engram_camera_api ${OpenCV_LIBS} PRIVATE engram_warnings)

# The sim source (sim:WORLD, renders the simulated world), in a library of
# its own (its tests link it); in the program only with ENGRAM_SIM_DRIVERS.
add_library(engram_camera_sim STATIC src/sim_source.cpp)
target_link_libraries(engram_camera_sim PUBLIC engram_camera_api engram_sim PRIVATE engram_warnings)

# The registry of sources engram-camera offers.
add_library(engram_camera_sources STATIC app/sources.cpp)
target_include_directories(engram_camera_sources PUBLIC app)
target_link_libraries(engram_camera_sources PUBLIC engram_camera PRIVATE engram_warnings)
if(ENGRAM_SIM_DRIVERS)
  target_link_libraries(engram_camera_sources PUBLIC engram_camera_sim)
  target_compile_definitions(engram_camera_sources PUBLIC ENGRAM_SIM_DRIVERS=1)
endif()
