# The memory of places: features, clusterers, metrics, memory files. No DDS.
add_library(engram_clustering STATIC
  src/bsoc.cpp
  src/clusterer.cpp
  src/clusterers.cpp
  src/feature_kinds.cpp
  src/features.cpp
  src/gaussian_blur.cpp
  src/hog_features.cpp
  src/kohonen_som.cpp
  src/memory.cpp
  src/memory_file.cpp
  src/memory_service.cpp
  src/pixel_features.cpp
  src/touzet_som.cpp
  src/whitener.cpp)
target_include_directories(engram_clustering PUBLIC include)
target_link_libraries(engram_clustering PUBLIC engram_rt_core Eigen3::Eigen ${OpenCV_LIBS} PRIVATE engram_warnings)
target_include_directories(engram_clustering SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
