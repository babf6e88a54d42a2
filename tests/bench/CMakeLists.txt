add_executable(engram-bench bench_main.cpp bench_runtime.cpp bench_core.cpp)
target_compile_definitions(engram-bench PRIVATE ENGRAM_BENCH_CORE)
target_link_libraries(engram-bench PRIVATE engram_runtime engram_planning engram_sim engram_warnings)
