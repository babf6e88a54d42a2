add_executable(engram-bench bench_main.cpp bench_runtime.cpp)
target_link_libraries(engram-bench PRIVATE engram_runtime engram_warnings)
