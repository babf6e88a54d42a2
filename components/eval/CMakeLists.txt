# The in-process evaluator (engram-eval: the whole loop against the
# simulated world, scored by its ground truth) and the demo operator
# (engram-demo-operator: shows goals and answers help over DDS, from ground
# truth). Only these two binaries link it; the robot's do not.
add_library(engram_eval STATIC src/evaluator.cpp)
target_include_directories(engram_eval PUBLIC include)
target_link_libraries(engram_eval PUBLIC engram_sim engram_planning engram_clustering PRIVATE engram_warnings)

add_executable(engram-eval src/eval_main.cpp src/eval_commands.cpp)
target_link_libraries(engram-eval PRIVATE engram_eval engram_warnings)
