# libFuzzer targets (ENGRAM_FUZZ=ON, clang). Everything is compiled with
# -fsanitize=fuzzer-no-link,address,undefined (top-level CMakeLists.txt);
# these link libFuzzer's main. Run them with tests/fuzz/run.sh SECONDS.
function(engram_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  list(APPEND ENGRAM_FUZZERS ${name})
  set(ENGRAM_FUZZERS ${ENGRAM_FUZZERS} PARENT_SCOPE)
endfunction()

engram_fuzzer(fuzz_memory_file engram_planning)
engram_fuzzer(fuzz_config engram_sim engram_runtime)  # the components' base schema is in the runtime
engram_fuzzer(fuzz_world engram_sim)
engram_fuzzer(fuzz_goal_image engram_components engram_clustering)
engram_fuzzer(fuzz_samples engram_components engram_clustering engram_msgs)
add_executable(fuzz_launch fuzz_launch.cpp ${CMAKE_SOURCE_DIR}/runtime/tools/launcher.cpp)
target_include_directories(fuzz_launch PRIVATE ${CMAKE_SOURCE_DIR}/runtime/tools)
target_link_libraries(fuzz_launch PRIVATE engram_runtime yaml-cpp)
target_link_options(fuzz_launch PRIVATE -fsanitize=fuzzer)
list(APPEND ENGRAM_FUZZERS fuzz_launch)
# Writes seed inputs made by the code itself (memory files, DDS samples).
add_executable(fuzz_seeds fuzz_seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE engram_planning engram_components engram_msgs)
add_custom_target(fuzzers DEPENDS ${ENGRAM_FUZZERS} fuzz_seeds)
